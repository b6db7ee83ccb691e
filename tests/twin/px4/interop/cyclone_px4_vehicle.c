/* A PX4 stand-in on Eclipse Cyclone DDS (not Fast DDS), for the bridge's interop test
 * (tests/twin/px4/interop/interop_test.sh): with Cyclone's default configuration it publishes what
 * PX4's uxrce_dds_client publishes (rt/fmu/out/vehicle_odometry and vehicle_status, PX4's writer
 * QoS: best effort, transient local, keep last) and reads what a companion computer sends
 * (rt/fmu/in/offboard_control_mode and trajectory_setpoint, best effort, volatile). The vehicle
 * hovers still at 2 m, armed, in Position mode (nav_state 2): a bridge that discovered it streams
 * the offboard heartbeat with a hold setpoint (docs/px4.md).
 *
 * Usage: cyclone_px4_vehicle DOMAIN SECONDS MIN_HEARTBEATS
 * Prints what it received; exits 0 when at least MIN_HEARTBEATS heartbeats and one trajectory
 * setpoint holding its own position arrived within SECONDS, 1 otherwise, 2 on a DDS error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "OffboardControlMode.h"
#include "TrajectorySetpoint.h"
#include "VehicleOdometry.h"
#include "VehicleStatus.h"
#include "dds/dds.h"

static dds_entity_t make_writer(dds_entity_t participant, const dds_topic_descriptor_t* type, const char* name) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return writer;
}

static dds_entity_t make_reader(dds_entity_t participant, const dds_topic_descriptor_t* type, const char* name) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 32);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return reader;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN SECONDS MIN_HEARTBEATS\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]);
  const int min_heartbeats = atoi(argv[3]);
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "cyclone: dds_create_participant: %s\n", dds_strretcode(-participant));
    return 2;
  }
  const dds_entity_t odometry =
      make_writer(participant, &px4_msgs_msg_dds__VehicleOdometry__desc, "rt/fmu/out/vehicle_odometry");
  const dds_entity_t status =
      make_writer(participant, &px4_msgs_msg_dds__VehicleStatus__desc, "rt/fmu/out/vehicle_status");
  const dds_entity_t heartbeat =
      make_reader(participant, &px4_msgs_msg_dds__OffboardControlMode__desc, "rt/fmu/in/offboard_control_mode");
  const dds_entity_t trajectory =
      make_reader(participant, &px4_msgs_msg_dds__TrajectorySetpoint__desc, "rt/fmu/in/trajectory_setpoint");
  if (odometry < 0 || status < 0 || heartbeat < 0 || trajectory < 0) {
    fprintf(stderr, "cyclone: cannot create the endpoints\n");
    return 2;
  }
  px4_msgs_msg_dds__VehicleOdometry_ od;
  memset(&od, 0, sizeof od);
  od.pose_frame = 1;     /* NED */
  od.velocity_frame = 1; /* NED */
  od.position[2] = -2.0f;
  od.q[0] = 1.0f; /* heading north */
  od.quality = 100;
  px4_msgs_msg_dds__VehicleStatus_ st;
  memset(&st, 0, sizeof st);
  st.arming_state = 2; /* armed */
  st.nav_state = 2;    /* Position mode */
  st.nav_state_user_intention = 2;
  st.system_id = 1;

  int heartbeats = 0, setpoints = 0, holding = 0;
  const int ticks = (int)(seconds * 50.0);
  for (int i = 0; i < ticks; ++i) {
    od.timestamp = od.timestamp_sample = (uint64_t)(1000000 + 20000 * i);
    st.timestamp = od.timestamp;
    if (dds_write(odometry, &od) < 0 || dds_write(status, &st) < 0) {
      fprintf(stderr, "cyclone: write failed\n");
      return 2;
    }
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    px4_msgs_msg_dds__OffboardControlMode_ hb;
    samples[0] = &hb;
    while (dds_take(heartbeat, samples, info, 1, 1) > 0) heartbeats += info[0].valid_data ? 1 : 0;
    px4_msgs_msg_dds__TrajectorySetpoint_ sp;
    samples[0] = &sp;
    while (dds_take(trajectory, samples, info, 1, 1) > 0) {
      if (!info[0].valid_data) continue;
      ++setpoints;
      if (fabsf(sp.position[0]) < 1e-3f && fabsf(sp.position[1]) < 1e-3f && fabsf(sp.position[2] + 2.0f) < 1e-3f)
        ++holding;
    }
    dds_sleepfor(DDS_MSECS(20));
  }
  printf("cyclone px4 vehicle: %d heartbeats, %d trajectory setpoints (%d holding its position) in %.1f s\n",
         heartbeats, setpoints, holding, seconds);
  dds_delete(participant);
  return heartbeats >= min_heartbeats && holding > 0 ? 0 : 1;
}

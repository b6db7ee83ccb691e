// The bridge's offboard session without DDS: idle hold and heartbeat rules, engagement → heading
// alignment → episode clock, the commit at the goal, and the end of an episode.
#include "twin/px4/px4_offboard_session.h"

#include <gtest/gtest.h>

namespace perch::twin::px4 {
namespace {

constexpr std::uint8_t kPosCtl = 2;
constexpr std::uint8_t kOffboard = 14;

physics::RigidBodyState at(const Eigen::Vector3d& p, double yaw) {
  physics::RigidBodyState s;
  s.p_WB_W = p;
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

// Given odometry of a vehicle hovering at yaw 1 in Position mode, then the session is idle, holds
// it where it is with its own heading, and lets the heartbeat flow only with a policy present.
TEST(OffboardSession, IdleHoldsWhereTheVehicleIs) {
  OffboardSession s(OffboardSessionOptions{});
  EXPECT_FALSE(s.trajectory_setpoint().has_value());
  EXPECT_EQ(s.heartbeat_blocker(0.0, true, false), "no odometry yet");
  (void)s.on_status(0.0, true, kPosCtl, kPosCtl);
  (void)s.on_odometry(0.0, 10.0, at(Eigen::Vector3d(1, 2, 3), 1.0));
  ASSERT_TRUE(s.trajectory_setpoint().has_value());
  EXPECT_EQ(s.trajectory_setpoint()->p_des_W, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(s.trajectory_setpoint()->yaw_des, 1.0, 1e-12);
  EXPECT_EQ(s.heartbeat_blocker(0.1, true, false), "");
  EXPECT_NE(s.heartbeat_blocker(0.1, false, false).find("no policy participant"), std::string::npos);
  EXPECT_NE(s.heartbeat_blocker(0.7, true, false).find("newest odometry"), std::string::npos);
  EXPECT_EQ(s.phase(), SessionPhase::kIdle);
}

// Given OFFBOARD engaged at yaw 1, then the session holds the engagement point while turning to
// yaw 0; the episode starts at the first still, aligned sample, with that sample as time 0 and
// the first episode id; policy setpoints are flown from then on.
TEST(OffboardSession, EngagementAlignsThenStartsTheEpisodeClock) {
  OffboardSessionOptions o;
  o.first_episode_id = 7;
  OffboardSession s(o);
  (void)s.on_odometry(0.0, 10.0, at(Eigen::Vector3d(1, 2, 3), 1.0));
  (void)s.on_status(0.0, true, kPosCtl, kPosCtl);  // Position mode first: engaging is a switch
  (void)s.on_status(0.0, true, kOffboard, kOffboard);
  EXPECT_EQ(s.phase(), SessionPhase::kAligning);
  EXPECT_EQ(s.trajectory_setpoint()->p_des_W, Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(s.trajectory_setpoint()->yaw_des, 0.0);
  EXPECT_FALSE(s.on_odometry(0.5, 10.5, at(Eigen::Vector3d(1, 2, 3), 0.3)).episode_started);
  physics::RigidBodyState moving = at(Eigen::Vector3d(1, 2, 3), 0.01);
  moving.v_WB_W.x() = 0.5;
  EXPECT_FALSE(s.on_odometry(0.6, 10.6, moving).episode_started);  // aligned but not still
  const SessionEvents e = s.on_odometry(0.7, 10.7, at(Eigen::Vector3d(1, 2, 3), 0.01));
  EXPECT_TRUE(e.episode_started);
  EXPECT_EQ(s.phase(), SessionPhase::kEpisode);
  EXPECT_EQ(s.episode_id(), 7u);
  EXPECT_NEAR(s.episode_time_s(10.7), 0.0, 1e-12);
  EXPECT_NEAR(s.episode_time_s(11.2), 0.5, 1e-12);
  // Episode: the first setpoint gets the timeout from the episode's start, later ones from the last
  // (odometry stays fresh throughout).
  const auto fresh = [&](double t) { (void)s.on_odometry(t, 10.0 + t, at(Eigen::Vector3d(1, 2, 3), 0.01)); };
  fresh(1.1);
  EXPECT_EQ(s.heartbeat_blocker(1.1, true, false), "");
  fresh(1.3);
  EXPECT_NE(s.heartbeat_blocker(1.3, true, false).find("no position setpoint"), std::string::npos);
  control::PositionSetpoint sp;
  sp.p_des_W = Eigen::Vector3d(0, -1, 2);
  s.on_setpoint(1.3, sp);
  EXPECT_EQ(s.trajectory_setpoint()->p_des_W, sp.p_des_W);
  fresh(1.5);
  EXPECT_EQ(s.heartbeat_blocker(1.5, true, false), "");
  EXPECT_NE(s.heartbeat_blocker(1.5, true, true).find("liveliness"), std::string::npos);
  fresh(1.9);
  EXPECT_NE(s.heartbeat_blocker(1.9, true, false).find("newest position setpoint"), std::string::npos);
}

// Given an episode towards a goal, when a sample in flight meets the contract's tolerance, then
// the session commits once (force-disarm); after a land-detector contact it never does; leaving
// OFFBOARD ends the episode and the next engagement is the next episode id.
TEST(OffboardSession, CommitsAtTheGoalAndEndsWhenOffboardEnds) {
  OffboardSessionOptions o;
  training::Goal g = training::Goal::Zero();
  g.segment<3>(training::GoalLayout::kPosition) = Eigen::Vector3d(0, -1.9, 2.0);
  g.segment<3>(training::GoalLayout::kZAxis) = Eigen::Vector3d(0, 0, 1);
  o.goal = g;
  OffboardSession s(o);
  (void)s.on_odometry(0.0, 1.0, at(Eigen::Vector3d(0, 0, 2), 0.0));
  (void)s.on_status(0.0, true, kPosCtl, kPosCtl);  // Position mode first: engaging is a switch
  (void)s.on_status(0.0, true, kOffboard, kOffboard);
  ASSERT_TRUE(s.on_odometry(0.01, 1.01, at(Eigen::Vector3d(0, 0, 2), 0.0)).episode_started);
  EXPECT_FALSE(s.on_odometry(0.02, 1.02, at(Eigen::Vector3d(0, -1.0, 2), 0.0)).commit);
  EXPECT_TRUE(s.on_odometry(0.03, 1.03, at(Eigen::Vector3d(0, -1.9, 2.0), 0.0)).commit);
  EXPECT_EQ(s.phase(), SessionPhase::kCommitted);
  EXPECT_FALSE(s.on_odometry(0.04, 1.04, at(Eigen::Vector3d(0, -1.9, 2.0), 0.0)).commit);
  // Committed: no heartbeat (a lost disarm leaves PX4 to its offboard-loss failsafe, not to the
  // policy's last setpoint on the plate), and policy setpoints are no longer taken.
  EXPECT_NE(s.heartbeat_blocker(0.05, true, false).find("perch commit"), std::string::npos);
  control::PositionSetpoint into_plate;
  into_plate.p_des_W = Eigen::Vector3d(0, -2.2, 1.8);
  s.on_setpoint(0.05, into_plate);
  EXPECT_NE(s.trajectory_setpoint()->p_des_W, into_plate.p_des_W);
  EXPECT_TRUE(s.on_heartbeat_stopped(0.06, "the perch commit").ended.empty());
  EXPECT_FALSE(s.waiting_for_pilot());
  // PX4's disarm ends the episode.
  const SessionEvents end = s.on_status(0.5, false, kOffboard, kOffboard);
  EXPECT_NE(end.ended.find("disarmed (the perch commit)"), std::string::npos) << end.ended;
  EXPECT_EQ(s.phase(), SessionPhase::kIdle);
  (void)s.on_status(1.0, false, kPosCtl, kPosCtl);

  (void)s.on_status(2.0, true, kOffboard, kOffboard);
  ASSERT_TRUE(s.on_odometry(2.01, 3.01, at(Eigen::Vector3d(0, 0, 2), 0.0)).episode_started);
  EXPECT_EQ(s.episode_id(), 2u);
  s.on_land_detected(true);
  EXPECT_FALSE(s.on_odometry(2.02, 3.02, at(Eigen::Vector3d(0, -1.9, 2.0), 0.0)).commit) << "commit after contact";
  EXPECT_NE(s.on_status(2.5, false, kOffboard, kOffboard).ended.find("disarmed"), std::string::npos);
}

// Given an episode whose heartbeat the bridge had to stop (a dead policy), when PX4's fallback
// clears and it returns to OFFBOARD by itself, then no episode starts and the heartbeat stays
// stopped until the pilot takes over (intention no longer OFFBOARD); a disarm while aligning ends
// the alignment; the time limit stops an episode.
TEST(OffboardSession, AfterAStopOnlyThePilotStartsTheNextEpisode) {
  OffboardSession s(OffboardSessionOptions{});
  (void)s.on_odometry(0.0, 1.0, at(Eigen::Vector3d(0, 0, 2), 0.0));
  (void)s.on_status(0.0, true, kPosCtl, kPosCtl);  // Position mode first: engaging is a switch
  (void)s.on_status(0.0, true, kOffboard, kOffboard);
  ASSERT_TRUE(s.on_odometry(0.01, 1.01, at(Eigen::Vector3d(0, 0, 2), 0.0)).episode_started);
  const SessionEvents stop = s.on_heartbeat_stopped(0.6, "the setpoint writer lost DDS liveliness");
  EXPECT_NE(stop.ended.find("waiting for the pilot"), std::string::npos) << stop.ended;
  EXPECT_TRUE(s.waiting_for_pilot());
  (void)s.on_status(1.6, true, kPosCtl, kOffboard);    // PX4's fallback: intention still OFFBOARD
  (void)s.on_status(3.0, true, kOffboard, kOffboard);  // ... and back by itself
  (void)s.on_odometry(3.0, 4.0, at(Eigen::Vector3d(0, 0, 2), 0.0));
  EXPECT_EQ(s.phase(), SessionPhase::kIdle);
  EXPECT_NE(s.heartbeat_blocker(3.0, true, false).find("waiting for the pilot"), std::string::npos);
  (void)s.on_status(4.0, true, kPosCtl, kPosCtl);  // the pilot takes over
  EXPECT_FALSE(s.waiting_for_pilot());
  (void)s.on_odometry(4.0, 5.0, at(Eigen::Vector3d(0, 0, 2), 0.0));
  EXPECT_EQ(s.heartbeat_blocker(4.0, true, false), "");
  (void)s.on_status(5.0, true, kOffboard, kOffboard);  // and engages again
  EXPECT_EQ(s.phase(), SessionPhase::kAligning);
  (void)s.on_status(5.1, false, kOffboard, kOffboard);  // disarmed while aligning
  EXPECT_EQ(s.phase(), SessionPhase::kIdle);
  (void)s.on_odometry(5.2, 6.2, at(Eigen::Vector3d(0, 0, 2), 0.0));
  EXPECT_EQ(s.phase(), SessionPhase::kIdle) << "an episode started on a disarmed vehicle";

  OffboardSessionOptions o;
  o.episode_time_limit_s = 2.0;
  OffboardSession t(o);
  (void)t.on_odometry(0.0, 1.0, at(Eigen::Vector3d(0, 0, 2), 0.0));
  (void)t.on_status(0.0, true, kPosCtl, kPosCtl);
  (void)t.on_status(0.0, true, kOffboard, kOffboard);
  ASSERT_TRUE(t.on_odometry(0.0, 1.0, at(Eigen::Vector3d(0, 0, 2), 0.0)).episode_started);
  control::PositionSetpoint sp;
  for (double time = 0.1; time < 2.05; time += 0.1) {
    (void)t.on_odometry(time, 1.0 + time, at(Eigen::Vector3d(0, 0, 2), 0.0));
    t.on_setpoint(time, sp);
  }
  EXPECT_EQ(t.heartbeat_blocker(1.95, true, false), "");
  EXPECT_NE(t.heartbeat_blocker(2.05, true, false).find("time limit"), std::string::npos);
}

// Given a commit whose disarm never arrives, when PX4's own offboard-loss fallback (Position mode,
// intention still OFFBOARD) and return follow, then no episode starts: only the pilot's switch
// into OFFBOARD engages; and a bridge whose first status already says intention OFFBOARD waits
// for the pilot too.
TEST(OffboardSession, OnlyThePilotsSwitchEngages) {
  OffboardSessionOptions o;
  training::Goal g = training::Goal::Zero();
  g.segment<3>(training::GoalLayout::kPosition) = Eigen::Vector3d(0, -1.9, 2.0);
  g.segment<3>(training::GoalLayout::kZAxis) = Eigen::Vector3d(0, 0, 1);
  o.goal = g;
  OffboardSession s(o);
  (void)s.on_odometry(0.0, 1.0, at(Eigen::Vector3d(0, 0, 2), 0.0));
  (void)s.on_status(0.0, true, kPosCtl, kPosCtl);
  (void)s.on_status(0.1, true, kOffboard, kOffboard);
  ASSERT_TRUE(s.on_odometry(0.2, 1.2, at(Eigen::Vector3d(0, 0, 2), 0.0)).episode_started);
  ASSERT_TRUE(s.on_odometry(0.3, 1.3, at(Eigen::Vector3d(0, -1.9, 2.0), 0.0)).commit);
  (void)s.on_status(1.5, true, kPosCtl, kOffboard);  // the disarm was lost: PX4's fallback
  EXPECT_EQ(s.phase(), SessionPhase::kIdle);
  EXPECT_TRUE(s.waiting_for_pilot());
  (void)s.on_status(2.0, true, kOffboard, kOffboard);  // PX4 back by itself
  (void)s.on_odometry(2.1, 3.1, at(Eigen::Vector3d(0, -1.9, 2.0), 0.0));
  EXPECT_EQ(s.phase(), SessionPhase::kIdle);

  OffboardSession late(OffboardSessionOptions{});
  (void)late.on_odometry(0.0, 1.0, at(Eigen::Vector3d(0, 0, 2), 0.0));
  (void)late.on_status(0.0, true, kOffboard, kOffboard);  // the first status: already OFFBOARD
  EXPECT_EQ(late.phase(), SessionPhase::kIdle);
  EXPECT_TRUE(late.waiting_for_pilot());
  EXPECT_NE(late.heartbeat_blocker(0.1, true, false).find("waiting for the pilot"), std::string::npos);
}

// Given a vehicle that never settles, then the episode starts after align_timeout_s with a note.
TEST(OffboardSession, AlignmentTimesOut) {
  OffboardSessionOptions o;
  o.align_timeout_s = 1.0;
  OffboardSession s(o);
  (void)s.on_odometry(0.0, 1.0, at(Eigen::Vector3d(0, 0, 2), 2.0));
  (void)s.on_status(0.0, true, kPosCtl, kPosCtl);  // Position mode first: engaging is a switch
  (void)s.on_status(0.0, true, kOffboard, kOffboard);
  EXPECT_FALSE(s.on_odometry(0.9, 1.9, at(Eigen::Vector3d(0, 0, 2), 2.0)).episode_started);
  const SessionEvents e = s.on_odometry(1.1, 2.1, at(Eigen::Vector3d(0, 0, 2), 2.0));
  EXPECT_TRUE(e.episode_started);
  EXPECT_NE(e.note.find("heading not aligned"), std::string::npos);
}

}  // namespace
}  // namespace perch::twin::px4

// `perch view --live` end to end: a fake twin publishes a landing goal and a descent over DDS; the
// viewer (a real `perch` process) must snapshot the first in-contact sample and exit.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "perch_msgs/DroneStatePubSubTypes.h"
#include "perch_msgs/LandingGoalPubSubTypes.h"
#include "twin/dds/dds_endpoint.h"
#include "twin/dds/dds_names.h"
#include "twin/dds/dds_participant.h"
#include "viewer/image.h"
#include "viewer/scene_renderer.h"

namespace perch::viewer {
namespace {

namespace msg = perch_msgs::msg::dds_;

TEST(LiveView, SnapshotsTheFirstContactOfAnEpisode) {
  std::random_device rd;
  const int domain = std::uniform_int_distribution<int>(1, 232)(rd);
  const std::string ns = "viewlive" + std::to_string(rd() % 100000);
  const auto out = std::filesystem::temp_directory_path() / ("perch_live_view_" + ns);
  std::filesystem::remove_all(out);

  // The viewer, in its own process, with a deadline so a failure cannot hang the test.
  int viewer_rc = -1;
  std::thread viewer([&] {
    const std::string cmd = std::string(PERCH_EXE) + " view --live --ns " + ns + " --domain " + std::to_string(domain) +
                            " --count 1 --timeout 40 --width 160 --height 120 --out " + out.string() + " > " +
                            out.string() + ".log 2>&1";
    viewer_rc = std::system(cmd.c_str());
  });

  twin::DdsParticipantOptions options;
  options.domain_id = domain;
  options.name = "fake_twin";
  twin::DdsParticipant dds(options);
  twin::DdsWriter<msg::LandingGoal_PubSubType> goal_writer(dds, twin::set_topic(ns, twin::kLandingGoalTopic),
                                                           "latched_writer");
  twin::DdsWriter<msg::DroneState_PubSubType> state_writer(dds, twin::set_topic(ns, twin::kDroneStateTopic),
                                                           "flight_writer");
  msg::LandingGoal_ goal;
  goal.episode_id(3);
  goal.p_W({0.0, -2.0, 2.0});
  goal.z_axis_W({0.0, 0.0, 1.0});
  goal.plate_angle_rad(0.0);
  ASSERT_TRUE(goal_writer.write(goal));

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (state_writer.matched_readers() < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(state_writer.matched_readers(), 1) << "the viewer never subscribed";

  // A straight descent onto the plate; contact from step 40 on. Keep publishing the resting
  // sample until the viewer exits (its reader is best effort, as it is against a real twin).
  msg::DroneState_ s;
  s.episode_id(3);
  s.q_WB({1.0, 0.0, 0.0, 0.0});
  s.rotor_speed_radps(std::vector<double>(4, 500.0));
  for (std::uint64_t k = 0; std::chrono::steady_clock::now() < deadline &&
                            !std::filesystem::exists(out / ("live_" + ns + "_episode3_touchdown.png"));
       ++k) {
    const std::uint64_t step = std::min<std::uint64_t>(k, 40);
    s.step(step);
    s.time_s(0.01 * static_cast<double>(step));
    s.p_WB_W({0.0, -1.0 - 0.025 * static_cast<double>(step), 3.0 - 0.025 * static_cast<double>(step)});
    s.in_contact(step >= 40);
    ASSERT_TRUE(state_writer.write(s));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  viewer.join();
  EXPECT_EQ(viewer_rc, 0) << "see " << out.string() << ".log";
  const Image img = read_png(out / ("live_" + ns + "_episode3_touchdown.png"));
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 120);
  // The drone is in the picture: some body-blue pixels.
  int blue = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const Rgb c = img.at(x, y);
      if (c.b > c.r + 60 && c.b > c.g + 40) ++blue;
    }
  }
  EXPECT_GT(blue, 3);
  std::filesystem::remove_all(out);
  std::filesystem::remove(out.string() + ".log");
}

}  // namespace
}  // namespace perch::viewer

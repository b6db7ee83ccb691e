// A scripted drop recorded from the twin replays through EpisodeView: the camera frames the whole
// approach, and the touchdown snapshot shows the drone's body where its recorded pose projects.
#include "viewer/episode_view.h"

#include <cmath>

#include <gtest/gtest.h>

#include "physics/drop_scenario.h"
#include "physics/twin.h"
#include "viewer/episode_recorder.h"

namespace perch::viewer {
namespace {

EpisodeRecord record_drop(const physics::Airframe& airframe, double angle_rad) {
  physics::SceneParams scene;
  scene.plate_angle_rad = angle_rad;
  physics::Twin twin(airframe, scene);
  const physics::DropPlan plan = physics::plan_drop(twin, physics::DropSpec{});
  twin.reset(plan.s0, twin.dynamics(), plan.rotor_speed_radps);
  EpisodeRecorder rec(airframe.name, scene, plate_goal(scene, airframe), 10);
  rec.record(twin);
  while (twin.time_s() < plan.planned_touchdown_time_s + 0.5) {
    if (twin.step(plan.rotor_speed_radps) != physics::StepStatus::kRunning) break;
    rec.record(twin);
  }
  return rec.finish(twin);
}

TEST(EpisodeView, TouchdownSnapshotShowsTheDroneAtItsRecordedPose) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  const EpisodeRecord e = record_drop(airframe, M_PI / 8);
  const auto td = touchdown_step(e);
  ASSERT_TRUE(td.has_value()) << "the scripted drop never touched the plate";
  EXPECT_GE(e.outcome.touchdown_time_s, 0.0);
  EXPECT_EQ(e.steps.front().time_s, 0.0);
  // Recorder stride 10: consecutive kept steps are 10 physics steps apart.
  EXPECT_NEAR(e.steps[1].time_s - e.steps[0].time_s, 10 * physics::TwinOptions{}.dt_s, 1e-12);

  EpisodeView view(e, airframe, RendererParams{320, 240, 4});
  // Every recorded position is inside the automatically framed image.
  for (const EpisodeStep& st : e.steps) {
    const auto px = project_to_pixel(view.camera(), 320, 240, st.state.p_WB_W);
    ASSERT_TRUE(px.has_value());
    EXPECT_TRUE(px->x() > 0 && px->x() < 320 && px->y() > 0 && px->y() < 240) << px->transpose();
  }
  const Image img = view.render_step(*td);
  // Top face of the frame box, off the arms' diagonals: body blue.
  const physics::RigidBodyState& s = e.steps[*td].state;
  const Eigen::Vector3d on_body_W = s.p_WB_W + s.q_WB * Eigen::Vector3d(0.6 * airframe.body_half_extents_m.x(), 0,
                                                                        airframe.body_half_extents_m.z() + 1e-3);
  const auto px = project_to_pixel(view.camera(), 320, 240, on_body_W);
  ASSERT_TRUE(px);
  const Rgb c = img.at(static_cast<int>(px->x()), static_cast<int>(px->y()));
  EXPECT_GT(c.b, c.r + 40) << int(c.r) << " " << int(c.g) << " " << int(c.b);
  EXPECT_NE(view.label(*td).find("touchdown"), std::string::npos);
  EXPECT_NE(view.label(e.steps.size() - 1).find(e.outcome.result), std::string::npos);
}

TEST(EpisodeView, CameraOverrideReplacesOnlyTheGivenFields) {
  const physics::Airframe airframe = physics::load_airframe_by_name("x500");
  EpisodeRecord e;
  e.steps.resize(2);
  e.steps[1].time_s = 1.0;
  e.steps[1].state.p_WB_W = Eigen::Vector3d(0, -1, 2);
  CameraOverride over;
  over.eye_W = Eigen::Vector3d(5, 5, 5);
  EpisodeView view(e, airframe, RendererParams{64, 48, 0}, over);
  EXPECT_EQ(view.camera().eye_W, Eigen::Vector3d(5, 5, 5));
  EXPECT_EQ(view.camera().target_W, frame_episode(e, 64.0 / 48.0).target_W);
  EXPECT_THROW((void)view.render_step(2), std::out_of_range);
}

}  // namespace
}  // namespace perch::viewer

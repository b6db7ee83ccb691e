#include "viewer/episode_recorder.h"

#include <stdexcept>

#include "physics/drop_scenario.h"

namespace perch::viewer {

EpisodeRecorder::EpisodeRecorder(std::string airframe_name, const physics::SceneParams& scene, const EpisodeGoal& goal,
                                 int stride)
    : stride_(stride) {
  if (stride < 1) throw std::invalid_argument("episode recorder: stride must be ≥ 1, got " + std::to_string(stride));
  record_.airframe = std::move(airframe_name);
  record_.scene = scene;
  record_.goal = goal;
}

void EpisodeRecorder::append(const physics::Twin& twin) {
  EpisodeStep st;
  st.time_s = twin.time_s();
  st.state = twin.state();
  st.rotor_speed_radps.assign(twin.rotor_speeds().data(), twin.rotor_speeds().data() + twin.rotor_speeds().size());
  st.in_contact = twin.step_index() > 0 && twin.contacts().any();
  record_.steps.push_back(std::move(st));
  last_step_ = twin.step_index();
}

void EpisodeRecorder::record(const physics::Twin& twin) {
  if (twin.step_index() % static_cast<std::uint64_t>(stride_) == 0 && twin.step_index() != last_step_) append(twin);
}

EpisodeRecord EpisodeRecorder::finish(const physics::Twin& twin) {
  if (twin.step_index() != last_step_) append(twin);
  const physics::JudgeReport& r = twin.judge();
  record_.outcome.result = physics::to_string(r.outcome);
  record_.outcome.touchdown_time_s = r.touchdown_time_s;
  record_.outcome.touchdown_speed_mps = r.touchdown_speed_mps;
  record_.outcome.tilt_error_rad = r.tilt_error_rad;
  record_.outcome.time_to_rest_s = r.time_to_rest_s;
  return record_;
}

EpisodeGoal plate_goal(const physics::SceneParams& scene, const physics::Airframe& airframe) {
  const physics::PlateFrame plate = physics::plate_frame(scene);
  EpisodeGoal g;
  g.z_W = plate.normal_W();
  g.p_W = physics::landing_point_W(airframe, plate);
  return g;
}

}  // namespace perch::viewer

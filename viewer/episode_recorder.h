#pragma once
// Records a Twin's episode into an EpisodeRecord for the episode file: what the training,
// evaluation and demo code call once per physics step (or every `stride` steps).
//
//   EpisodeRecorder rec("x500", twin.scene(), goal);
//   twin.reset(s0, mu); rec.record(twin);
//   while (twin.step(cmd) == StepStatus::kRunning) rec.record(twin);
//   save_episode(rec.finish(twin), run_dir / "episode.json");

#include <cstdint>
#include <string>

#include "physics/twin.h"
#include "viewer/episode_file.h"

namespace perch::viewer {

class EpisodeRecorder {
 public:
  /// `stride` ≥ 1: keep every stride-th physics step (the first and last are always kept).
  EpisodeRecorder(std::string airframe_name, const physics::SceneParams& scene, const EpisodeGoal& goal,
                  int stride = 1);

  /// Appends the twin's current step (time, state, rotor speeds, contact) if its index is a
  /// multiple of the stride.
  void record(const physics::Twin& twin);
  /// Appends the final step if it was skipped, copies the judge's report and returns the record.
  [[nodiscard]] EpisodeRecord finish(const physics::Twin& twin);

 private:
  void append(const physics::Twin& twin);

  EpisodeRecord record_;
  int stride_;
  std::uint64_t last_step_ = UINT64_MAX;
};

/// The landing goal of a plate: the body resting on it, feet on the surface, z_B along the normal.
[[nodiscard]] EpisodeGoal plate_goal(const physics::SceneParams& scene, const physics::Airframe& airframe);

}  // namespace perch::viewer

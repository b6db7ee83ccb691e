#pragma once
// The landing task's rules on one twin episode (training/landing_rules.h): a benchmark episode's
// perch commit (motors cut once the goal is reached in flight), or where a learning episode ends
// (training::LearningEnd: the trainer's rows end there, so the twin stops one physics step after,
// the state that ended it streamed). Neither for an episode without a task. DDS-free.

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "physics/twin.h"
#include "training/landing_rules.h"
#include "training/training_config.h"
#include "twin/participants/episode_spec.h"

namespace perch::twin {

class TaskEpisodeRules {
 public:
  /// No task: no rule.
  TaskEpisodeRules() = default;
  /// The rules of `spec` under `task` on `twin`, reset to the episode's start. `tolerance_scale`:
  /// the trainer's learning-goal scale now (TrainerDemand_), without which a learning episode
  /// ends only at terminal states, not at its goal.
  TaskEpisodeRules(const std::optional<training::TaskConfig>& task, const EpisodeSpec& spec, const physics::Twin& twin,
                   std::optional<double> tolerance_scale);

  /// The perch commit is armed (a benchmark episode).
  [[nodiscard]] bool perch_commit() const { return commit_.armed(); }
  /// The rotor command to fly: `command`, or idle once the perch commit fired.
  [[nodiscard]] const Eigen::VectorXd& command(const Eigen::VectorXd& command) const {
    return commit_.committed() ? commit_.idle_command() : command;
  }
  /// After every physics step of the twin.
  void after_step(const physics::Twin& twin);
  /// A learning episode's end has come (one step after the state that ended it).
  [[nodiscard]] bool ends(const physics::Twin& twin) const { return end_at_ != 0 && twin.step_index() >= end_at_; }
  /// Why it ended ("learning_goal", "learning_terminal"), "" before.
  [[nodiscard]] const std::string& end_reason() const { return why_; }

 private:
  training::PerchCommit commit_;
  training::LearningEnd learning_;
  std::uint64_t end_at_ = 0;
  std::string why_;
};

}  // namespace perch::twin

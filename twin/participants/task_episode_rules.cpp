#include "twin/participants/task_episode_rules.h"

namespace perch::twin {

TaskEpisodeRules::TaskEpisodeRules(const std::optional<training::TaskConfig>& task, const EpisodeSpec& spec,
                                   const physics::Twin& twin, std::optional<double> tolerance_scale) {
  if (!task || !spec.task_goal) return;
  if (spec.learning) {
    learning_ = training::LearningEnd(*task, *spec.task_goal, twin.plate(), twin.state().p_WB_W, tolerance_scale);
  } else {
    commit_ = training::PerchCommit(*task, *spec.task_goal, twin.nominal_airframe());
  }
}

void TaskEpisodeRules::after_step(const physics::Twin& twin) {
  commit_.after_step(twin);
  const std::string why = learning_.after_step(twin.step_index(), twin.state(), twin.contacts().any());
  if (!why.empty() && end_at_ == 0) {
    end_at_ = twin.step_index() + 1;
    why_ = why;
  }
}

}  // namespace perch::twin

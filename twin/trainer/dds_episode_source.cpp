#include "twin/trainer/dds_episode_source.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "control/policy_action.h"
#include "physics/dynamics_params.h"
#include "physics/landing_judge.h"
#include "physics/observation_model.h"
#include "physics/rigid_body_state.h"
#include "physics/scene.h"
#include "training/landing_goal.h"
#include "training/landing_rules.h"
#include "twin/dds/dds_convert.h"
#include "twin/dds/episode_stream.h"

namespace perch::twin {

namespace msg = perch_msgs::msg::dds_;
using training::LandingFeatures;

DdsEpisodeSource::DdsEpisodeSource(const training::TaskConfig& task)
    : task_(task),
      period_(training::physics_steps_per_action(task)),
      max_ticks_(training::max_policy_steps(task, training::TaskMode::kLearning)) {
  if (task.residual) {
    throw std::invalid_argument(
        "DDS episode source: task.residual is not mirrored (the streamed actions are the total ones); train "
        "residual policies with perch train --source local");
  }
}

namespace {

template <std::size_t N>
bool finite(const std::array<double, N>& a) {
  return std::all_of(a.begin(), a.end(), [](double v) { return std::isfinite(v); });
}

// Why a collected episode cannot be converted ("" when it can): the events, μ, the goal, the plate
// and every step (numbered 0..n−1, of this episode, finite, a unit quaternion, actions in [−1, 1]).
std::string episode_problem(const CollectedEpisode& in, std::size_t period) {
  const msg::EpisodeEvent_& st = in.started;
  if (st.kind() != msg::EPISODE_STARTED) return "start event of kind " + std::to_string(st.kind());
  // Motors cut once the goal was reached in flight: the steps after it are not the policy's doing,
  // and the learning reward (the curriculum's tolerances, at policy ticks) is not the commit's.
  if (st.perch_commit()) {
    return "flown as a benchmark episode, the perch commit armed (motors cut at the goal): start the set's twin "
           "with --learning-episodes (perch launch does for its trainer's sets)";
  }
  if (in.finished.step_count() != in.steps.size()) {
    return std::to_string(in.steps.size()) + " steps, FINISHED announced " + std::to_string(in.finished.step_count());
  }
  // μ: the order of physics::DynamicsParams::to_vector (the privileged vector of the trainer).
  const std::vector<std::string> names = physics::DynamicsParams::names();
  if (st.mu().size() != names.size() || st.mu_names().size() != names.size()) {
    return "μ has " + std::to_string(st.mu().size()) + " values, the task expects " + std::to_string(names.size());
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (st.mu_names()[i].to_string() != names[i]) {
      return "μ[" + std::to_string(i) + "] is '" + st.mu_names()[i].to_string() + "', expected '" + names[i] + "'";
    }
    if (!std::isfinite(st.mu()[i])) return "non-finite μ " + names[i];
  }
  if (!finite(st.goal_p_W()) || !finite(st.goal_v_W()) || !finite(st.goal_z_axis_W()) || !finite(st.goal_w_B())) {
    return "no goal in the start event (non-finite goal fields)";
  }
  if (!(std::abs(st.plate_angle_rad()) < M_PI / 2)) {
    return "plate angle " + std::to_string(st.plate_angle_rad()) + " rad outside (-pi/2, pi/2)";
  }
  for (std::size_t k = 0; k < in.steps.size(); ++k) {
    if (in.steps[k].step() != k) {
      return "step " + std::to_string(k) + " is numbered " + std::to_string(in.steps[k].step()) +
             " (a gap or reordering)";
    }
    if (in.steps[k].episode_id() != in.episode_id) {
      return "step " + std::to_string(k) + " belongs to episode " + std::to_string(in.steps[k].episode_id());
    }
    if (const std::string why = check(in.steps[k]); !why.empty()) return "step " + std::to_string(k) + ": " + why;
  }
  if (in.steps.size() < period + 1) {
    return "too short: " + std::to_string(in.steps.size()) + " steps, one policy tick needs " +
           std::to_string(period + 1);
  }
  return "";
}

// The action of the tick at streamed step `at`: the policy's when the set has one (echoed in the
// command), else the action that asks for the same position setpoint (control::setpoint_to_action).
Eigen::Vector2d tick_action(const EpisodeStepMsg& at, const control::PolicyActionParams& action_params) {
  if (at.has_action()) return {at.action()[0], at.action()[1]};
  control::PositionSetpoint sp;
  sp.p_des_W = {at.p_des_W()[0], at.p_des_W()[1], at.p_des_W()[2]};
  sp.v_des_W = {at.v_des_W()[0], at.v_des_W()[1], at.v_des_W()[2]};
  return control::clip_action(control::setpoint_to_action(sp, body_state(at), action_params));
}

// What the policy saw at each streamed step (observed_state), rebuilt from the truth with the
// twin's observation channel and the seed STARTED names (twin/dds/episode_stream.h: for task
// episodes training::observation_seed, as in-process); empty when μ has no noise and
// no latency (the policy saw the truth).
std::vector<physics::RigidBodyState> observed_states(const CollectedEpisode& in, const Eigen::VectorXd& mu) {
  const physics::RigidBodyState s0 = body_state(in.steps[0]);
  physics::ObservationChannel channel;
  channel.reset(physics::DynamicsParams::from_vector(mu), s0, in.started.observation_seed());
  if (channel.passes_truth()) return {};
  std::vector<physics::RigidBodyState> seen{s0};
  for (std::size_t k = 1; k < in.steps.size(); ++k) {
    const physics::RigidBodyState truth = body_state(in.steps[k]);
    channel.push(truth);
    seen.push_back(channel.observed(truth));
  }
  return seen;
}

// Columns into the episode's matrices.
void fill_rows(const std::vector<Eigen::VectorXd>& features, const std::vector<Eigen::VectorXd>& achieved,
               const std::vector<Eigen::VectorXd>& actions, training::Episode& ep) {
  const int L = static_cast<int>(actions.size());
  ep.features.resize(LandingFeatures::kDim, L + 1);
  ep.achieved_goal.resize(training::GoalLayout::kDim, L + 1);
  ep.action.resize(2, L);
  for (int t = 0; t <= L; ++t) {
    ep.features.col(t) = features[static_cast<std::size_t>(t)];
    ep.achieved_goal.col(t) = achieved[static_cast<std::size_t>(t)];
    if (t < L) ep.action.col(t) = actions[static_cast<std::size_t>(t)];
  }
}

// FINISHED's outcome is one of the judge's verdicts (a contact or the bounds decided it), not the
// twin's own "timeout", "aborted", "diverged" or "rejected_command" (twin_participant.cpp).
bool judged_by_contact_or_bounds(const std::string& outcome) {
  using physics::Outcome;
  for (Outcome o :
       {Outcome::kLanded, Outcome::kCrashed, Outcome::kSlidOff, Outcome::kTippedOver, Outcome::kOutOfBounds}) {
    if (outcome == physics::to_string(o)) return true;
  }
  return false;
}

}  // namespace

std::string DdsEpisodeSource::convert(const CollectedEpisode& in, SourcedEpisode& out, double tolerance_scale) const {
  const std::string who = in.twin_ns + " episode " + std::to_string(in.episode_id) + ": ";
  const std::size_t N = static_cast<std::size_t>(period_);
  if (const std::string why = episode_problem(in, N); !why.empty()) return who + why;
  const msg::EpisodeEvent_& st = in.started;
  const std::size_t n = in.steps.size();
  const training::Goal goal = goal_of(landing_goal_fields(st));
  physics::SceneParams scene;
  scene.plate_angle_rad = st.plate_angle_rad();
  const physics::PlateFrame plate = physics::plate_frame(scene);
  const control::PolicyActionParams action_params = training::task_action_params(task_);
  const physics::RigidBodyState s0 = body_state(in.steps[0]);
  // The in-process learning rollout stops after the physics step into state j (landing_rules.h).
  const auto terminal_at = [&](std::size_t j) {
    return training::learning_terminal(task_, plate, body_state(in.steps[j]).p_WB_W, s0.p_WB_W,
                                       in.steps[j].in_contact());
  };

  const Eigen::Map<const Eigen::VectorXd> mu_values(st.mu().data(), static_cast<Eigen::Index>(st.mu().size()));
  const std::vector<physics::RigidBodyState> seen = observed_states(in, mu_values);
  std::vector<Eigen::VectorXd> features{training::landing_features(s0, Eigen::Vector2d::Zero(), 0.0)};
  std::vector<Eigen::VectorXd> observed{features.front()};
  std::vector<Eigen::VectorXd> achieved{training::achieved_goal(s0)}, actions;
  training::EpisodeEnd end = training::EpisodeEnd::kTruncated;
  bool goal_reached = false, last_counts = true;
  std::size_t last_state = 0;
  // The twin's judge ended the episode by a contact or the bounds (its FINISHED outcome): what
  // ends the learning episode as terminal (LandingTask::step), though the state that did it, the
  // one after the last streamed step, is not streamed.
  const bool judged_terminal = judged_by_contact_or_bounds(in.finished.outcome().to_string());
  for (int t = 0; t < max_ticks_; ++t) {
    const std::size_t k = static_cast<std::size_t>(t) * N;
    // No step of this tick was streamed: end at this tick — terminal if the twin's judge ended
    // the episode on the next step (below).
    if (k + 1 >= n) {
      if (judged_terminal && !actions.empty()) end = training::EpisodeEnd::kTerminal;
      break;
    }
    // The physics steps of this tick; a terminal one cuts the transition short (LandingTask::step).
    // The steps of a last, partial tick are searched too.
    std::size_t next = k + N;
    bool cut = false;
    for (std::size_t j = k + 1; j <= std::min(k + N, n - 1); ++j) {
      if (terminal_at(j)) {
        next = j;
        cut = true;
        break;
      }
    }
    if (!cut && k + N >= n) {
      // The tick's end was not streamed. If the judge ended the episode by a contact or the
      // bounds, that came on the step after the last one streamed (a crash ends the twin's
      // episode at its first contact, and that state is not streamed): the episode ends there,
      // terminal, its last state the one streamed 1 physics step before. Otherwise end here.
      if (!judged_terminal) break;
      next = n - 1;
      cut = true;
    }
    if (cut) end = training::EpisodeEnd::kTerminal;
    const Eigen::Vector2d a = tick_action(in.steps[k], action_params);
    const physics::RigidBodyState sn = body_state(in.steps[next]);
    actions.push_back(a);
    // The episode clock counts policy steps taken (LandingTask::step counts the tick first, also
    // when a terminal physics step cuts it short).
    const double clock_s = training::episode_clock_s(task_, static_cast<std::uint64_t>(t + 1));
    features.push_back(training::landing_features(sn, a, clock_s));
    if (!seen.empty()) observed.push_back(training::landing_features(seen[next], a, clock_s));
    achieved.push_back(training::achieved_goal(sn));
    last_state = next;
    // A state in contact never counts as a goal (LandingTask::goal_counts; terminal_at stopped at
    // the first contact, so only the tick's last state can be one). The learning reward is the
    // in-process one (commit_drop_speed_mps included) at the curriculum's tolerances
    // (tolerance_scale, from the trainer's progress). Not mirrored here (partial):
    // TaskConfig::verify_landing — a DDS episode's goal is judged unverified —, commit_drop_from (the drop
    // rule, when set, judges a DDS episode from the start) and the incline curriculum
    // (the twins draw their inclines from the whole range).
    const bool counts = !(task_.reward_before_contact && in.steps[next].in_contact());
    if (!counts) last_counts = false;
    if (counts && training::learning_reward(task_, achieved.back(), goal, tolerance_scale) > 0.5) {
      goal_reached = true;
      end = training::EpisodeEnd::kTruncated;  // run_episode breaks before marking it terminal
      break;
    }
    if (counts && training::learning_goal_ends(task_, achieved.back(), goal)) {
      end = training::EpisodeEnd::kTerminal;  // run_episode's failed end at the goal box
      break;
    }
    if (end == training::EpisodeEnd::kTerminal) break;
  }
  if (actions.empty()) return who + "no full policy tick before the episode ended";

  training::Episode& ep = out.episode;
  fill_rows(features, achieved, actions, ep);
  if (!seen.empty()) {
    ep.observed_features.resize(LandingFeatures::kDim, static_cast<Eigen::Index>(observed.size()));
    for (std::size_t t = 0; t < observed.size(); ++t)
      ep.observed_features.col(static_cast<Eigen::Index>(t)) = observed[t];
  }
  ep.goal = goal;
  ep.privileged = mu_values;
  ep.context = Eigen::VectorXd::Constant(1, st.plate_angle_rad());
  ep.end = end;
  ep.last_state_counts = last_counts;
  out.goal_reached = goal_reached;
  out.steps_used = last_state + 1;
  return "";
}

}  // namespace perch::twin

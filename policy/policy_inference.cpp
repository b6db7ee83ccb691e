#include "policy/policy_inference.h"

#include <cmath>

#include "policy/weight_file.h"

namespace perch::policy {

PolicyInference::PolicyInference(const std::filesystem::path& weights_path)
    : PolicyInference([&] {
        Loaded loaded;
        loaded.params = read_weights(weights_path, loaded.spec);
        return loaded;
      }()) {}

PolicyInference::PolicyInference(const Loaded& loaded) : PolicyInference(loaded.spec, loaded.params) {}

PolicyInference::PolicyInference(const NetworkSpec& spec, const Vec<float>& params)
    : net_(spec, 1), late_(0, 1), out_(spec.output_dim, 1) {
  if (spec.late_input_dim != 0)
    throw WeightFileError("policy inference: not an actor (late_input_dim " + std::to_string(spec.late_input_dim) +
                          ", expected 0)");
  if (params.size() != net_.params().size())
    throw WeightFileError("policy inference: " + std::to_string(params.size()) + " parameters for an actor that has " +
                          std::to_string(net_.params().size()));
  net_.set_params(params);
}

InferenceState PolicyInference::make_state() const {
  InferenceState s;
  s.window = Mat<float>::Zero(spec().step_input_dim, spec().window);
  s.filled = 0;
  return s;
}

InferenceStatus PolicyInference::act(const float* goal, const float* obs, InferenceState& state, float* action) {
  const int G = goal_dim();
  const int O = obs_dim();
  const int T = spec().window;
  if (state.window.rows() != spec().step_input_dim || state.window.cols() != T) return InferenceStatus::kBadSize;
  for (int i = 0; i < G; ++i)
    if (!std::isfinite(goal[i])) return InferenceStatus::kNonFiniteInput;
  for (int i = 0; i < O; ++i)
    if (!std::isfinite(obs[i])) return InferenceStatus::kNonFiniteInput;
  // Shift the window one step and append [g, s, a_{t−1}] (first step: fill the whole window).
  if (state.filled > 0 && T > 1) {
    for (int t = 0; t + 1 < T; ++t) state.window.col(t) = state.window.col(t + 1);
  }
  auto newest = state.window.col(T - 1);
  newest.head(G) = Eigen::Map<const Eigen::VectorXf>(goal, G);
  newest.tail(O) = Eigen::Map<const Eigen::VectorXf>(obs, O);
  if (state.filled == 0) {
    for (int t = 0; t + 1 < T; ++t) state.window.col(t) = newest;
  }
  ++state.filled;
  net_.forward(state.window, late_, 1, out_);
  for (int i = 0; i < act_dim(); ++i) {
    if (!std::isfinite(out_(i, 0))) return InferenceStatus::kNonFiniteOutput;
    action[i] = out_(i, 0);
  }
  return InferenceStatus::kOk;
}

}  // namespace perch::policy

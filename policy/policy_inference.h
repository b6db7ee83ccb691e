#pragma once
// Runs a trained actor outside training: one observation in, one action out, no allocation after
// load. This is what the policy participant and the README demo use.
//
// Recurrent actors were trained on windows of T steps that start from a zero LSTM state
// (training/td3.h), so inference keeps the same thing as its recurrent state: the last T
// per-step inputs. At an episode's start the window is filled with the first step's input,
// the padding the replay buffer uses for windows reaching before the episode start.

#include <filesystem>

#include "policy/matrix.h"
#include "policy/network.h"

namespace perch::policy {

/// What one act() call did.
enum class InferenceStatus { kOk, kNonFiniteInput, kNonFiniteOutput, kBadSize };

/// The recurrent state of one running policy: the window of per-step inputs [g, s, a_{t−1}].
struct InferenceState {
  Mat<float> window;  ///< step_input_dim × T, column T−1 the newest
  int filled = 0;     ///< steps seen since reset (0 = the next act() starts an episode)
};

class PolicyInference {
 public:
  /// Loads an actor weights file (throws WeightFileError with what was wrong).
  explicit PolicyInference(const std::filesystem::path& weights_path);
  /// Uses a spec and parameter vector directly (trainer → policy weights over DDS).
  PolicyInference(const NetworkSpec& spec, const Vec<float>& params);

  const NetworkSpec& spec() const { return net_.spec(); }
  int goal_dim() const { return spec().goal_dim; }
  int obs_dim() const { return spec().step_input_dim - spec().goal_dim; }
  int act_dim() const { return spec().output_dim; }

  /// A fresh state for a new episode (allocates; call outside the control loop).
  InferenceState make_state() const;
  /// Starts a new episode in state (no allocation).
  static void reset(InferenceState& state) { state.filled = 0; }

  /// goal (goal_dim), obs (obs_dim, including a_{t−1}) → action (act_dim) ∈ [−1, 1].
  /// Advances state by one step. No allocation; returns a status instead of throwing.
  [[nodiscard]] InferenceStatus act(const float* goal, const float* obs, InferenceState& state, float* action);

 private:
  struct Loaded {
    NetworkSpec spec;
    Vec<float> params;
  };
  explicit PolicyInference(const Loaded& loaded);

  Network<float> net_;
  Mat<float> late_;  // 0 × 1 (actors have no late input)
  Mat<float> out_;   // act_dim × 1
};

}  // namespace perch::policy

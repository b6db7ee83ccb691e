#pragma once
// LunarLanderContinuous on Box2D 2.4, ported from Gymnasium (gymnasium/envs/box2d/lunar_lander.py,
// Gymnasium v1.3.0-73-g3f0476a8c, LunarLander-v3 with continuous=True; max_episode_steps = 1000)
// so perch's TD3 can be compared with published numbers (docs/rl-reference.md).
//
// The published constants: FPS 50, SCALE 30, main / side engine power 13 / 0.6, the lander
// polygon, legs on revolute joints (limits, motor torque 40 as the spring), 11-chunk terrain
// with a flat pad, a random initial push of up to 1000 N, world.Step(1/FPS, 180, 60), engine
// impulses at the engine offsets with dispersion, the shaping reward, −100 on a crash or leaving
// the screen and +100 when the lander comes to rest (Box2D puts it to sleep).
//
// Deviations from the reference, all deliberate:
// - Box2D 2.4.1 (Debian's libbox2d-dev) instead of pybox2d's 2.3; the same solver settings.
// - The random streams are perch's (std::mt19937_64), not NumPy's: same distributions.
// - The episode start is the state after Gymnasium's reset (the world built, the push applied,
//   one step with no action), and reset() puts the bodies into any recorded state: the terrain
//   is in EpisodeStart::context, the three bodies' poses and velocities in the features. A reset
//   to a state mid-flight loses Box2D's warm-start impulses and sleep timers (the next steps
//   then differ from the original flight in the last bits); a fresh start loses nothing that
//   matters, as the bodies have not touched anything yet.
// - No wind, no rendering particles (render-only in the reference).

#include <memory>
#include <random>

#include "training/goal_env.h"

namespace perch::training::reference {

/// Features: what the observation and a reset need. Indices into LunarLander::features().
struct LunarFeatures {
  static constexpr int kLander = 0;     ///< lander x, y (m), angle (rad), vx, vy (m/s), ω (rad/s)
  static constexpr int kLeft = 6;       ///< leg 0 (the −x… leg of the reference's i = −1): the same 6
  static constexpr int kRight = 12;     ///< leg 1: the same 6
  static constexpr int kContacts = 18;  ///< leg 0, leg 1 ground contact, 0 or 1
  static constexpr int kDim = 20;
};

struct LunarLanderParams {
  double gravity = -10.0;  ///< m/s², (−12, 0)
  int max_steps = 1000;    ///< LunarLander-v3's TimeLimit
};

class LunarLander final : public GoalEnv {
 public:
  static constexpr int kChunks = 11;
  static constexpr int kObsDim = 8;

  explicit LunarLander(LunarLanderParams params = {});
  ~LunarLander() override;

  [[nodiscard]] const GoalTaskSpec& spec() const override { return spec_; }
  [[nodiscard]] int max_steps() const override { return params_.max_steps; }
  /// context = [terrain heights of the 11 chunk points (m), the seed of the engines' dispersion].
  [[nodiscard]] EpisodeStart sample_start(std::mt19937_64& rng, double angle_rad) override;
  void reset(const EpisodeStart& start) override;
  /// a = [main, lateral] in [−1, 1]: main off below 0, else 50–100 % throttle; the side engines
  /// fire only for |lateral| > 0.5 (50–100 %).
  [[nodiscard]] StepStatus step(const Eigen::VectorXd& action) override;
  /// The reference's heuristic lander (lunar_lander.py `heuristic`, continuous): a PD on angle
  /// and height, a stable non-optimized controller.
  [[nodiscard]] Eigen::VectorXd demonstrator_action() override;
  [[nodiscard]] Eigen::VectorXd features() const override;
  [[nodiscard]] Eigen::VectorXd achieved_goal() const override { return Eigen::VectorXd(0); }
  [[nodiscard]] bool has_step_reward() const override { return true; }
  [[nodiscard]] double step_reward() const override { return reward_; }

  /// Gymnasium's 8-value observation of a feature vector (position and velocities scaled to the
  /// viewport, angle, 20 ω / FPS, contacts).
  [[nodiscard]] static Eigen::Matrix<double, kObsDim, 1> observation(const Eigen::Ref<const Eigen::VectorXd>& features);
  /// The shaping potential of an observation (the reward is its change, less the fuel).
  [[nodiscard]] static double shaping(const Eigen::Matrix<double, kObsDim, 1>& obs);
  /// Whether the lander is awake (false: at rest, the episode ends with +100).
  [[nodiscard]] bool awake() const;
  /// The lander's mass (kg, Box2D's from the polygon and density 5).
  [[nodiscard]] double lander_mass() const;

 private:
  struct World;
  // Builds the terrain and the bodies at the reference's initial pose.
  void build(const Eigen::VectorXd& context);

  LunarLanderParams params_;
  GoalTaskSpec spec_;
  std::unique_ptr<World> world_;
  std::mt19937_64 dispersion_rng_;
  double reward_ = 0.0, prev_shaping_ = 0.0;
};

}  // namespace perch::training::reference

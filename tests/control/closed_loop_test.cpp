// The closed-loop rollout: policy rate, the held position-form setpoint, determinism, end
// conditions, and no heap allocation per step.
#include "control/closed_loop.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "physics/airframe.h"
#include "physics/scene.h"

// Counts heap allocations while enabled (this test binary only).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace perch::control {
namespace {

struct Fixture {
  physics::Airframe airframe = physics::load_airframe_by_name("x500");
  GeometricControllerParams gains = load_controller_params_by_name("x500");
};

physics::RigidBodyState start_state() {
  physics::RigidBodyState s;
  s.p_WB_W = Eigen::Vector3d(0.05, 0.1, 2.0);
  s.v_WB_W = Eigen::Vector3d(0.0, -0.3, 0.1);
  return s;
}

Eigen::Vector2d wiggle(const physics::RigidBodyState& s, double t) {
  return Eigen::Vector2d(1.5 * std::sin(3.0 * t), 0.4 * std::cos(2.0 * t) - 0.1 * s.v_WB_W.z());
}

// Given a policy at 10 physics steps per tick, when an episode runs, then each record is 20 ms
// after the previous, its action is the clipped policy output, and its setpoint is the position
// form of that action at the tick's state.
TEST(ClosedLoop, PolicyRateAndHeldSetpoint) {
  Fixture f;
  ClosedLoopOptions options;
  options.max_policy_steps = 50;
  ClosedLoop loop(f.airframe, physics::SceneParams{}, f.gains, options);
  loop.reset(start_state());
  std::vector<PolicyStepRecord> records;
  const RolloutEnd end = loop.run(wiggle, records);
  EXPECT_EQ(end, RolloutEnd::kMaxSteps);
  ASSERT_EQ(records.size(), 50u);
  EXPECT_DOUBLE_EQ(loop.policy_dt_s(), 0.02);
  for (std::size_t k = 0; k < records.size(); ++k) {
    const PolicyStepRecord& r = records[k];
    EXPECT_EQ(r.index, static_cast<int>(k));
    EXPECT_NEAR(r.time_s, 0.02 * static_cast<double>(k), 1e-12);
    EXPECT_EQ(r.action, clip_action(wiggle(r.state, r.time_s)));
    const PositionSetpoint sp = action_to_setpoint(r.action, r.state, options.action);
    EXPECT_EQ(r.setpoint.p_des_W, sp.p_des_W);
    if (k > 0) {
      EXPECT_EQ(r.state.p_WB_W, records[k - 1].next_state.p_WB_W);
    }
  }
  EXPECT_NEAR(loop.twin().time_s(), 1.0, 1e-12);
}

// Given the same start and policy, when run twice, then the records are bit-identical; and
// stepping with the position-form setpoint (what DDS carries) equals stepping with the action.
TEST(ClosedLoop, DeterministicAndEqualToThePositionFormPath) {
  Fixture f;
  ClosedLoopOptions options;
  options.max_policy_steps = 40;
  ClosedLoop a(f.airframe, physics::SceneParams{}, f.gains, options);
  ClosedLoop b(f.airframe, physics::SceneParams{}, f.gains, options);
  a.reset(start_state());
  b.reset(start_state());
  for (int k = 0; k < options.max_policy_steps; ++k) {
    const Eigen::Vector2d act = wiggle(a.twin().state(), a.twin().time_s());
    const PolicyStepRecord ra = a.step(act);
    const PolicyStepRecord rb = b.step(action_to_setpoint(clip_action(act), b.twin().state(), options.action));
    ASSERT_EQ(ra.next_state.p_WB_W, rb.next_state.p_WB_W) << "step " << k;
    ASSERT_EQ(ra.next_state.q_WB.coeffs(), rb.next_state.q_WB.coeffs()) << "step " << k;
    ASSERT_EQ(ra.rotor_speed_cmd_radps, rb.rotor_speed_cmd_radps) << "step " << k;
  }
}

// Given a setpoint inside the camera housing, when run, then the rollout stops at the first
// camera contact and says so.
TEST(ClosedLoop, StopsAtCameraContact) {
  Fixture f;
  ClosedLoopOptions options;
  options.max_policy_steps = 500;
  ClosedLoop loop(f.airframe, physics::SceneParams{}, f.gains, options);
  physics::RigidBodyState s0;
  s0.p_WB_W = Eigen::Vector3d(0.0, -0.5, 1.7);
  loop.reset(s0);
  const physics::SceneParams scene;
  const Eigen::Vector3d p_housing(scene.pole_base_W.x(), scene.pole_base_W.y(), scene.pole_height_m);
  std::vector<PolicyStepRecord> records;
  // Steer straight at the housing with a saturated action.
  const RolloutEnd end = loop.run(
      [&](const physics::RigidBodyState& s, double) {
        return clip_action(Eigen::Vector2d(s.p_WB_W.y() - p_housing.y(), s.p_WB_W.z() - p_housing.z()));
      },
      records);
  EXPECT_EQ(end, RolloutEnd::kCameraContact);
  ASSERT_FALSE(records.empty());
  EXPECT_TRUE(records.back().camera_contact);
  EXPECT_LT(records.size(), 500u);
}

// Given a stop predicate, then the rollout ends when it first says so.
TEST(ClosedLoop, StopPredicate) {
  Fixture f;
  ClosedLoop loop(f.airframe, physics::SceneParams{}, f.gains);
  loop.reset(start_state());
  std::vector<PolicyStepRecord> records;
  const RolloutEnd end = loop.run(wiggle, records, [](const PolicyStepRecord& r) { return r.index == 7; });
  EXPECT_EQ(end, RolloutEnd::kPolicyStop);
  EXPECT_EQ(records.size(), 8u);
}

// Given a running episode, when 200 policy steps (2000 controller + physics steps) run, then the
// loop allocates nothing on the heap beyond what the bare twin steps allocate.
TEST(ClosedLoop, NoHeapAllocationPerStep) {
  Fixture f;
  ClosedLoop loop(f.airframe, physics::SceneParams{}, f.gains);
  loop.reset(start_state());
  (void)loop.step(Eigen::Vector2d(0.2, 0.1));

  physics::Twin bare(f.airframe, physics::SceneParams{});
  bare.reset(start_state());
  const Eigen::VectorXd cmd = Eigen::VectorXd::Constant(4, physics::hover_rotor_speed_radps(f.airframe));
  (void)bare.step(cmd);

  // The counter itself works.
  g_allocations = 0;
  g_count_allocations = true;
  {
    const std::vector<double> probe(16, 1.0);
    (void)probe;
  }
  g_count_allocations = false;
  ASSERT_EQ(g_allocations.load(), 1);

  g_allocations = 0;
  g_count_allocations = true;
  for (int k = 0; k < 2000; ++k) (void)bare.step(cmd);
  g_count_allocations = false;
  const long twin_allocations = g_allocations.load();

  g_allocations = 0;
  g_count_allocations = true;
  for (int k = 0; k < 200; ++k) (void)loop.step(Eigen::Vector2d(0.3 * std::sin(k * 0.1), 0.1));
  g_count_allocations = false;
  EXPECT_LE(g_allocations.load(), twin_allocations) << "twin alone: " << twin_allocations;
  std::printf("heap allocations in 2000 steps: twin alone %ld, closed loop %ld\n", twin_allocations,
              g_allocations.load());
}

// The per-physics-step hook (the landing task's rules run there): called after every physics step,
// and returning false ends the policy step at once.
TEST(ClosedLoop, PhysicsStepHookSeesEveryStepAndCanEndThePolicyStep) {
  Fixture f;
  ClosedLoop loop(f.airframe, physics::SceneParams{}, f.gains);
  loop.reset(start_state());
  int calls = 0;
  std::uint64_t last_index = 0;
  const auto count_all = [&](const physics::Twin& twin, physics::StepStatus) {
    ++calls;
    last_index = twin.step_index();
    return true;
  };
  (void)loop.step(Eigen::Vector2d(0.1, -0.1), count_all);
  EXPECT_EQ(calls, loop.options().physics_steps_per_policy_step);
  EXPECT_EQ(last_index, static_cast<std::uint64_t>(loop.options().physics_steps_per_policy_step));
  calls = 0;
  const auto stop_after_three = [&](const physics::Twin&, physics::StepStatus) { return ++calls < 3; };
  (void)loop.step(Eigen::Vector2d(0.1, -0.1), stop_after_three);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(loop.twin().step_index(), static_cast<std::uint64_t>(loop.options().physics_steps_per_policy_step + 3));
}

// Motors cut (the perch commit): every rotor gets its minimum speed while set; reset() turns them on.
TEST(ClosedLoop, MotorsIdleCommandsTheMinimumSpeedUntilReset) {
  Fixture f;
  ClosedLoop loop(f.airframe, physics::SceneParams{}, f.gains);
  loop.reset(start_state());
  loop.set_motors_idle(true);
  const PolicyStepRecord idle = loop.step(Eigen::Vector2d(0.5, 0.5));
  for (Eigen::Index i = 0; i < idle.rotor_speed_cmd_radps.size(); ++i) {
    EXPECT_EQ(idle.rotor_speed_cmd_radps[i], f.airframe.rotor_speed_min_radps) << i;
  }
  EXPECT_LT(idle.next_state.v_WB_W.z(), idle.state.v_WB_W.z());  // it falls
  loop.reset(start_state());
  const PolicyStepRecord on = loop.step(Eigen::Vector2d(0.5, 0.5));
  EXPECT_GT(on.rotor_speed_cmd_radps.maxCoeff(), f.airframe.rotor_speed_min_radps);
}

TEST(ClosedLoop, RejectsBadOptions) {
  Fixture f;
  ClosedLoopOptions options;
  options.physics_steps_per_policy_step = 0;
  EXPECT_THROW(ClosedLoop(f.airframe, physics::SceneParams{}, f.gains, options), std::invalid_argument);
  options.physics_steps_per_policy_step = 10;
  options.action.scale_m = 0.0;
  EXPECT_THROW(ClosedLoop(f.airframe, physics::SceneParams{}, f.gains, options), std::invalid_argument);
}

}  // namespace
}  // namespace perch::control

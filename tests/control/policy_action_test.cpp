// The §6.1.3 learning action: error form and position form, both ways.
#include "control/policy_action.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace perch::control {
namespace {

physics::RigidBodyState random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-20.0, 20.0);
  std::uniform_real_distribution<double> vel(-5.0, 5.0);
  physics::RigidBodyState s;
  s.p_WB_W = Eigen::Vector3d(pos(rng), pos(rng), pos(rng));
  s.v_WB_W = Eigen::Vector3d(vel(rng), vel(rng), vel(rng));
  s.q_WB = Eigen::Quaterniond(Eigen::Vector4d(vel(rng), vel(rng), vel(rng), vel(rng)).normalized());
  return s;
}

// Given a clipped action, when turned into the error form, then e_p = [x − x_des, s a0, s a1]
// and e_v = ṙ exactly (thesis §6.1.3).
TEST(PolicyAction, ErrorFormIsTheThesisDefinition) {
  std::mt19937_64 rng(7);
  const PolicyActionParams params{0.75, 0.3, 0.2};
  const physics::RigidBodyState s = random_state(rng);
  const Eigen::Vector2d a(0.4, -0.9);
  const ErrorSetpoint e = action_to_error(a, s, params);
  EXPECT_EQ(e.e_p_W.x(), s.p_WB_W.x() - 0.3);
  EXPECT_EQ(e.e_p_W.y(), 0.75 * 0.4);
  EXPECT_EQ(e.e_p_W.z(), 0.75 * -0.9);
  EXPECT_EQ(e.e_v_W, s.v_WB_W);
  EXPECT_EQ(e.a_des_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(e.yaw_des, 0.2);
}

// Given 10 000 random states and actions (some outside [−1, 1]), when converted to the position
// form and back, then the action returns clipped to within rounding of |p| / s, and the position
// form in error form equals the error form (p − p_des = e_p, v − v_des = e_v).
TEST(PolicyAction, PositionFormRoundTrip) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> act(-1.5, 1.5);
  const PolicyActionParams params{1.0, 0.0, 0.0};
  for (int n = 0; n < 10000; ++n) {
    const physics::RigidBodyState s = random_state(rng);
    const Eigen::Vector2d a(act(rng), act(rng));
    const Eigen::Vector2d ac = clip_action(a);
    const PositionSetpoint sp = action_to_setpoint(a, s, params);
    const double tol = 4.0 * std::numeric_limits<double>::epsilon() * s.p_WB_W.cwiseAbs().maxCoeff() / params.scale_m;
    const Eigen::Vector2d back = setpoint_to_action(sp, s, params);
    ASSERT_LE((back - ac).cwiseAbs().maxCoeff(), tol) << "action " << a.transpose();
    ASSERT_EQ(sp.v_des_W, Eigen::Vector3d::Zero());
    ASSERT_EQ(sp.p_des_W.x(), params.x_des_m);
    const ErrorSetpoint from_sp = to_error_form(s, sp);
    const ErrorSetpoint direct = action_to_error(a, s, params);
    ASSERT_EQ(from_sp.e_p_W.x(), direct.e_p_W.x());
    ASSERT_LE((from_sp.e_p_W - direct.e_p_W).cwiseAbs().maxCoeff(), tol * params.scale_m);
    ASSERT_EQ(from_sp.e_v_W, direct.e_v_W);
  }
}

// Given a setpoint that the action space can represent, when converted to an action and back,
// then the setpoint returns (the other direction of the round trip).
TEST(PolicyAction, SetpointToActionToSetpoint) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> off(-1.0, 1.0);
  const PolicyActionParams params{2.0, 0.0, 0.0};
  for (int n = 0; n < 1000; ++n) {
    const physics::RigidBodyState s = random_state(rng);
    PositionSetpoint sp;
    sp.p_des_W = Eigen::Vector3d(0.0, s.p_WB_W.y() + 2.0 * off(rng), s.p_WB_W.z() + 2.0 * off(rng));
    const PositionSetpoint back = action_to_setpoint(setpoint_to_action(sp, s, params), s, params);
    const double tol = 8.0 * std::numeric_limits<double>::epsilon() * s.p_WB_W.cwiseAbs().maxCoeff();
    ASSERT_LE((back.p_des_W - sp.p_des_W).cwiseAbs().maxCoeff(), tol);
  }
}

// Given out-of-range or non-finite actions, then they are clipped to [−1, 1] and NaN becomes 0.
TEST(PolicyAction, ClipAction) {
  EXPECT_EQ(clip_action(Eigen::Vector2d(3.0, -7.0)), Eigen::Vector2d(1.0, -1.0));
  EXPECT_EQ(clip_action(Eigen::Vector2d(NAN, 0.5)), Eigen::Vector2d(0.0, 0.5));
  EXPECT_EQ(clip_action(Eigen::Vector2d(INFINITY, -INFINITY)), Eigen::Vector2d(1.0, -1.0));
}

TEST(PolicyAction, ValidateNamesBadScale) {
  try {
    validate(PolicyActionParams{-1.0, 0.0, 0.0});
    FAIL() << "negative scale accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scale_m"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos);
  }
}

}  // namespace
}  // namespace perch::control

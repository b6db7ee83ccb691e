#include "policy/architectures.h"

#include <gtest/gtest.h>

namespace perch::policy {
namespace {

TEST(Architectures, OnlyTheCriticSeesPrivilegedParametersAndTheAction) {
  PolicyDims d;
  d.goal_dim = 12;
  d.obs_dim = 20;
  d.act_dim = 2;
  d.privileged_dim = 9;
  const NetworkSpec a = actor_spec(d), c = critic_spec(d);
  EXPECT_EQ(a.step_input_dim, 32);
  EXPECT_EQ(a.late_input_dim, 0);
  EXPECT_EQ(a.output_dim, 2);
  EXPECT_EQ(a.head, Head::kTanh);
  EXPECT_TRUE(a.layer_norm);
  EXPECT_EQ(c.step_input_dim, 41);
  EXPECT_EQ(c.late_input_dim, 2);
  EXPECT_EQ(c.output_dim, 1);
  EXPECT_EQ(c.head, Head::kLinear);
  EXPECT_EQ(a.window, 8);
  EXPECT_TRUE(a.recurrent && c.recurrent);
}

TEST(Architectures, RejectsAWindowForTheMlp) {
  PolicyDims d;
  d.obs_dim = 5;
  d.recurrent = false;
  d.window = 8;
  EXPECT_THROW(actor_spec(d), std::invalid_argument);
}

}  // namespace
}  // namespace perch::policy

#include "twin/dds/policy_weights_message.h"

#include <random>
#include <string>

#include <gtest/gtest.h>

#include "policy/architectures.h"
#include "policy/weight_file.h"

namespace perch::twin {
namespace {

// A small actor (the landing task's shape, narrow so the test is quick).
policy::NetworkSpec small_actor(bool recurrent = false, int hidden = 16) {
  policy::PolicyDims dims;
  dims.goal_dim = 12;
  dims.obs_dim = 18;
  dims.act_dim = 2;
  dims.hidden = hidden;
  dims.recurrent = recurrent;
  dims.window = recurrent ? 4 : 1;
  return policy::actor_spec(dims);
}

policy::Vec<float> random_params(const policy::NetworkSpec& spec, std::uint64_t seed) {
  policy::Network<float> net(spec, 1);
  std::mt19937_64 rng(seed);
  net.init(rng);
  return net.params();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(PolicyWeightsMessage, RoundTripIsExactAndHeaderDescribesTheNetwork) {
  const auto spec = small_actor();
  const auto params = random_params(spec, 7);
  const PolicyWeightsMsg msg = to_message(spec, params, 3);
  EXPECT_EQ(msg.version(), 3u);
  EXPECT_EQ(msg.architecture().to_string(), "mlp");
  EXPECT_EQ(msg.obs_dim(), 30u);  // g (12) + s and a_{t−1} (18)
  EXPECT_EQ(msg.act_dim(), 2u);
  EXPECT_EQ(msg.hidden(), (std::vector<std::uint32_t>{16, 16, 16}));
  EXPECT_EQ(msg.blob(), policy::encode_weights(spec, params));

  const DecodedWeights back = from_message(msg);
  EXPECT_EQ(back.version, 3u);
  EXPECT_EQ(back.spec, spec);
  ASSERT_EQ(back.params.size(), params.size());
  for (Eigen::Index i = 0; i < params.size(); ++i) ASSERT_EQ(back.params[i], params[i]) << i;

  // From the file bytes the same message results.
  const PolicyWeightsMsg from_bytes = to_message(policy::encode_weights(spec, params), 3);
  EXPECT_EQ(from_bytes, msg);
  EXPECT_EQ(architecture_name(small_actor(true)), "lstm");
}

TEST(PolicyWeightsMessage, TheHeaderListsEachHiddenLayersWidth) {
  policy::NetworkSpec spec = small_actor();
  spec.layers = 2;
  spec.last_hidden = 12;
  const PolicyWeightsMsg msg = to_message(spec, random_params(spec, 8), 2);
  EXPECT_EQ(msg.hidden(), (std::vector<std::uint32_t>{16, 12}));
  EXPECT_EQ(from_message(msg).spec, spec);
  DecodedWeights out;
  const std::string why = accept_weights(msg, small_actor(), 1, out);  // the running network has three layers
  EXPECT_TRUE(contains(why, "hidden [16, 12], expected [16, 16, 16]")) << why;
}

TEST(PolicyWeightsMessage, ShippedModelFileMakesAMessage) {
  const auto msg = weights_file_message(PERCH_SOURCE_DIR "/policy/models/landing_mlp_seed1.pnw", 1);
  const DecodedWeights w = from_message(msg);
  EXPECT_EQ(msg.obs_dim(), static_cast<std::uint32_t>(w.spec.step_input_dim));
  EXPECT_THROW((void)weights_file_message("/nonexistent/model.pnw", 1), policy::WeightFileError);
}

TEST(PolicyWeightsMessage, AcceptsOnlyNewerVersionsOfTheRunningArchitecture) {
  const auto spec = small_actor();
  const auto msg = to_message(spec, random_params(spec, 1), 5);
  DecodedWeights out;
  EXPECT_EQ(accept_weights(msg, spec, 4, out), "");
  EXPECT_EQ(out.version, 5u);
  EXPECT_EQ(out.spec, spec);

  DecodedWeights untouched;
  const std::string same = accept_weights(msg, spec, 5, untouched);
  EXPECT_TRUE(contains(same, "version 5")) << same;
  EXPECT_TRUE(contains(same, "running version 5")) << same;
  EXPECT_EQ(untouched.version, 0u);
}

TEST(PolicyWeightsMessage, WrongArchitectureIsRejectedNamingTheField) {
  const auto running = small_actor();
  DecodedWeights out;
  // Wider hidden layers.
  const auto wide = small_actor(false, 32);
  std::string why = accept_weights(to_message(wide, random_params(wide, 2), 9), running, 0, out);
  EXPECT_TRUE(contains(why, "hidden [32, 32, 32], expected [16, 16, 16]")) << why;
  // Recurrent instead of MLP.
  const auto lstm = small_actor(true);
  why = accept_weights(to_message(lstm, random_params(lstm, 2), 9), running, 0, out);
  EXPECT_TRUE(contains(why, "architecture \"lstm\", expected \"mlp\"")) << why;
  // A lying header: claims the running shape, carries another network.
  auto lying = to_message(wide, random_params(wide, 2), 9);
  lying.hidden({16, 16, 16});
  why = accept_weights(lying, running, 0, out);
  EXPECT_TRUE(contains(why, "wrong architecture")) << why;
  EXPECT_THROW((void)from_message(lying), policy::WeightFileError);
  // Other obs_dim / act_dim.
  auto obs = to_message(running, random_params(running, 2), 9);
  obs.obs_dim(31);
  why = accept_weights(obs, running, 0, out);
  EXPECT_TRUE(contains(why, "obs_dim 31, expected 30")) << why;
  obs.obs_dim(30);
  obs.act_dim(4);
  why = accept_weights(obs, running, 0, out);
  EXPECT_TRUE(contains(why, "act_dim 4, expected 2")) << why;
  EXPECT_EQ(out.version, 0u);
}

TEST(PolicyWeightsMessage, CorruptedOrTruncatedBlobIsRejected) {
  const auto spec = small_actor();
  DecodedWeights out;
  auto msg = to_message(spec, random_params(spec, 3), 2);
  auto blob = msg.blob();
  blob[100] ^= 0x01;
  msg.blob(blob);
  std::string why = accept_weights(msg, spec, 1, out);
  EXPECT_TRUE(contains(why, "checksum mismatch")) << why;
  blob.resize(40);
  msg.blob(blob);
  why = accept_weights(msg, spec, 1, out);
  EXPECT_TRUE(contains(why, "truncated")) << why;
  msg.blob({});
  why = accept_weights(msg, spec, 1, out);
  EXPECT_TRUE(contains(why, "bad magic")) << why;
  EXPECT_THROW((void)from_message(msg), policy::WeightFileError);
  EXPECT_EQ(out.version, 0u);
}

}  // namespace
}  // namespace perch::twin

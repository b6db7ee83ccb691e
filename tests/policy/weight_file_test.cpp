#include "policy/weight_file.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include <gtest/gtest.h>

#include "policy/architectures.h"
#include "tests/temp_path.h"

namespace perch::policy {
namespace {

PolicyDims dims() {
  PolicyDims d;
  d.goal_dim = 3;
  d.obs_dim = 4;
  d.act_dim = 2;
  d.privileged_dim = 1;
  d.hidden = 8;
  d.window = 3;
  return d;
}

std::vector<std::uint8_t> valid_bytes(Network<float>& net) {
  std::mt19937_64 rng(3);
  net.init(rng);
  return encode_weights(net.spec(), net.params());
}

void reseal(std::vector<std::uint8_t>& bytes) {
  const std::uint32_t crc = crc32(bytes.data(), bytes.size() - 4);
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
}

std::string error_of(const std::vector<std::uint8_t>& bytes, const NetworkSpec* expected) {
  NetworkSpec spec;
  try {
    decode_weights(bytes, "test.pnw", spec, expected);
  } catch (const WeightFileError& e) {
    return e.what();
  }
  return "";
}

TEST(WeightFile, Crc32MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(WeightFile, RoundTripThroughAFile) {
  Network<float> a(actor_spec(dims()), 1), b(actor_spec(dims()), 1);
  std::mt19937_64 rng(1);
  a.init(rng);
  const auto path = perch::test::temp_path("perch_weight_file_test.pnw");
  save_weights(a, path);
  load_weights(path, b);
  EXPECT_EQ(a.params(), b.params());
  // The loaded network computes with the loaded weights (its layers view the params buffer; a
  // load that swapped the buffer out from under them once left them on the old, freed one).
  const NetworkSpec& s = a.spec();
  Mat<float> x = Mat<float>::Random(s.step_input_dim, s.window), late(s.late_input_dim, 1);
  Mat<float> ya(s.output_dim, 1), yb(s.output_dim, 1);
  a.forward(x, late, 1, ya);
  b.forward(x, late, 1, yb);
  EXPECT_EQ(ya, yb);
  NetworkSpec spec;
  EXPECT_EQ(read_weights(path, spec), a.params());
  EXPECT_EQ(spec, a.spec());
  std::filesystem::remove(path);
}

TEST(WeightFile, EachCorruptionHasItsOwnMessage) {
  Network<float> net(critic_spec(dims()), 1);
  const std::vector<std::uint8_t> good = valid_bytes(net);
  ASSERT_EQ(error_of(good, &net.spec()), "");

  auto bad_magic = good;
  bad_magic[0] = 'X';
  EXPECT_NE(error_of(bad_magic, nullptr).find("bad magic"), std::string::npos);

  auto bad_version = good;
  bad_version[8] = 9;
  reseal(bad_version);
  EXPECT_NE(error_of(bad_version, nullptr).find("unsupported format version 9"), std::string::npos);

  auto truncated = good;
  truncated.resize(good.size() - 10);
  EXPECT_NE(error_of(truncated, nullptr).find("truncated"), std::string::npos);
  auto header_only = good;
  header_only.resize(30);
  EXPECT_NE(error_of(header_only, nullptr).find("truncated"), std::string::npos);

  auto flipped = good;
  flipped[100] ^= 0x01;
  EXPECT_NE(error_of(flipped, nullptr).find("checksum mismatch"), std::string::npos);

  auto nan = good;
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + 60 + 4 * 5, &q, 4);
  reseal(nan);
  EXPECT_NE(error_of(nan, nullptr).find("non-finite parameter at index 5"), std::string::npos);

  Network<float> actor(actor_spec(dims()), 1);
  const std::string wrong = error_of(good, &actor.spec());
  EXPECT_NE(wrong.find("wrong architecture"), std::string::npos) << wrong;

  auto invalid = good;
  const std::int32_t zero_hidden = 0;
  std::memcpy(invalid.data() + 28, &zero_hidden, 4);
  reseal(invalid);
  EXPECT_NE(error_of(invalid, nullptr).find("invalid architecture"), std::string::npos);

  auto trailing = good;
  trailing.push_back(0);
  EXPECT_NE(error_of(trailing, nullptr).find("trailing data"), std::string::npos);

  // Every message names the source.
  EXPECT_EQ(error_of(flipped, nullptr).rfind("test.pnw: ", 0), 0u);
}

// Version 2 exists for late_at_input; every other network is written as version 1, as before.
TEST(WeightFile, AnActionAtInputCriticIsVersion2AndEveryOtherNetworkVersion1) {
  PolicyDims d = dims();
  d.recurrent = false;
  d.window = 1;
  Network<float> late(critic_spec(d), 1);
  const std::vector<std::uint8_t> v1 = valid_bytes(late);
  std::uint32_t version = 0, arch = 0;
  std::memcpy(&version, v1.data() + 8, 4);
  std::memcpy(&arch, v1.data() + 12, 4);
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(arch, 36u);
  EXPECT_EQ(v1.size(), 60 + 4 * static_cast<std::size_t>(late.params().size()) + 4);

  d.critic_action_at_input = true;
  Network<float> early(critic_spec(d), 1);
  const std::vector<std::uint8_t> v2 = valid_bytes(early);
  std::memcpy(&version, v2.data() + 8, 4);
  std::memcpy(&arch, v2.data() + 12, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(arch, 40u);
  NetworkSpec spec;
  EXPECT_EQ(decode_weights(v2, "v2.pnw", spec), early.params());
  EXPECT_TRUE(spec.late_at_input);
  EXPECT_EQ(spec, early.spec());
  // The two critics differ in shape: neither file loads as the other.
  EXPECT_NE(error_of(v2, &late.spec()).find("wrong architecture"), std::string::npos);
  EXPECT_NE(error_of(v1, &early.spec()).find("wrong architecture"), std::string::npos);

  auto bad_flag = v2;
  const std::uint32_t two = 2;
  std::memcpy(bad_flag.data() + 52, &two, 4);
  reseal(bad_flag);
  EXPECT_NE(error_of(bad_flag, nullptr).find("late_at_input must be 0 or 1"), std::string::npos)
      << error_of(bad_flag, nullptr);
  auto flag_off = v2;
  const std::uint32_t zero = 0;
  std::memcpy(flag_off.data() + 52, &zero, 4);
  reseal(flag_off);
  EXPECT_NE(error_of(flag_off, nullptr).find("version 2 is written only for late_at_input networks"),
            std::string::npos);
  auto short_arch = v2;
  const std::uint32_t thirty_six = 36;
  std::memcpy(short_arch.data() + 12, &thirty_six, 4);
  reseal(short_arch);
  EXPECT_NE(error_of(short_arch, nullptr).find("expected 40 for version 2"), std::string::npos);
}

// Version 3 exists for the two-layer MLPs (layers, last_hidden); the late_at_input flag stays at 52.
TEST(WeightFile, ATwoLayerNetworkIsVersion3) {
  PolicyDims d = dims();
  d.recurrent = false;
  d.window = 1;
  d.layers = 2;
  d.last_hidden = 5;
  d.critic_action_at_input = true;
  for (bool critic : {false, true}) {
    Network<float> net(critic ? critic_spec(d) : actor_spec(d), 1);
    const std::vector<std::uint8_t> v3 = valid_bytes(net);
    std::uint32_t version = 0, arch = 0, late = 9;
    std::int32_t layers = 0, last = 0;
    std::memcpy(&version, v3.data() + 8, 4);
    std::memcpy(&arch, v3.data() + 12, 4);
    std::memcpy(&late, v3.data() + 52, 4);
    std::memcpy(&layers, v3.data() + 56, 4);
    std::memcpy(&last, v3.data() + 60, 4);
    EXPECT_EQ(version, 3u);
    EXPECT_EQ(arch, 48u);
    EXPECT_EQ(late, critic ? 1u : 0u);
    EXPECT_EQ(layers, 2);
    EXPECT_EQ(last, 5);
    EXPECT_EQ(v3.size(), 72 + 4 * static_cast<std::size_t>(net.params().size()) + 4);
    NetworkSpec spec;
    EXPECT_EQ(decode_weights(v3, "v3.pnw", spec), net.params());
    EXPECT_EQ(spec, net.spec());
  }
  Network<float> net(actor_spec(d), 1);
  const std::vector<std::uint8_t> good = valid_bytes(net);
  // A three-layer file of the same widths is another network.
  PolicyDims d3 = d;
  d3.layers = 3;
  Network<float> three(actor_spec(d3), 1);
  EXPECT_NE(error_of(good, &three.spec()).find("wrong architecture"), std::string::npos);
  auto bad_layers = good;
  const std::int32_t four = 4;
  std::memcpy(bad_layers.data() + 56, &four, 4);
  reseal(bad_layers);
  EXPECT_NE(error_of(bad_layers, nullptr).find("layers must be 2 or 3, got 4"), std::string::npos)
      << error_of(bad_layers, nullptr);
  auto nothing_new = good;  // layers 3, last_hidden 0: version 1 or 2 would have held it
  const std::int32_t three_layers = 3, zero = 0;
  std::memcpy(nothing_new.data() + 56, &three_layers, 4);
  std::memcpy(nothing_new.data() + 60, &zero, 4);
  reseal(nothing_new);
  EXPECT_NE(error_of(nothing_new, nullptr).find("version 3 is written only for"), std::string::npos)
      << error_of(nothing_new, nullptr);
  auto v2_size = good;
  const std::uint32_t forty = 40;
  std::memcpy(v2_size.data() + 12, &forty, 4);
  reseal(v2_size);
  EXPECT_NE(error_of(v2_size, nullptr).find("expected 48 for version 3"), std::string::npos);
}

// The shipped version-1 files (every actor is written as version 1, before and after version 2
// existed; landing_mlp_seed1.pnw predates it) decode and re-encode to the same bytes.
TEST(WeightFile, AShippedVersion1FileReencodesByteForByte) {
  for (const char* name : {"landing_mlp_seed1.pnw", "landing_residual_mlp_seed3.pnw"}) {
    const std::string path = std::string(PERCH_SOURCE_DIR) + "/policy/models/" + name;
    std::ifstream f(path, std::ios::binary);
    ASSERT_TRUE(f) << path;
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    NetworkSpec spec;
    const Vec<float> params = decode_weights(bytes, path, spec);
    EXPECT_FALSE(spec.late_at_input);
    EXPECT_EQ(encode_weights(spec, params), bytes) << name;
  }
}

TEST(WeightFile, MissingFileSaysSo) {
  Network<float> net(actor_spec(dims()), 1);
  try {
    load_weights("/nonexistent/perch.pnw", net);
    FAIL();
  } catch (const WeightFileError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace perch::policy

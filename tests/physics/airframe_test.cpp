// Tests of physics/airframe: the shipped files load and validate; malformed files fail with an
// error naming the file, the field and the bad value.
#include "physics/airframe.h"

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

namespace perch::physics {
namespace {

namespace fs = std::filesystem;

TEST(Airframe, ShippedX500MatchesThePx4GzModel) {
  const Airframe a = load_airframe_by_name("x500");
  EXPECT_EQ(a.name, "x500");
  EXPECT_DOUBLE_EQ(a.mass_kg, 2.0);
  EXPECT_DOUBLE_EQ(a.thrust_coefficient, 8.54858e-06);
  EXPECT_NEAR(a.moment_coefficient / a.thrust_coefficient, 0.016, 1e-9);
  EXPECT_DOUBLE_EQ(a.rotor_speed_max_radps, 1000.0);
  EXPECT_EQ(a.rotors.size(), 4u);
  EXPECT_EQ(a.feet.size(), 4u);
  EXPECT_NEAR(a.inertia_diag_kgm2.z(), 0.04, 1e-12);
}

TEST(Airframe, ShippedCrazyflieLoads) {
  const Airframe a = load_airframe_by_name("crazyflie2");
  EXPECT_DOUBLE_EQ(a.mass_kg, 0.027);
  EXPECT_EQ(a.rotors.size(), 4u);
  // Yaw signs balance: two rotors each way.
  int sum = 0;
  for (const RotorSpec& r : a.rotors) sum += r.yaw_sign;
  EXPECT_EQ(sum, 0);
}

TEST(Airframe, UnknownNameListsTheKnownOnes) {
  try {
    (void)load_airframe_by_name("x5000");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("x5000"), std::string::npos) << what;
    EXPECT_NE(what.find("crazyflie2"), std::string::npos) << what;
    EXPECT_NE(what.find("x500"), std::string::npos) << what;
  }
}

// Writes x500.toml with one line replaced (regex on the whole file) and expects an error that
// contains every one of `needles`.
class MalformedAirframe : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PERCH_BINARY_DIR) / "tests" / "physics" / "malformed_airframes";
    fs::create_directories(dir_);
    std::ifstream in(fs::path(PERCH_SOURCE_DIR) / "physics" / "airframes" / "x500.toml");
    original_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    ASSERT_FALSE(original_.empty());
  }

  void expect_error(const std::string& name, const std::string& pattern, const std::string& replacement,
                    const std::vector<std::string>& needles) {
    const std::string text =
        std::regex_replace(original_, std::regex(pattern), replacement, std::regex_constants::format_first_only);
    ASSERT_NE(text, original_) << "pattern did not match: " << pattern;
    const fs::path file = dir_ / (name + ".toml");
    std::ofstream(file) << text;
    try {
      (void)load_airframe(file);
      FAIL() << "expected an error for " << name;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string()), std::string::npos) << "no file name in: " << what;
      for (const std::string& needle : needles) EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  }

  fs::path dir_;
  std::string original_;
};

TEST_F(MalformedAirframe, NegativeMassNamesFieldAndValue) {
  expect_error("negative_mass", "mass_kg = 2.0", "mass_kg = -2", {"mass_kg", "> 0 kg", "-2"});
}

TEST_F(MalformedAirframe, MissingFieldIsNamed) {
  expect_error("missing_kf", "thrust_coefficient = 8.54858e-06[^\n]*\n", "", {"thrust_coefficient", "required"});
}

TEST_F(MalformedAirframe, TypoedFieldIsRejected) {
  expect_error("typo", "rotor_speed_max_radps", "rotor_speed_maxx_radps",
               {"rotor_speed_maxx_radps", "not a known field"});
}

TEST_F(MalformedAirframe, BadYawSignNamesTheRotor) {
  expect_error("yaw_sign", "yaw_sign = -1", "yaw_sign = 2", {"rotors[0].yaw_sign", "+1 or -1", "2"});
}

TEST_F(MalformedAirframe, WrongTypeIsNamed) {
  expect_error("wrong_type", "mass_kg = 2.0", "mass_kg = \"two\"", {"mass_kg", "must be a number", "string"});
}

TEST_F(MalformedAirframe, ShortVectorIsNamed) {
  expect_error("short_vector", "drag_coefficient = \\[1.0, 1.0, 1.0\\]", "drag_coefficient = [1.0, 1.0]",
               {"drag_coefficient", "3 numbers", "2 elements"});
}

TEST_F(MalformedAirframe, TooWeakMotorsAreRejected) {
  expect_error("weak", "rotor_speed_max_radps = 1000.0", "rotor_speed_max_radps = 700.0",
               {"rotor_speed_max_radps", "above the weight", "700"});
}

TEST_F(MalformedAirframe, SyntaxErrorGivesTheLine) {
  expect_error("syntax", "mass_kg = 2.0", "mass_kg = = 2.0", {"TOML syntax error at line"});
}

TEST_F(MalformedAirframe, FootAboveTheFrameIsRejected) {
  expect_error("foot", "p_BF_B_m = \\[0.125, 0.132, -0.2195\\]", "p_BF_B_m = [0.125, 0.132, 0.0]",
               {"feet[0].p_BF_B_m", "below the frame box"});
}

}  // namespace
}  // namespace perch::physics

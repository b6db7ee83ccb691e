// Episode files round-trip exactly, and a bad field gives an error that names it.
#include "viewer/episode_file.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/temp_path.h"
#include "viewer/filmstrip.h"

namespace perch::viewer {
namespace {

EpisodeRecord small_episode() {
  EpisodeRecord e;
  e.airframe = "x500";
  e.scene.plate_angle_rad = M_PI / 8;
  e.goal.p_W = Eigen::Vector3d(0, -2, 1.9);
  e.goal.z_W = Eigen::Vector3d(0, std::sin(M_PI / 8), std::cos(M_PI / 8));
  for (int k = 0; k < 10; ++k) {
    EpisodeStep st;
    st.time_s = 0.1 * k;
    st.state.p_WB_W = Eigen::Vector3d(0.01 * k, -0.2 * k, 3.0 - 0.1 * k);
    st.state.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitX()));
    st.state.v_WB_W = Eigen::Vector3d(0.1, -2.0, -1.0 / 3.0);
    st.state.w_WB_B = Eigen::Vector3d(0.5, 0, 0);
    st.rotor_speed_radps = {800.0 + k, 801.0, 802.0, 803.0};
    st.in_contact = k >= 7;
    e.steps.push_back(st);
  }
  e.outcome.result = "landed";
  e.outcome.touchdown_time_s = 0.7;
  e.outcome.touchdown_speed_mps = 0.31;
  e.outcome.tilt_error_rad = 0.02;
  e.outcome.time_to_rest_s = 0.6;
  return e;
}

// Loads `text` and returns the error message (empty if it loaded).
std::string load_error(const std::string& text) {
  try {
    (void)episode_from_json(text, "ep.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeFile, RoundTripsBitExactly) {
  const EpisodeRecord e = small_episode();
  const auto file = perch::test::temp_path("perch_episode_roundtrip.json");
  save_episode(e, file);
  const EpisodeRecord back = load_episode(file);
  std::filesystem::remove(file);
  EXPECT_EQ(back.airframe, e.airframe);
  EXPECT_EQ(back.scene.plate_angle_rad, e.scene.plate_angle_rad);
  EXPECT_EQ(back.scene.pole_base_W, e.scene.pole_base_W);
  EXPECT_EQ(back.goal.p_W, e.goal.p_W);
  EXPECT_EQ(back.outcome.result, "landed");
  EXPECT_EQ(back.outcome.touchdown_speed_mps, 0.31);
  ASSERT_EQ(back.steps.size(), e.steps.size());
  for (std::size_t i = 0; i < e.steps.size(); ++i) {
    EXPECT_EQ(back.steps[i].time_s, e.steps[i].time_s);
    EXPECT_EQ(back.steps[i].state.p_WB_W, e.steps[i].state.p_WB_W);
    EXPECT_EQ(back.steps[i].state.v_WB_W, e.steps[i].state.v_WB_W);
    EXPECT_NEAR(back.steps[i].state.q_WB.angularDistance(e.steps[i].state.q_WB), 0.0, 1e-15);
    EXPECT_EQ(back.steps[i].rotor_speed_radps, e.steps[i].rotor_speed_radps);
    EXPECT_EQ(back.steps[i].in_contact, e.steps[i].in_contact);
  }
}

TEST(EpisodeFile, ErrorsNameTheBadField) {
  nlohmann::json good = nlohmann::json::parse(episode_to_json(small_episode()));
  const auto with = [&](auto&& edit) {
    nlohmann::json j = good;
    edit(j);
    return load_error(j.dump());
  };
  EXPECT_EQ(with([](auto&) {}), "");
  EXPECT_NE(with([](auto& j) {
              j["steps"][3]["q"] = {1, 0, 0};
            }).find("ep.json: steps[3].q: expected an array of 4"),
            std::string::npos);
  EXPECT_NE(with([](auto& j) { j["steps"][2]["p"][1] = "north"; }).find("steps[2].p[1]: expected a number"),
            std::string::npos);
  EXPECT_NE(with([](auto& j) { j["steps"][5]["t"] = 0.0; }).find("steps[5].t: time goes backwards"), std::string::npos);
  EXPECT_NE(with([](auto& j) { j["steps"][1].erase("p"); }).find("steps[1].p: missing"), std::string::npos);
  EXPECT_NE(with([](auto& j) { j["steps"][0]["contact"] = 1; }).find("steps[0].contact: expected true or false"),
            std::string::npos);
  EXPECT_NE(with([](auto& j) { j["outcome"]["result"] = "perched"; }).find("unknown outcome \"perched\""),
            std::string::npos);
  EXPECT_NE(with([](auto& j) { j["scene"]["plate_angle_rad"] = 2.0; }).find("scene: scene: plate_angle_rad"),
            std::string::npos);
  EXPECT_NE(with([](auto& j) { j.erase("goal"); }).find("goal: missing"), std::string::npos);
  EXPECT_NE(with([](auto& j) { j["goal"]["z_W"] = {0, 0, 0}; }).find("goal.z_W: zero vector"), std::string::npos);
  EXPECT_NE(with([](auto& j) { j["steps"] = nlohmann::json::array(); }).find("steps: no steps"), std::string::npos);
  EXPECT_NE(with([](auto& j) { j["format"] = "csv"; }).find("format: expected \"perch-episode\""), std::string::npos);
  EXPECT_NE(load_error("{not json").find("ep.json: (document): not valid JSON"), std::string::npos);
  // A number past a double's range: nlohmann::json throws out_of_range, not parse_error (found by
  // fuzz_episode_json: it escaped as an unknown exception).
  EXPECT_NE(load_error("{\"version\": 1E444}").find("ep.json: (document): not valid JSON"), std::string::npos);
}

TEST(EpisodeFile, MissingFileNamesThePath) {
  try {
    (void)load_episode("/nonexistent_perch_dir/ep.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_perch_dir/ep.json"), std::string::npos);
  }
}

TEST(EpisodeFile, TouchdownAndTimeLookups) {
  EpisodeRecord e = small_episode();
  EXPECT_EQ(touchdown_step(e), 7u);
  e.outcome.touchdown_time_s = -1.0;  // not recorded: the first contact step decides
  e.steps[7].in_contact = false;
  EXPECT_EQ(touchdown_step(e), 8u);
  for (auto& st : e.steps) st.in_contact = false;
  EXPECT_FALSE(touchdown_step(e).has_value());
  EXPECT_EQ(step_at_time(e, -1.0), 0u);
  EXPECT_EQ(step_at_time(e, 0.35), 3u);
  EXPECT_EQ(step_at_time(e, 99.0), 9u);
}

TEST(Filmstrip, StepsSpanTheEpisodeAndIncludeTouchdown) {
  EpisodeRecord e = small_episode();
  e.outcome.touchdown_time_s = 0.45;  // step 5, not on the even grid of 4 frames (0, 3, 6, 9)
  const std::vector<std::size_t> steps = filmstrip_steps(e, 4);
  EXPECT_EQ(steps, (std::vector<std::size_t>{0, 3, 5, 9}));
  EXPECT_EQ(filmstrip_steps(e, 1), (std::vector<std::size_t>{5}));
  EXPECT_THROW((void)filmstrip_steps(e, 0), std::invalid_argument);
}

TEST(Filmstrip, LaysFramesOutInAGridWithLabels) {
  const std::vector<Image> frames(5, Image(20, 10, {255, 255, 255}));
  FilmstripParams p;
  p.columns = 3;
  p.gap_px = 2;
  p.label_scale = 1;
  const Image sheet = make_filmstrip(frames, {"a", "b", "c", "d", ""}, p);
  EXPECT_EQ(sheet.width, 3 * 20 + 4 * 2);
  EXPECT_EQ(sheet.height, 2 * 10 + 3 * 2);
  // Frame 4 (row 1, column 1) has no label: its corner stays white; frame 3's corner is darkened.
  EXPECT_EQ(sheet.at(2 + 22 + 1, 2 + 12 + 1), (Rgb{255, 255, 255}));
  EXPECT_LT(sheet.at(2 + 1, 2 + 12 + 1).r, 200);
  // The gap keeps the background colour.
  EXPECT_EQ(sheet.at(1, 1), p.background);
  EXPECT_THROW((void)make_filmstrip(frames, {"a"}, p), std::invalid_argument);
}

}  // namespace
}  // namespace perch::viewer

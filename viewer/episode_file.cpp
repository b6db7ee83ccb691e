#include "viewer/episode_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace perch::viewer {
namespace {

using Json = nlohmann::ordered_json;

constexpr std::string_view kFormat = "perch-episode";
constexpr int kVersion = 1;
constexpr std::array<std::string_view, 7> kResults = {"in_flight",   "landed",        "crashed", "slid_off",
                                                      "tipped_over", "out_of_bounds", "timeout"};

template <int N>
Json vec(const Eigen::Matrix<double, N, 1>& v) {
  Json a = Json::array();
  for (int i = 0; i < N; ++i) a.push_back(v[i]);
  return a;
}

// A reader that knows where it is in the document, so every error names the field.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw std::runtime_error("episode " + source_ + ": " + field + ": " + what);
  }
  const Json& member(const Json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object()) fail(path, "expected an object");
    const auto it = obj.find(key);
    if (it == obj.end()) fail(join(path, key), "missing");
    return *it;
  }
  double number(const Json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "expected a number, got " + v.dump());
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(field, "not finite");
    return x;
  }
  double number(const Json& obj, const std::string& path, const char* key) const {
    return number(member(obj, path, key), join(path, key));
  }
  // Optional number: the default when absent.
  double number_or(const Json& obj, const std::string& path, const char* key, double fallback) const {
    return obj.contains(key) ? number(obj, path, key) : fallback;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const Json& v, const std::string& field) const {
    if (!v.is_array() || v.size() != N) {
      fail(field, "expected an array of " + std::to_string(N) + " numbers, got " + truncated(v));
    }
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out[i] = number(v[i], field + "[" + std::to_string(i) + "]");
    return out;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const Json& obj, const std::string& path, const char* key) const {
    return vector<N>(member(obj, path, key), join(path, key));
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector_or(const Json& obj, const std::string& path, const char* key,
                                        const Eigen::Matrix<double, N, 1>& fallback) const {
    return obj.contains(key) ? vector<N>(obj, path, key) : fallback;
  }
  std::string string(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = member(obj, path, key);
    if (!v.is_string()) fail(join(path, key), "expected a string, got " + truncated(v));
    return v.get<std::string>();
  }
  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }
  static std::string truncated(const Json& v) {
    std::string s = v.dump();
    return s.size() > 60 ? s.substr(0, 57) + "..." : s;
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

}  // namespace

std::string episode_to_json(const EpisodeRecord& e) {
  Json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["airframe"] = e.airframe;
  const physics::SceneParams& s = e.scene;
  j["scene"] = {{"pole_base_W", vec<3>(s.pole_base_W)},
                {"pole_radius_m", s.pole_radius_m},
                {"pole_height_m", s.pole_height_m},
                {"housing_half_extents_m", vec<3>(s.housing_half_extents_m)},
                {"plate_angle_rad", s.plate_angle_rad},
                {"plate_half_size_m", vec<2>(s.plate_half_size_m)},
                {"plate_thickness_m", s.plate_thickness_m},
                {"plate_friction", s.plate_friction},
                {"plate_restitution", s.plate_restitution},
                {"structure_friction", s.structure_friction},
                {"structure_restitution", s.structure_restitution},
                {"ground_friction", s.ground_friction},
                {"ground_restitution", s.ground_restitution},
                {"ground_half_size_m", s.ground_half_size_m}};
  j["goal"] = {{"p_W", vec<3>(e.goal.p_W)},
               {"v_W", vec<3>(e.goal.v_W)},
               {"z_W", vec<3>(e.goal.z_W)},
               {"w_B", vec<3>(e.goal.w_B)}};
  j["outcome"] = {{"result", e.outcome.result},
                  {"touchdown_time_s", e.outcome.touchdown_time_s},
                  {"touchdown_speed_mps", e.outcome.touchdown_speed_mps},
                  {"tilt_error_rad", e.outcome.tilt_error_rad},
                  {"time_to_rest_s", e.outcome.time_to_rest_s}};
  Json steps = Json::array();
  for (const EpisodeStep& st : e.steps) {
    const Eigen::Quaterniond& q = st.state.q_WB;
    steps.push_back({{"t", st.time_s},
                     {"p", vec<3>(st.state.p_WB_W)},
                     {"q", {q.w(), q.x(), q.y(), q.z()}},
                     {"v", vec<3>(st.state.v_WB_W)},
                     {"w", vec<3>(st.state.w_WB_B)},
                     {"rotors", st.rotor_speed_radps},
                     {"contact", st.in_contact}});
  }
  j["steps"] = std::move(steps);
  return j.dump();
}

namespace {

// Scene: absent fields keep SceneParams' defaults; present ones must be well-typed and in range.
physics::SceneParams read_scene(const Reader& r, const Json& js) {
  physics::SceneParams s;
  s.pole_base_W = r.vector_or<3>(js, "scene", "pole_base_W", s.pole_base_W);
  s.pole_radius_m = r.number_or(js, "scene", "pole_radius_m", s.pole_radius_m);
  s.pole_height_m = r.number_or(js, "scene", "pole_height_m", s.pole_height_m);
  s.housing_half_extents_m = r.vector_or<3>(js, "scene", "housing_half_extents_m", s.housing_half_extents_m);
  s.plate_angle_rad = r.number(js, "scene", "plate_angle_rad");
  s.plate_half_size_m = r.vector_or<2>(js, "scene", "plate_half_size_m", s.plate_half_size_m);
  s.plate_thickness_m = r.number_or(js, "scene", "plate_thickness_m", s.plate_thickness_m);
  s.plate_friction = r.number_or(js, "scene", "plate_friction", s.plate_friction);
  s.plate_restitution = r.number_or(js, "scene", "plate_restitution", s.plate_restitution);
  s.structure_friction = r.number_or(js, "scene", "structure_friction", s.structure_friction);
  s.structure_restitution = r.number_or(js, "scene", "structure_restitution", s.structure_restitution);
  s.ground_friction = r.number_or(js, "scene", "ground_friction", s.ground_friction);
  s.ground_restitution = r.number_or(js, "scene", "ground_restitution", s.ground_restitution);
  s.ground_half_size_m = r.number_or(js, "scene", "ground_half_size_m", s.ground_half_size_m);
  try {
    physics::validate_scene(s);
  } catch (const std::invalid_argument& ex) {
    r.fail("scene", ex.what());
  }
  return s;
}

EpisodeOutcome read_outcome(const Reader& r, const Json& jo) {
  EpisodeOutcome o;
  o.result = r.string(jo, "outcome", "result");
  if (std::find(kResults.begin(), kResults.end(), o.result) == kResults.end()) {
    r.fail("outcome.result", "unknown outcome \"" + o.result +
                                 "\" (expected in_flight, landed, crashed, slid_off, tipped_over, "
                                 "out_of_bounds or timeout)");
  }
  o.touchdown_time_s = r.number_or(jo, "outcome", "touchdown_time_s", -1.0);
  o.touchdown_speed_mps = r.number_or(jo, "outcome", "touchdown_speed_mps", -1.0);
  o.tilt_error_rad = r.number_or(jo, "outcome", "tilt_error_rad", -1.0);
  o.time_to_rest_s = r.number_or(jo, "outcome", "time_to_rest_s", -1.0);
  return o;
}

// Step i (`path` names it in errors); `previous` is step i − 1 (null for the first).
EpisodeStep read_step(const Reader& r, const Json& js_i, const std::string& path, const EpisodeStep* previous) {
  EpisodeStep st;
  st.time_s = r.number(js_i, path, "t");
  if (previous != nullptr && st.time_s < previous->time_s) {
    r.fail(path + ".t", "time goes backwards (" + std::to_string(st.time_s) + " s after " +
                            std::to_string(previous->time_s) + " s)");
  }
  st.state.p_WB_W = r.vector<3>(js_i, path, "p");
  const Eigen::Vector4d q = r.vector<4>(js_i, path, "q");
  if (q.norm() < 1e-9) r.fail(path + ".q", "zero quaternion");
  st.state.q_WB = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  st.state.v_WB_W = r.vector_or<3>(js_i, path, "v", Eigen::Vector3d::Zero());
  st.state.w_WB_B = r.vector_or<3>(js_i, path, "w", Eigen::Vector3d::Zero());
  if (js_i.contains("rotors")) {
    const Json& jr = js_i["rotors"];
    if (!jr.is_array()) r.fail(path + ".rotors", "expected an array of numbers, got " + Reader::truncated(jr));
    for (std::size_t k = 0; k < jr.size(); ++k) {
      st.rotor_speed_radps.push_back(r.number(jr[k], path + ".rotors[" + std::to_string(k) + "]"));
    }
  }
  if (js_i.contains("contact")) {
    if (!js_i["contact"].is_boolean()) {
      r.fail(path + ".contact", "expected true or false, got " + Reader::truncated(js_i["contact"]));
    }
    st.in_contact = js_i["contact"].get<bool>();
  }
  return st;
}

}  // namespace

EpisodeRecord episode_from_json(std::string_view text, const std::string& source) {
  const Reader r(source);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for a number past a double (1E444)
    r.fail("(document)", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) r.fail("(document)", "expected a JSON object");
  if (r.string(j, "", "format") != kFormat) {
    r.fail("format", "expected \"" + std::string(kFormat) + "\", got " + Reader::truncated(j["format"]));
  }
  const double version = r.number(j, "", "version");
  if (version != kVersion) r.fail("version", "expected " + std::to_string(kVersion) + ", got " + j["version"].dump());

  EpisodeRecord e;
  e.airframe = r.string(j, "", "airframe");
  if (e.airframe.empty()) r.fail("airframe", "empty name");
  e.scene = read_scene(r, r.member(j, "", "scene"));

  const Json& jg = r.member(j, "", "goal");
  e.goal.p_W = r.vector<3>(jg, "goal", "p_W");
  e.goal.v_W = r.vector_or<3>(jg, "goal", "v_W", e.goal.v_W);
  e.goal.z_W = r.vector<3>(jg, "goal", "z_W");
  e.goal.w_B = r.vector_or<3>(jg, "goal", "w_B", e.goal.w_B);
  if (e.goal.z_W.norm() < 1e-9) r.fail("goal.z_W", "zero vector (needs a direction)");
  e.goal.z_W.normalize();
  e.outcome = read_outcome(r, r.member(j, "", "outcome"));

  const Json& jsteps = r.member(j, "", "steps");
  if (!jsteps.is_array()) r.fail("steps", "expected an array");
  if (jsteps.empty()) r.fail("steps", "no steps recorded");
  e.steps.reserve(jsteps.size());
  for (std::size_t i = 0; i < jsteps.size(); ++i) {
    e.steps.push_back(read_step(r, jsteps[i], "steps[" + std::to_string(i) + "]", i > 0 ? &e.steps.back() : nullptr));
  }
  return e;
}

void save_episode(const EpisodeRecord& episode, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write episode file " + file.string());
  out << episode_to_json(episode) << '\n';
  out.close();
  if (!out) throw std::runtime_error("cannot write episode file " + file.string() + " (write failed)");
}

EpisodeRecord load_episode(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read episode file " + file.string() + " (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  return episode_from_json(text.str(), file.string());
}

std::optional<std::size_t> touchdown_step(const EpisodeRecord& e) {
  if (e.outcome.touchdown_time_s >= 0.0) {
    for (std::size_t i = 0; i < e.steps.size(); ++i) {
      if (e.steps[i].time_s >= e.outcome.touchdown_time_s) return i;
    }
  }
  for (std::size_t i = 0; i < e.steps.size(); ++i) {
    if (e.steps[i].in_contact) return i;
  }
  return std::nullopt;
}

std::size_t step_at_time(const EpisodeRecord& e, double t_s) {
  const auto it = std::upper_bound(e.steps.begin(), e.steps.end(), t_s,
                                   [](double t, const EpisodeStep& st) { return t < st.time_s; });
  return it == e.steps.begin() ? 0 : static_cast<std::size_t>(it - e.steps.begin()) - 1;
}

}  // namespace perch::viewer

#include "viewer/bench_curves.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace perch::viewer {

namespace {

struct BenchCurve {
  std::string x_key, y_key;
  std::map<double, std::pair<double, double>> points;  // x → (mean, std)
};

BenchCurve read_one(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "summary.json";
  const auto fail = [&](const std::string& what) { throw std::runtime_error("bench " + file.string() + ": " + what); };
  std::ifstream in(file);
  if (!in) fail("cannot read (run perch bench-rl --out " + dir.string() + " first)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("not JSON: ") + e.what());
  }
  if (!j.contains("curve") || !j["curve"].is_array() || j["curve"].empty()) fail("no learning curve (\"curve\")");
  BenchCurve c;
  c.y_key = j.value("curve_y", std::string("eval_return_mean"));
  for (const char* key : {"q_updates", "env_steps"}) {
    if (j["curve"][0].contains(key)) c.x_key = key;
  }
  if (c.x_key.empty()) fail("curve points have neither q_updates nor env_steps");
  for (const auto& p : j["curve"]) {
    if (!p.contains(c.x_key) || !p.contains("mean") || !p.contains("std")) {
      fail("a curve point lacks " + c.x_key + ", mean or std: " + p.dump());
    }
    c.points[p[c.x_key].get<double>()] = {p["mean"].get<double>(), p["std"].get<double>()};
  }
  return c;
}

}  // namespace

TrainingCurves read_bench_curves(const std::vector<std::filesystem::path>& dirs) {
  if (dirs.empty()) throw std::runtime_error("bench curves: no bench folder given");
  std::vector<BenchCurve> curves;
  std::set<double> xs;
  for (const auto& d : dirs) {
    curves.push_back(read_one(d));
    if (curves.back().x_key != curves.front().x_key || curves.back().y_key != curves.front().y_key) {
      throw std::runtime_error("bench curves: " + d.string() + " plots " + curves.back().y_key + " against " +
                               curves.back().x_key + ", " + dirs.front().string() + " " + curves.front().y_key +
                               " against " + curves.front().x_key);
    }
    for (const auto& [x, unused] : curves.back().points) xs.insert(x);
  }
  TrainingCurves out;
  out.q_updates.assign(xs.begin(), xs.end());
  out.x_label = curves.front().x_key == "env_steps" ? "env steps" : "Q-function updates";
  out.y_label = curves.front().y_key == "eval_goal_rate" ? "goal rate" : "return";
  out.percent = curves.front().y_key.find("rate") != std::string::npos;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::vector<double> mean, spread;
    for (double x : out.q_updates) {
      const auto it = curves[i].points.find(x);
      const bool has = it != curves[i].points.end();
      mean.push_back(has ? it->second.first : std::numeric_limits<double>::quiet_NaN());
      spread.push_back(has ? it->second.second : 0.0);
      if (has) {
        lo = std::min(lo, it->second.first - it->second.second);
        hi = std::max(hi, it->second.first + it->second.second);
      }
    }
    out.success.push_back(std::move(mean));
    out.spread.push_back(std::move(spread));
    std::filesystem::path name = dirs[i].lexically_normal();
    if (name.filename().empty()) name = name.parent_path();  // "runs/x/"
    out.labels.push_back(name.filename().string());
  }
  if (out.percent) {
    out.y_min = 0.0;
    out.y_max = 1.0;
  } else {
    const double pad = std::max(1e-9, 0.05 * (hi - lo));
    out.y_min = lo - pad;
    out.y_max = hi + pad;
  }
  return out;
}

}  // namespace perch::viewer

#include "training/run_directory.h"

#include <array>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace perch::training {
namespace fs = std::filesystem;
namespace {

void write_text(const fs::path& file, const std::string& text) {
  // Write beside, then rename: a reader (or a crash) never sees half a file.
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("run directory: cannot write " + tmp.string());
    out << text;
  }
  fs::rename(tmp, file);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("run directory: cannot read " + file.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_state(const fs::path& file, const CheckpointState& st) {
  nlohmann::json j{{"updates", st.updates},
                   {"env_steps", st.env_steps},
                   {"parameter_noise_sigma", st.parameter_noise_sigma},
                   {"wall_s", st.wall_s}};
  if (st.weights_version != 0) j["weights_version"] = st.weights_version;
  if (!st.source_cursors.empty()) j["source_cursors"] = st.source_cursors;
  if (st.actor_average_steps != 0) j["actor_average_steps"] = st.actor_average_steps;
  write_text(file, j.dump(2) + "\n");
}

CheckpointState read_state(const fs::path& file) {
  CheckpointState state;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text(file));
    state.updates = j.at("updates").get<std::int64_t>();
    state.env_steps = j.at("env_steps").get<std::int64_t>();
    state.parameter_noise_sigma = j.at("parameter_noise_sigma").get<double>();
    state.wall_s = j.value("wall_s", 0.0);
    state.weights_version = j.value("weights_version", std::uint64_t{0});
    state.actor_average_steps = j.value("actor_average_steps", std::int64_t{0});
    if (j.contains("source_cursors")) {
      state.source_cursors = j.at("source_cursors").get<std::map<std::string, std::uint64_t>>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("run directory: " + file.string() + ": " + e.what());
  }
  return state;
}

}  // namespace

std::string git_revision() {
  const std::string cmd = std::string("git -C \"") + PERCH_SOURCE_DIR + "\" describe --always --dirty 2>/dev/null";
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    std::array<char, 128> buf{};
    while (fgets(buf.data(), buf.size(), p)) out += buf.data();
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out.empty() ? "unknown" : out;
}

RunDirectory::RunDirectory(fs::path dir, TrainingConfig config) : dir_(std::move(dir)), config_(std::move(config)) {}

RunDirectory RunDirectory::create(const fs::path& dir, const TrainingConfig& config,
                                  const std::vector<std::string>& metric_columns, const std::string& command) {
  if (fs::exists(dir / "config.toml")) {
    throw std::runtime_error("run directory " + dir.string() + " already holds a run (give another --out; an " +
                             "in-process run resumes with --resume " + dir.string() + ")");
  }
  fs::create_directories(dir / "checkpoints");
  write_text(dir / "config.toml", to_toml(config));
  write_text(dir / "seed", std::to_string(config.seed) + "\n");
  write_text(dir / "git_revision", git_revision() + "\n");
  write_text(dir / "command", command + "\n");
  std::ostringstream header;
  for (std::size_t i = 0; i < metric_columns.size(); ++i) header << (i ? "," : "") << metric_columns[i];
  write_text(dir / "metrics.csv", header.str() + "\n");
  return RunDirectory(dir, config);
}

RunDirectory RunDirectory::open(const fs::path& dir, const std::string& command) {
  if (!fs::exists(dir / "config.toml")) {
    throw std::runtime_error("run directory " + dir.string() + ": no config.toml, not a run to resume");
  }
  RunDirectory run(dir, load_training_config(dir / "config.toml"));
  std::ofstream(dir / "command", std::ios::app) << command << "\n";
  return run;
}

void RunDirectory::append_metrics(const std::vector<double>& values) {
  std::ofstream out(dir_ / "metrics.csv", std::ios::app);
  for (std::size_t i = 0; i < values.size(); ++i) {
    char cell[64];
    const double v = values[i];
    if (v == static_cast<double>(static_cast<std::int64_t>(v)) && std::abs(v) < 1e15) {
      std::snprintf(cell, sizeof cell, "%lld", static_cast<long long>(v));
    } else {
      std::snprintf(cell, sizeof cell, "%.6g", v);
    }
    out << (i ? "," : "") << cell;
  }
  out << "\n";
}

void RunDirectory::save_checkpoint(const Td3& td3, const CheckpointState& state) {
  char name_buf[32];
  std::snprintf(name_buf, sizeof name_buf, "u%lld", static_cast<long long>(state.updates));
  const std::string name = name_buf;
  const fs::path dir = dir_ / "checkpoints" / name;
  td3.save(dir);
  write_state(dir / "state.json", state);
  // The pointer is written last: a checkpoint is complete when `latest` names it.
  write_text(dir_ / "checkpoints" / "latest", name + "\n");
}

bool RunDirectory::latest_checkpoint(fs::path& dir, CheckpointState& state) const {
  const fs::path latest = dir_ / "checkpoints" / "latest";
  if (!fs::exists(latest)) return false;
  std::string name = read_text(latest);
  while (!name.empty() && (name.back() == '\n' || name.back() == '\r')) name.pop_back();
  dir = dir_ / "checkpoints" / name;
  state = read_state(dir / "state.json");
  return true;
}

bool RunDirectory::final_state(CheckpointState& state) const {
  const fs::path file = dir_ / "final" / "state.json";
  if (!fs::exists(file)) return false;
  state = read_state(file);
  return true;
}

void RunDirectory::save_final(const Td3& td3, const CheckpointState& state) {
  td3.save(dir_ / "final");
  write_state(dir_ / "final" / "state.json", state);
}

}  // namespace perch::training

#include "training/checkpoint_selection.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "policy/weight_file.h"
#include "training/landing_task.h"

namespace perch::training {

namespace fs = std::filesystem;

namespace {

bool same_bytes(const fs::path& a, const fs::path& b) {
  if (b.empty() || fs::file_size(a) != fs::file_size(b)) return false;
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  return std::equal(std::istreambuf_iterator<char>(fa), std::istreambuf_iterator<char>(),
                    std::istreambuf_iterator<char>(fb));
}

// The newest checkpoint's actor.pnw among the candidates so far (empty path: none).
fs::path last_actor(const std::vector<SelectionCandidate>& out) {
  for (auto it = out.rbegin(); it != out.rend(); ++it) {
    if (it->path.filename() == "actor.pnw") return it->path;
  }
  return {};
}

}  // namespace

std::vector<SelectionCandidate> selection_candidates(const fs::path& run) {
  std::vector<std::pair<std::int64_t, fs::path>> checkpoints;
  const fs::path dir = run / "checkpoints";
  if (fs::is_directory(dir)) {
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (!e.is_directory() || name.size() < 2 || name.size() > 19 || name[0] != 'u') continue;  // u + ≤ 18 digits
      if (!std::all_of(name.begin() + 1, name.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
      checkpoints.emplace_back(std::stoll(name.substr(1)), e.path());
    }
  }
  std::sort(checkpoints.begin(), checkpoints.end());
  std::vector<SelectionCandidate> out;
  for (const auto& [updates, path] : checkpoints) {
    for (const char* net : {"actor", "actor_target", "actor_average"}) {
      const fs::path file = path / (std::string(net) + ".pnw");
      if (fs::exists(file)) out.push_back({path.filename().string() + "/" + net, file, updates, {}, 0.0});
    }
  }
  // The final actor, unless it is the last checkpoint's byte for byte (a run that was not cut short).
  const fs::path final_actor = run / "final" / "actor.pnw";
  if (fs::exists(final_actor) && !same_bytes(final_actor, last_actor(out))) {
    const std::int64_t last = checkpoints.empty() ? 0 : checkpoints.back().first;
    out.push_back({"final/actor", final_actor, last, {}, 0.0});
  }
  if (out.empty()) {
    throw std::runtime_error("perch select: " + run.string() +
                             " holds no checkpoints/u<N>/actor.pnw and no final/actor.pnw (is it a run folder?)");
  }
  return out;
}

std::size_t best_candidate(const std::vector<SelectionCandidate>& candidates) {
  if (candidates.empty()) throw std::invalid_argument("best_candidate: no candidates");
  std::size_t best = 0;
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    if (candidates[i].mean_success >= candidates[best].mean_success) best = i;
  }
  return best;
}

bool overlaps_benchmark_seeds(const BenchmarkOptions& options, std::uint64_t benchmark_seed, int contract_angles,
                              int contract_episodes) {
  // Seeds of angle j are [seed + 1000 j, seed + 1000 j + episodes): compare those intervals.
  const std::size_t angles = options.angles_rad.empty() ? benchmark_angles().size() : options.angles_rad.size();
  for (std::size_t j = 0; j < angles; ++j) {
    const std::uint64_t lo = options.seed + 1000 * j, hi = lo + static_cast<std::uint64_t>(options.episodes);
    for (int k = 0; k < contract_angles; ++k) {
      const std::uint64_t blo = benchmark_seed + 1000 * static_cast<std::uint64_t>(k);
      const std::uint64_t bhi = blo + static_cast<std::uint64_t>(contract_episodes);
      if (lo < bhi && blo < hi) return true;
    }
  }
  return false;
}

void evaluate_candidates(const std::vector<TaskConfig>& tasks, const BenchmarkOptions& options,
                         std::vector<SelectionCandidate>& candidates) {
  if (tasks.empty()) throw std::invalid_argument("evaluate_candidates: no task to evaluate on");
  if (overlaps_benchmark_seeds(options)) {
    throw std::invalid_argument("perch select: validation seeds from " + std::to_string(options.seed) +
                                " meet the benchmark's (20260101 + 1000 j + i, design.md §8), which are for "
                                "reporting only; pick another --seed (e.g. 90000000)");
  }
  for (SelectionCandidate& c : candidates) {
    ActorSnapshot actor;
    actor.params = policy::read_weights(c.path, actor.spec);
    c.success.clear();
    for (const TaskConfig& task : tasks) {
      for (const AngleResult& a : run_benchmark(task, actor, options)) c.success.push_back(a.success_rate);
    }
    double sum = 0.0;
    for (double v : c.success) sum += v;
    c.mean_success = sum / static_cast<double>(c.success.size());
  }
}

}  // namespace perch::training

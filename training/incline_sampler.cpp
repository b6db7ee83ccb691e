#include "training/incline_sampler.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace perch::training {
namespace {

// The goal rate of a bin's window; `empty` where it has no record yet.
double goal_rate(const std::deque<bool>& r, double empty) {
  if (r.empty()) return empty;
  return static_cast<double>(std::count(r.begin(), r.end(), true)) / static_cast<double>(r.size());
}

}  // namespace

InclineSampler::InclineSampler(double min_rad, double max_rad, int bins, int window, double floor, Weighting weighting)
    : min_rad_(min_rad), max_rad_(max_rad), window_(window), floor_(floor), weighting_(weighting) {
  if (!(std::isfinite(min_rad) && std::isfinite(max_rad) && min_rad <= max_rad)) {
    throw std::invalid_argument("InclineSampler: need min_rad <= max_rad, got [" + std::to_string(min_rad) + ", " +
                                std::to_string(max_rad) + "]");
  }
  if (bins < 1) throw std::invalid_argument("InclineSampler: bins must be >= 1, got " + std::to_string(bins));
  if (window < 1) throw std::invalid_argument("InclineSampler: window must be >= 1, got " + std::to_string(window));
  if (!(floor >= 0.0 && floor <= 1.0)) {
    throw std::invalid_argument("InclineSampler: floor must be in [0, 1], got " + std::to_string(floor));
  }
  record_.resize(static_cast<std::size_t>(bins));
}

int InclineSampler::bin_of(double angle_rad) const {
  const int n = bins();
  if (max_rad_ <= min_rad_) return 0;
  const double u = (angle_rad - min_rad_) / (max_rad_ - min_rad_);
  return std::clamp(static_cast<int>(std::floor(u * n)), 0, n - 1);
}

std::vector<double> InclineSampler::probabilities_locked() const {
  const std::size_t n = record_.size();
  std::vector<double> w(n);
  for (std::size_t b = 0; b < n; ++b) {
    // No record yet: missed (miss) or even odds (frontier), so the bin is explored either way.
    const double s = goal_rate(record_[b], weighting_ == Weighting::kMiss ? 0.0 : 0.5);
    w[b] = weighting_ == Weighting::kMiss ? 1.0 - s : s * (1.0 - s);
  }
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  std::vector<double> p(n);
  for (std::size_t b = 0; b < n; ++b) {
    const double adaptive = total > 0.0 ? w[b] / total : 1.0 / static_cast<double>(n);
    p[b] = floor_ / static_cast<double>(n) + (1.0 - floor_) * adaptive;
  }
  return p;
}

double InclineSampler::draw(std::mt19937_64& rng) const {
  std::vector<double> p;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    p = probabilities_locked();
  }
  std::discrete_distribution<int> pick(p.begin(), p.end());
  const int b = pick(rng);
  const double width = (max_rad_ - min_rad_) / static_cast<double>(p.size());
  const double lo = min_rad_ + width * b;
  return std::min(max_rad_, std::uniform_real_distribution<double>(lo, lo + width)(rng));
}

void InclineSampler::record(double angle_rad, bool goal_reached) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::deque<bool>& r = record_[static_cast<std::size_t>(bin_of(angle_rad))];
  r.push_back(goal_reached);
  if (static_cast<int>(r.size()) > window_) r.pop_front();
}

std::vector<double> InclineSampler::bin_probabilities() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return probabilities_locked();
}

std::vector<double> InclineSampler::bin_success() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<double> s(record_.size());
  for (std::size_t b = 0; b < record_.size(); ++b) s[b] = goal_rate(record_[b], 0.0);
  return s;
}

}  // namespace perch::training

#include "policy/threads.h"

#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace perch::policy {

int set_threads(int threads) {
  if (threads < 1) throw std::invalid_argument("threads must be >= 1, got " + std::to_string(threads));
  Eigen::setNbThreads(threads);
  return Eigen::nbThreads();
}

int threads() { return Eigen::nbThreads(); }

}  // namespace perch::policy

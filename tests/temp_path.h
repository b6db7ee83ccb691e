#pragma once
// A temporary path of this test process's own: `name` with the process id, under the system's
// temporary directory, so that two runs of a test at once (two CI jobs, ctest --repeat, a
// reproduction loop) never write each other's files.

#include <filesystem>
#include <string>

#include <unistd.h>

namespace perch::test {

inline std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
}

}  // namespace perch::test

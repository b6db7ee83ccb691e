#pragma once
// Shared by the libFuzzer targets (tests/fuzz/, .ci/fuzz): the loaders under test read paths, so
// each input is written to a file of this process's own first. A loader may refuse an input only
// by throwing a std::exception (its message names the bad value); a crash, a leak, undefined
// behaviour or any other exception is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace perch::fuzz {

/// The input as the file "<tmp>/perch_fuzz_<pid>/input<extension>", rewritten for every input.
inline std::filesystem::path input_file(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("perch_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path file = dir / ("input" + extension);
  std::ofstream(file, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return file;
}

/// Runs `load`; a std::exception is an accepted refusal.
template <class F>
void expect_no_crash(F&& load) {
  try {
    load();
  } catch (const std::exception&) {
  }
}

}  // namespace perch::fuzz

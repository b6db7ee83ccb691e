#pragma once
// Shared by the libFuzzer targets (tests/fuzz/, .ci/fuzz): the loaders under test read paths, so
// each input is written to a file of this process's own first. A loader may refuse an input only
// by throwing std::invalid_argument or std::runtime_error with a message (naming the bad value);
// a crash, a leak, undefined behaviour or any other exception is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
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

/// Runs `load`. A refusal is a std::invalid_argument or a std::runtime_error (toml++'s
/// parse_error and std::filesystem's errors are ones) with a message. Anything else escapes and
/// libFuzzer reports it (an uncaught exception aborts): std::out_of_range from an unchecked .at(),
/// std::length_error, nlohmann::json's own exceptions, a refusal without a message.
template <class F>
void expect_no_crash(F&& load) {
  try {
    load();
  } catch (const std::invalid_argument& e) {
    if (*e.what() == '\0') std::abort();
  } catch (const std::runtime_error& e) {
    if (*e.what() == '\0') std::abort();
  }
}

}  // namespace perch::fuzz

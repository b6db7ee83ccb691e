// libFuzzer target: the `perch launch` file (twin/app/launch_spec.h), loaded and validated.
// Seed corpus: tests/fuzz/corpus/launch/.
#include "tests/fuzz/fuzz_input.h"
#include "twin/app/launch_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = perch::fuzz::input_file(data, size, ".toml");
  perch::fuzz::expect_no_crash([&] { perch::twin::validate(perch::twin::load_launch_file(file)); });
  return 0;
}

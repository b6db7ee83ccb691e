// libFuzzer target: the geometric controller's gains TOML loader (control/geometric_controller.h).
// Seed corpus: control/gains/.
#include "control/geometric_controller.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = perch::fuzz::input_file(data, size, ".toml");
  perch::fuzz::expect_no_crash([&] { (void)perch::control::load_controller_params(file); });
  return 0;
}

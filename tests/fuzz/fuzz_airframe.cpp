// libFuzzer target: the airframe TOML loader (physics/airframe.h). Seed corpus: physics/airframes/.
#include "physics/airframe.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = perch::fuzz::input_file(data, size, ".toml");
  perch::fuzz::expect_no_crash([&] { (void)perch::physics::load_airframe(file); });
  return 0;
}

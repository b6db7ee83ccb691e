// libFuzzer target: the weight-file reader (policy/weight_file.h), what `perch eval`, `perch
// policy` and the trainer's --resume read. Seed corpus: policy/models/*.pnw.
#include "policy/weight_file.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = perch::fuzz::input_file(data, size, ".pnw");
  perch::fuzz::expect_no_crash([&] {
    perch::policy::NetworkSpec spec;
    (void)perch::policy::read_weights(file, spec);
  });
  return 0;
}

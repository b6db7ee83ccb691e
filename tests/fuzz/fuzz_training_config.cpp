// libFuzzer target: the training config parser (training/training_config.h), every field checked
// (validate). Seed corpus: training/configs/ and training/configs/reference/.
#include <string>

#include "tests/fuzz/fuzz_input.h"
#include "training/training_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  perch::fuzz::expect_no_crash([&] { (void)perch::training::parse_training_config(text, "fuzz input"); });
  return 0;
}

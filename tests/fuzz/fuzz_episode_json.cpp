// libFuzzer target: the episode JSON reader (viewer/episode_file.h: episode_from_json, what
// load_episode and `perch view --episode` run on a file's text). Seed corpus: a short episode
// written by make_fuzz_corpus.
#include <string_view>

#include "tests/fuzz/fuzz_input.h"
#include "viewer/episode_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  perch::fuzz::expect_no_crash([&] { (void)perch::viewer::episode_from_json(text, "fuzz input"); });
  return 0;
}

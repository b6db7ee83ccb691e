// The APNG writer's file is a valid PNG (libpng reads frame 0) with one fcTL per frame and the
// frame count in acTL.
#include "viewer/animation.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "tests/temp_path.h"

namespace perch::viewer {
namespace {

TEST(Apng, ThreeFramesReadBackAsAPngWithAnimationChunks) {
  std::vector<Image> frames = {Image(6, 4, {255, 0, 0}), Image(6, 4, {0, 255, 0}), Image(6, 4, {0, 0, 255})};
  frames[0].set(5, 3, {1, 2, 3});
  const auto file = perch::test::temp_path("perch_apng_test.png");
  write_apng(frames, 0.04, file);
  // Frame 0 is the default image every PNG reader sees.
  const Image first = read_png(file);
  EXPECT_EQ(first.rgb, frames[0].rgb);
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(file);
  const auto count = [&](const std::string& tag) {
    int n = 0;
    for (std::size_t p = bytes.find(tag); p != std::string::npos; p = bytes.find(tag, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("acTL"), 1);
  EXPECT_EQ(count("fcTL"), 3);
  EXPECT_EQ(count("fdAT"), 2);
  const std::size_t actl = bytes.find("acTL");
  const auto u32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(bytes[at])) << 24) | (std::uint32_t(std::uint8_t(bytes[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(bytes[at + 2])) << 8) | std::uint32_t(std::uint8_t(bytes[at + 3]));
  };
  EXPECT_EQ(u32(actl + 4), 3u);  // num_frames
  EXPECT_EQ(u32(actl + 8), 0u);  // loop forever
}

TEST(Apng, RejectsBadInput) {
  const auto file = perch::test::temp_path("perch_apng_bad.png");
  EXPECT_THROW(write_apng({}, 0.04, file), std::invalid_argument);
  EXPECT_THROW(write_apng({Image(2, 2), Image(3, 2)}, 0.04, file), std::invalid_argument);
  EXPECT_THROW(write_apng({Image(2, 2)}, 0.0, file), std::invalid_argument);
  EXPECT_THROW(write_apng({Image(2, 2)}, 0.04, "/nonexistent_perch_dir/a.png"), std::runtime_error);
}

}  // namespace
}  // namespace perch::viewer

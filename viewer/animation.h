#pragma once
// Animated PNG (APNG) writer: an approach as an animation that browsers and GitHub play, with no
// dependency beyond zlib (already linked by libpng). Viewers without APNG support show frame 0.
// Format: https://wiki.mozilla.org/APNG_Specification (acTL, fcTL, IDAT for frame 0, fdAT).

#include <filesystem>
#include <vector>

#include "viewer/image.h"

namespace perch::viewer {

/// Writes `frames` (all the same size, at least one) as an APNG that loops forever, showing each
/// frame for `frame_period_s` (in (0, 65] s, stored as a 1/1000 s fraction). Throws
/// std::invalid_argument for bad frames or period, std::runtime_error naming the path on I/O errors.
void write_apng(const std::vector<Image>& frames, double frame_period_s, const std::filesystem::path& file);

}  // namespace perch::viewer

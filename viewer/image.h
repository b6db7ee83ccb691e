#pragma once
// An 8-bit RGB raster, the common currency of the viewer: the renderer reads the GL framebuffer
// into one, the filmstrip and the plot draw into one, and it is written as PNG.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace perch::viewer {

/// 8-bit sRGB colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// Row-major RGB image, row 0 at the top (PNG order, not GL's bottom-up order).
struct Image {
  int width = 0;                  ///< pixels, ≥ 0
  int height = 0;                 ///< pixels, ≥ 0
  std::vector<std::uint8_t> rgb;  ///< width · height · 3 bytes

  Image() = default;
  Image(int width_px, int height_px, Rgb fill = {});

  [[nodiscard]] bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  [[nodiscard]] Rgb at(int x, int y) const;
  void set(int x, int y, Rgb c);  ///< ignores pixels outside the image
  /// Alpha-blends c over the pixel (alpha in [0, 1]); ignores pixels outside the image.
  void blend(int x, int y, Rgb c, double alpha);
};

/// Writes `image` as an 8-bit RGB PNG. Throws std::runtime_error naming the path when the file
/// cannot be opened (missing directory, no permission) or libpng fails.
void write_png(const Image& image, const std::filesystem::path& file);

/// Reads an 8-bit RGB or RGBA PNG (alpha is dropped). Throws std::runtime_error naming the path.
[[nodiscard]] Image read_png(const std::filesystem::path& file);

/// Copies `src` into `dst` with its top-left corner at (x0, y0), clipped to `dst`.
void blit(const Image& src, Image& dst, int x0, int y0);

}  // namespace perch::viewer

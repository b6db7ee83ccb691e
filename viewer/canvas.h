#pragma once
// 2-D drawing on an Image for the plot and the filmstrip's annotations: antialiased thick lines,
// filled rectangles and text in a built-in 5×7 bitmap font (so the viewer needs no font package).

#include <string_view>

#include "viewer/image.h"

namespace perch::viewer {

/// Antialiased line from (x0, y0) to (x1, y1) in pixel coordinates (pixel centres at .5), width in
/// pixels; coverage falls off linearly over the last pixel of the width.
void draw_line(Image& image, double x0, double y0, double x1, double y1, Rgb colour, double width_px = 1.0);

/// Fills the pixels x ∈ [x0, x0 + w), y ∈ [y0, y0 + h), clipped to the image.
void fill_rect(Image& image, int x0, int y0, int w, int h, Rgb colour, double alpha = 1.0);

/// Text height in pixels at `scale` (glyph cell is 6×8 px at scale 1).
[[nodiscard]] int text_height(int scale = 1);
/// Width of `utf8` in pixels at `scale`.
[[nodiscard]] int text_width(std::string_view utf8, int scale = 1);
/// Draws `utf8` with its top-left corner at (x, y). ASCII 32–126, '°' and 'π' have glyphs; any
/// other code point draws as '?'.
void draw_text(Image& image, int x, int y, std::string_view utf8, Rgb colour, int scale = 1);

}  // namespace perch::viewer

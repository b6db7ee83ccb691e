#include "viewer/animation.h"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace perch::viewer {
namespace {

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}
void put_u16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}

// One PNG chunk: length, type, data, CRC-32 over type and data.
void put_chunk(std::vector<std::uint8_t>& out, const char type[5], const std::vector<std::uint8_t>& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t type_at = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  const uLong crc = crc32(0L, out.data() + type_at, static_cast<uInt>(4 + data.size()));
  put_u32(out, static_cast<std::uint32_t>(crc));
}

// Scanlines with filter type 0 (none), deflated.
std::vector<std::uint8_t> compressed_scanlines(const Image& img) {
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(img.height) * (1 + img.width * 3));
  for (int y = 0; y < img.height; ++y) {
    raw.push_back(0);
    const auto* row = img.rgb.data() + static_cast<std::size_t>(y) * img.width * 3;
    raw.insert(raw.end(), row, row + img.width * 3);
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> out(size);
  if (compress2(out.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 6) != Z_OK) {
    throw std::runtime_error("APNG: zlib compression failed");
  }
  out.resize(size);
  return out;
}

}  // namespace

void write_apng(const std::vector<Image>& frames, double frame_period_s, const std::filesystem::path& file) {
  if (frames.empty()) throw std::invalid_argument("APNG: no frames");
  if (!(frame_period_s > 0.0 && frame_period_s <= 65.0)) {
    throw std::invalid_argument("APNG: frame period must be in (0, 65] s, got " + std::to_string(frame_period_s));
  }
  const int w = frames.front().width, h = frames.front().height;
  if (w <= 0 || h <= 0) throw std::invalid_argument("APNG: empty frames");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].width != w || frames[i].height != h) {
      throw std::invalid_argument("APNG: frame " + std::to_string(i) + " is " + std::to_string(frames[i].width) + "×" +
                                  std::to_string(frames[i].height) + ", frame 0 is " + std::to_string(w) + "×" +
                                  std::to_string(h));
    }
  }
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> d;
  put_u32(d, static_cast<std::uint32_t>(w));
  put_u32(d, static_cast<std::uint32_t>(h));
  d.insert(d.end(), {8, 2, 0, 0, 0});  // 8-bit RGB, deflate, adaptive filtering, no interlace
  put_chunk(png, "IHDR", d);
  d.clear();
  put_u32(d, static_cast<std::uint32_t>(frames.size()));
  put_u32(d, 0);  // loop forever
  put_chunk(png, "acTL", d);

  const auto delay_ms = static_cast<std::uint16_t>(std::lround(frame_period_s * 1000.0));
  std::uint32_t sequence = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    d.clear();
    put_u32(d, sequence++);
    put_u32(d, static_cast<std::uint32_t>(w));
    put_u32(d, static_cast<std::uint32_t>(h));
    put_u32(d, 0);  // x offset
    put_u32(d, 0);  // y offset
    put_u16(d, delay_ms);
    put_u16(d, 1000);
    d.push_back(0);  // dispose: none
    d.push_back(0);  // blend: source (full frames replace the canvas)
    put_chunk(png, "fcTL", d);
    const std::vector<std::uint8_t> data = compressed_scanlines(frames[i]);
    if (i == 0) {
      put_chunk(png, "IDAT", data);
    } else {
      d.clear();
      put_u32(d, sequence++);
      d.insert(d.end(), data.begin(), data.end());
      put_chunk(png, "fdAT", d);
    }
  }
  put_chunk(png, "IEND", {});

  std::ofstream out(file, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write APNG " + file.string() + ": " + std::strerror(errno));
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write APNG " + file.string() + " (write failed)");
}

}  // namespace perch::viewer

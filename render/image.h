#pragma once
// Plain RGBA8 image: the currency between the renderer, the reconstruction and
// the file I/O in service/. Row 0 is the top row, 4 bytes per pixel (R, G, B, A).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lippmann::render {

struct ImageRGBA8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 4, row-major

  ImageRGBA8() = default;
  ImageRGBA8(int w, int h) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h) * 4, 0) {}

  bool empty() const { return width <= 0 || height <= 0; }
  std::uint8_t* row(int r) { return pixels.data() + std::size_t(r) * std::size_t(width) * 4; }
  const std::uint8_t* row(int r) const { return pixels.data() + std::size_t(r) * std::size_t(width) * 4; }
  const std::uint8_t* at(int col, int r) const { return row(r) + std::size_t(col) * 4; }
  std::uint8_t* at(int col, int r) { return row(r) + std::size_t(col) * 4; }

  /// True when some pixel is not fully opaque (alpha < 255).
  bool has_transparency() const {
    for (std::size_t i = 3; i < pixels.size(); i += 4)
      if (pixels[i] != 255) return true;
    return false;
  }
};

/// Peak signal-to-noise ratio over the RGB channels, in dB (alpha ignored).
/// Identical images give +infinity is avoided: they give 99 dB, a finite value
/// that compares correctly against any threshold. Sizes must match.
double psnr_rgb(const ImageRGBA8& a, const ImageRGBA8& b);

/// Largest absolute difference of any RGB channel of any pixel.
int max_abs_diff_rgb(const ImageRGBA8& a, const ImageRGBA8& b);

}  // namespace lippmann::render

#pragma once
// What the tracker computes on camera images (common/image.h: ImageView,
// BgrImage, YuyvImage): masks, pixel rectangles, the full-range YCbCr
// arithmetic of its skin model, and the 4:2:2 encoding its tests feed it.
// Row 0 is the top row; pixel (col, row) has its centre at integer
// coordinates (col, row), as in OpenCV.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/image.h"

namespace lippmann::vision {

// The camera's pixels come as common's image vocabulary, which the tracker's
// code names without the prefix.
using common::BgrImage;
using common::ImageView;
using common::PixelFormat;
using common::YuyvImage;

/// Binary (0/1) or grey mask, one byte per pixel, tightly packed.
struct Mask {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;

  void resize(int w, int h) {
    width = w;
    height = h;
    data.assign(std::size_t(w) * std::size_t(h), 0);
  }
  std::uint8_t* row(int r) { return data.data() + std::size_t(r) * std::size_t(width); }
  const std::uint8_t* row(int r) const { return data.data() + std::size_t(r) * std::size_t(width); }
};

/// Axis-aligned pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};

/// The part of rect inside the image (empty when they do not overlap).
inline PixelRect clamp_rect(PixelRect rect, const ImageView& image) {
  rect.x0 = std::clamp(rect.x0, 0, image.width);
  rect.x1 = std::clamp(rect.x1, rect.x0, image.width);
  rect.y0 = std::clamp(rect.y0, 0, image.height);
  rect.y1 = std::clamp(rect.y1, rect.y0, image.height);
  return rect;
}

/// Full-range BT.601 (JPEG) chroma of an RGB colour, in integer fixed point
/// (8 fractional bits, rounded): the same numbers a full-range YUYV camera emits.
/// Clamped to 255 (pure blue or red would round to 256).
inline int chroma_cb(int r, int g, int b) {
  const int v = (-43 * r - 85 * g + 128 * b + 32768 + 128) >> 8;
  return v > 255 ? 255 : v;
}
inline int chroma_cr(int r, int g, int b) {
  const int v = (128 * r - 107 * g - 21 * b + 32768 + 128) >> 8;
  return v > 255 ? 255 : v;
}
inline int luma_y(int r, int g, int b) {
  return (77 * r + 150 * g + 29 * b + 128) >> 8;
}

/// 4:2:2 encoding of a BGR image (odd widths drop the last column): luma per
/// pixel, chroma of the pair's mean colour. What a full-range YUYV camera would send.
YuyvImage bgr_to_yuyv(const ImageView& bgr);

}  // namespace lippmann::vision

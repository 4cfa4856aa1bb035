#pragma once
// The synthetic stereo frames the VM tests feed through v4l2loopback: a bright
// disk at a known position (the ground truth) and the frame's index as a
// barcode in the top rows, so a captured frame says which written frame it is.

#include <cmath>
#include <cstdint>
#include <vector>

#include "common/image.h"
#include "drivers/frame.h"

namespace lippmann::vmtest {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kBlobRadiusPx = 12;
constexpr int kBarRows = 8;
constexpr int kBitWidthPx = 16;

struct Point {
  double x_px, y_px;
};

/// Where frame `index` of camera `side` (0 left, 1 right) has its disk centre.
inline Point ground_truth(std::uint32_t index, int side) {
  const int x = 100 + static_cast<int>((index * 7) % 400) - (side == 1 ? 30 : 0);
  const int y = 120 + static_cast<int>((index * 3) % 240);
  return {static_cast<double>(x), static_cast<double>(y)};
}

/// Writes `index` as a barcode into the top rows of a kWidth x kHeight YUYV
/// image (grey bars: chroma neutral).
inline void stamp_index(std::vector<std::uint8_t>& yuyv, std::uint32_t index) {
  for (int y = 0; y < kBarRows; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const int bit = x / kBitWidthPx;
      const auto o = (static_cast<std::size_t>(y) * kWidth + static_cast<std::size_t>(x)) * 2;
      yuyv[o] = bit < 32 && ((index >> bit) & 1u) ? 235 : 16;
      yuyv[o + 1] = 128;
    }
}

/// A YUYV image (2 bytes a pixel) of frame `index` for `side`. Drawn with
/// plain loops over the few pixels that differ: under emulation the writer
/// must keep up with 30 frames a second for two cameras.
inline std::vector<std::uint8_t> make_yuyv(std::uint32_t index, int side) {
  std::vector<std::uint8_t> img(static_cast<std::size_t>(kWidth) * kHeight * 2);
  for (std::size_t o = 0; o < img.size(); o += 2) {
    img[o] = 40;
    img[o + 1] = 128;
  }
  auto set = [&](int x, int y, std::uint8_t luma) {
    img[(static_cast<std::size_t>(y) * kWidth + static_cast<std::size_t>(x)) * 2] = luma;
  };
  stamp_index(img, index);
  const Point c = ground_truth(index, side);
  const int cx = static_cast<int>(c.x_px), cy = static_cast<int>(c.y_px);
  for (int dy = -kBlobRadiusPx; dy <= kBlobRadiusPx; ++dy)
    for (int dx = -kBlobRadiusPx; dx <= kBlobRadiusPx; ++dx)
      if (dx * dx + dy * dy <= kBlobRadiusPx * kBlobRadiusPx) set(cx + dx, cy + dy, 235);
  return img;
}

inline std::uint32_t decode_index(const drivers::Frame& f) {
  std::uint32_t index = 0;
  for (int bit = 0; bit < 32; ++bit)
    if (drivers::luma_at(f, bit * kBitWidthPx + kBitWidthPx / 2, kBarRows / 2) > 128) index |= 1u << bit;
  return index;
}

/// Centroid of the bright pixels below the barcode; {-1,-1} when none.
inline Point blob_centroid(const drivers::Frame& f) {
  double sx = 0, sy = 0;
  long n = 0;
  const bool yuyv = f.format == common::PixelFormat::yuyv;
  for (int y = kBarRows + 4; y < f.height; ++y) {
    const std::uint8_t* row = f.data.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(f.stride_bytes);
    for (int x = 0; x < f.width; ++x) {
      // YUYV: luma is every other byte; BGR: green dominates luma and the
      // disk is grey, so green alone decides.
      const int luma = yuyv ? row[static_cast<std::size_t>(x) * 2] : row[static_cast<std::size_t>(x) * 3 + 1];
      if (luma > 128) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  }
  if (n == 0) return {-1, -1};
  return {sx / static_cast<double>(n), sy / static_cast<double>(n)};
}

}  // namespace lippmann::vmtest

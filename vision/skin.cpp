#include "vision/skin.h"

#include <algorithm>
#include <cstring>

// The per-pixel loops are plain C++ that GCC vectorises; on x86-64 they are
// also compiled for AVX2 and picked at load time (ifunc), so the package still
// runs on any x86-64 CPU while the common case gets 32-byte vectors (the
// stride-3 BGR loads only vectorise well with AVX2's shuffles).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define LIPPMANN_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define LIPPMANN_VECTOR_CLONES
#endif

namespace lippmann::vision {
namespace {

// Chroma box on the unscaled 16-bit sums: Cb = (S + 32896) >> 8 with
// S = 128 B - 43 R - 85 G in [-32640, 32640], so lo <= Cb <= hi becomes
// 256 lo - 32896 <= S <= 256 hi - 32641 (with 255 meaning no upper limit, as
// the clamped chroma never exceeds 255). The sums fit int16: 16 lanes per AVX2 op.
struct Box16 {
  std::int16_t cb_lo, cb_hi, cr_lo, cr_hi;
};

std::int16_t lower_bound16(int lo) {
  return std::int16_t(std::clamp(256 * lo - 32896, -32768, 32767));
}
std::int16_t upper_bound16(int hi) {
  return hi >= 255 ? std::int16_t(32767) : std::int16_t(std::clamp(256 * hi - 32641, -32768, 32767));
}
Box16 box16(const SkinParams& p) {
  return {lower_bound16(p.cb_min), upper_bound16(p.cb_max), lower_bound16(p.cr_min), upper_bound16(p.cr_max)};
}

// One row of BGR pixels into 0/1. Written as a plain loop over independent
// pixels so that the compiler vectorises it (no branches, no lookups).
template <int Stride>
LIPPMANN_VECTOR_CLONES void classify_bgr_row(const std::uint8_t* bgr, int n, Box16 box, std::uint8_t* out) {
  for (int i = 0; i < n; ++i) {
    const std::uint8_t* px = bgr + std::size_t(i) * Stride;
    const std::int16_t b = px[0], g = px[1], r = px[2];
    const auto cb = std::int16_t(128 * b - 43 * r - 85 * g);
    const auto cr = std::int16_t(128 * r - 107 * g - 21 * b);
    out[i] = std::uint8_t((cb >= box.cb_lo) & (cb <= box.cb_hi) & (cr >= box.cr_lo) & (cr <= box.cr_hi));
  }
}

// One row of YUYV pairs: the camera's chroma is tested as it is. Repeat = 2
// writes both pixels of a pair, 1 one mask pixel per pair (half resolution).
template <int Repeat>
LIPPMANN_VECTOR_CLONES void classify_yuyv_row(const std::uint8_t* yuyv, int pairs, const SkinParams& p,
                                              std::uint8_t* out) {
  const int cb_lo = p.cb_min, cb_hi = p.cb_max, cr_lo = p.cr_min, cr_hi = p.cr_max;
  for (int i = 0; i < pairs; ++i) {
    const int cb = yuyv[4 * i + 1], cr = yuyv[4 * i + 3];
    const auto m = std::uint8_t((cb >= cb_lo) & (cb <= cb_hi) & (cr >= cr_lo) & (cr <= cr_hi));
    for (int k = 0; k < Repeat; ++k) out[Repeat * i + k] = m;
  }
}

void size_mask(Mask& mask, int w, int h) {
  if (mask.width != w || mask.height != h || mask.data.size() != std::size_t(w) * std::size_t(h)) {
    mask.width = w;
    mask.height = h;
    mask.data.resize(std::size_t(w) * std::size_t(h));
  }
}

template <int K>
LIPPMANN_VECTOR_CLONES void horizontal_vote(const std::uint16_t* padded, int width, int threshold, std::uint8_t* out) {
  for (int x = 0; x < width; ++x) {
    int s = 0;
    for (int j = 0; j < K; ++j) s += padded[x + j];
    out[x] = std::uint8_t(s > threshold);
  }
}

}  // namespace

YuyvImage bgr_to_yuyv(const ImageView& bgr) {
  YuyvImage out;
  out.width = bgr.width & ~1;
  out.height = bgr.height;
  out.pixels.resize(std::size_t(out.width) * std::size_t(out.height) * 2);
  for (int r = 0; r < out.height; ++r) {
    const std::uint8_t* s = bgr.row(r);
    std::uint8_t* d = out.pixels.data() + std::size_t(r) * std::size_t(out.width) * 2;
    for (int i = 0; i < out.width / 2; ++i) {
      const std::uint8_t* p0 = s + std::size_t(i) * 6;
      const std::uint8_t* p1 = p0 + 3;
      std::uint8_t* q = d + std::size_t(i) * 4;
      // The pair's chroma is that of its mean colour (rounded), so a pair of one
      // colour keeps exactly the chroma the BGR path computes for it.
      const int b = (p0[0] + p1[0] + 1) / 2, g = (p0[1] + p1[1] + 1) / 2, rr = (p0[2] + p1[2] + 1) / 2;
      q[0] = std::uint8_t(luma_y(p0[2], p0[1], p0[0]));
      q[1] = std::uint8_t(chroma_cb(rr, g, b));
      q[2] = std::uint8_t(luma_y(p1[2], p1[1], p1[0]));
      q[3] = std::uint8_t(chroma_cr(rr, g, b));
    }
  }
  return out;
}

void classify_skin(const ImageView& image, PixelRect rect, const SkinParams& params, Mask& mask) {
  rect = clamp_rect(rect, image);
  if (image.format == PixelFormat::yuyv) {
    rect.x0 &= ~1;
    rect.x1 = std::min((rect.x1 + 1) & ~1, image.width & ~1);
  }
  const int w = std::max(0, rect.width()), h = std::max(0, rect.height());
  size_mask(mask, w, h);
  for (int r = 0; r < h; ++r) {
    const std::uint8_t* src = image.row(rect.y0 + r);
    if (image.format == PixelFormat::bgr8)
      classify_bgr_row<3>(src + std::size_t(rect.x0) * 3, w, box16(params), mask.row(r));
    else
      classify_yuyv_row<2>(src + std::size_t(rect.x0) * 2, w / 2, params, mask.row(r));
  }
}

void classify_skin_half(const ImageView& image, PixelRect rect, const SkinParams& params, Mask& mask) {
  rect = clamp_rect(rect, image);
  rect.x0 &= ~1;
  rect.y0 &= ~1;
  if (image.format == PixelFormat::yuyv) rect.x1 = std::min(rect.x1, image.width & ~1);
  const int w = std::max(0, (rect.width() + 1) / 2), h = std::max(0, (rect.height() + 1) / 2);
  size_mask(mask, w, h);
  // BGR: classify the whole row with the stride-3 loop (which vectorises; a
  // stride-6 one does not) and keep every second pixel.
  std::vector<std::uint8_t> full_row(image.format == PixelFormat::bgr8 ? std::size_t(2 * w) : 0);
  const int full_w = std::min(2 * w, image.width - rect.x0);
  for (int r = 0; r < h; ++r) {
    const std::uint8_t* src = image.row(rect.y0 + 2 * r);
    if (image.format == PixelFormat::bgr8) {
      classify_bgr_row<3>(src + std::size_t(rect.x0) * 3, full_w, box16(params), full_row.data());
      std::uint8_t* dst = mask.row(r);
      for (int i = 0; i < w; ++i) dst[i] = full_row[std::size_t(i) * 2];
    } else {
      classify_yuyv_row<1>(src + std::size_t(rect.x0) * 2, w, params, mask.row(r));
    }
  }
}

namespace {

LIPPMANN_VECTOR_CLONES void add_rows(std::uint16_t* col, const std::uint8_t* add, const std::uint8_t* sub, int w) {
  for (int x = 0; x < w; ++x) col[x] = std::uint16_t(col[x] + add[x] - sub[x]);
}

}  // namespace

void median_binary(const Mask& in, int window_px, Mask& out, std::vector<std::uint16_t>& scratch) {
  const int w = in.width, h = in.height;
  out.width = w;
  out.height = h;
  out.data.resize(in.data.size());
  if (window_px <= 1 || w == 0 || h == 0) {
    std::copy(in.data.begin(), in.data.end(), out.data.begin());
    return;
  }
  const int rad = window_px / 2, k = 2 * rad + 1;
  const int threshold = (k * k) / 2;  // majority: more than half of k*k
  // scratch: column sums over k rows (with rad replicated entries on each side).
  scratch.assign(std::size_t(w) + std::size_t(rad) * 2, 0);
  std::uint16_t* col = scratch.data() + rad;
  for (int dy = -rad; dy <= rad; ++dy) {
    const std::uint8_t* src = in.row(std::clamp(dy, 0, h - 1));
    for (int x = 0; x < w; ++x) col[x] = std::uint16_t(col[x] + src[x]);
  }
  for (int y = 0; y < h; ++y) {
    if (y > 0) {
      const std::uint8_t* add = in.row(std::min(y + rad, h - 1));
      const std::uint8_t* sub = in.row(std::max(y - rad - 1, 0));
      add_rows(col, add, sub, w);
    }
    for (int j = 1; j <= rad; ++j) {
      col[-j] = col[0];
      col[w - 1 + j] = col[w - 1];
    }
    std::uint8_t* dst = out.row(y);
    switch (k) {
      case 3:
        horizontal_vote<3>(scratch.data(), w, threshold, dst);
        break;
      case 5:
        horizontal_vote<5>(scratch.data(), w, threshold, dst);
        break;
      case 7:
        horizontal_vote<7>(scratch.data(), w, threshold, dst);
        break;
      default: {
        int s = 0;
        for (int j = 0; j < k; ++j) s += scratch[std::size_t(j)];
        for (int x = 0; x < w; ++x) {
          dst[x] = std::uint8_t(s > threshold);
          if (x + 1 < w) s += scratch[std::size_t(x) + std::size_t(k)] - scratch[std::size_t(x)];
        }
      }
    }
  }
}

}  // namespace lippmann::vision

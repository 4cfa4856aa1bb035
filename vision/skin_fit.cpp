#include "vision/skin_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lippmann::vision {

std::string to_string(SkinFitStatus s) {
  switch (s) {
    case SkinFitStatus::ok:
      return "ok";
    case SkinFitStatus::too_few_samples:
      return "too_few_samples";
    case SkinFitStatus::too_wide:
      return "too_wide";
  }
  return "unknown";
}

Ycbcr pixel_ycbcr(const ImageView& image, int x, int y) {
  const std::uint8_t* row = image.row(y);
  if (image.format == PixelFormat::yuyv) {
    const std::uint8_t* pair = row + std::size_t(x / 2) * 4;
    return {pair[std::size_t(x & 1) * 2], pair[1], pair[3]};
  }
  const std::uint8_t* p = row + std::size_t(x) * 3;
  return {luma_y(p[2], p[1], p[0]), chroma_cb(p[2], p[1], p[0]), chroma_cr(p[2], p[1], p[0])};
}

namespace {

bool in_box(const SkinParams& b, int cb, int cr) {
  return cb >= b.cb_min && cb <= b.cb_max && cr >= b.cr_min && cr <= b.cr_max;
}

// [lo, hi] = [a - w, b + w] inside [plo, phi].
void widened(int a, int b, int w, int plo, int phi, int& lo, int& hi) {
  lo = std::max(plo, a - w);
  hi = std::min(phi, b + w);
}

// Smallest value whose cumulative count exceeds `skip` from the low end, and
// the same from the high end.
void trimmed_range(const std::array<std::uint32_t, 256>& h, long skip, int& lo, int& hi) {
  long acc = 0;
  lo = 0;
  for (int v = 0; v < 256; ++v) {
    acc += h[std::size_t(v)];
    if (acc > skip) {
      lo = v;
      break;
    }
  }
  acc = 0;
  hi = 255;
  for (int v = 255; v >= 0; --v) {
    acc += h[std::size_t(v)];
    if (acc > skip) {
      hi = v;
      break;
    }
  }
}

// The fitted range on one axis: the trimmed range padded, kept inside the
// plausible range and at least min_width wide.
void fitted_axis(int lo, int hi, const SkinFitParams& p, int plo, int phi, int& out_lo, int& out_hi) {
  out_lo = std::max(plo, lo - p.pad);
  out_hi = std::min(phi, hi + p.pad);
  if (out_hi - out_lo < p.min_width) {
    const int centre = (out_lo + out_hi) / 2;
    out_lo = std::max(plo, centre - p.min_width / 2);
    out_hi = std::min(phi, out_lo + p.min_width);
    out_lo = std::max(plo, out_hi - p.min_width);
  }
}

}  // namespace

SkinSampler::SkinSampler(SkinParams current, SkinFitParams params)
    : current_(current), search_(current), params_(params) {
  const SkinParams& pl = params_.plausible;
  widened(current.cb_min, current.cb_max, params_.widen, pl.cb_min, pl.cb_max, search_.cb_min, search_.cb_max);
  widened(current.cr_min, current.cr_max, params_.widen, pl.cr_min, pl.cr_max, search_.cr_min, search_.cr_max);
}

void SkinSampler::clear() {
  cb_.fill(0);
  cr_.fill(0);
  samples_ = inside_ = 0;
  accepted_ = rejected_ = 0;
}

int SkinSampler::add(const ImageView& image, Vec2 tip_px) {
  if (image.empty() || !std::isfinite(tip_px.x) || !std::isfinite(tip_px.y)) return 0;
  const int w = image.format == PixelFormat::yuyv ? image.width & ~1 : image.width;
  const int tx = int(std::lround(tip_px.x)), ty = int(std::lround(tip_px.y));
  if (tx < 0 || ty < 0 || tx >= w || ty >= image.height) return 0;
  const int r = std::max(1, params_.radius_px);
  const int x0 = std::max(0, tx - r), x1 = std::min(w, tx + r + 1);
  const int y0 = std::max(0, ty - r), y1 = std::min(image.height, ty + r + 1);
  const int ww = x1 - x0, wh = y1 - y0;

  // state: 0 = not looked at, 1 = not skin, 2 = skin (queued or taken).
  state_.assign(std::size_t(ww) * std::size_t(wh), 0);
  stack_.clear();
  auto skin_at = [&](int x, int y) {
    const Ycbcr c = pixel_ycbcr(image, x, y);
    return c.y >= params_.min_luma && c.y <= params_.max_luma && in_box(search_, c.cb, c.cr);
  };
  auto visit = [&](int x, int y) {
    std::uint8_t& s = state_[std::size_t(y - y0) * std::size_t(ww) + std::size_t(x - x0)];
    if (s) return;
    s = skin_at(x, y) ? 2 : 1;
    if (s == 2) stack_.push_back((y - y0) * ww + (x - x0));
  };
  // The tip lies on the silhouette's edge, so the seeds are the skin pixels
  // within 3 px of it rather than the one pixel under it.
  for (int y = std::max(y0, ty - 3); y <= std::min(y1 - 1, ty + 3); ++y)
    for (int x = std::max(x0, tx - 3); x <= std::min(x1 - 1, tx + 3); ++x) visit(x, y);
  std::array<std::uint32_t, 256> cb{}, cr{};
  long inside = 0;
  int added = 0;
  while (!stack_.empty()) {
    const int i = stack_.back();
    stack_.pop_back();
    const int x = x0 + i % ww, y = y0 + i / ww;
    const Ycbcr c = pixel_ycbcr(image, x, y);
    ++cb[std::size_t(c.cb)];
    ++cr[std::size_t(c.cr)];
    if (in_box(current_, c.cb, c.cr)) ++inside;
    ++added;
    if (x > x0) visit(x - 1, y);
    if (x + 1 < x1) visit(x + 1, y);
    if (y > y0) visit(x, y - 1);
    if (y + 1 < y1) visit(x, y + 1);
  }
  // A finger fills a small part of the window around its tip; a region that
  // fills most of it is a skin-coloured background (or light) the finger
  // touches, and would teach the model the background's colour.
  if (double(added) > params_.max_fill * double(ww) * double(wh)) {
    ++rejected_;
    return 0;
  }
  for (std::size_t v = 0; v < 256; ++v) {
    cb_[v] += cb[v];
    cr_[v] += cr[v];
  }
  inside_ += inside;
  samples_ += added;
  ++accepted_;
  return added;
}

SkinFit SkinSampler::fit() const {
  SkinFit f;
  f.skin = current_;
  f.samples = samples_;
  f.inside_current = samples_ > 0 ? double(inside_) / double(samples_) : 0;
  if (samples_ < params_.min_samples) {
    f.status = SkinFitStatus::too_few_samples;
    f.message = "only " + std::to_string(samples_) + " hand pixels sampled (" + std::to_string(params_.min_samples) +
                " needed)" +
                (rejected_ > 0 ? "; in " + std::to_string(rejected_) + " of " + std::to_string(rejected_ + accepted_) +
                                     " views the skin-coloured region around the tip was larger than a finger"
                               : std::string()) +
                "; the skin model stays";
    return f;
  }
  const long skip = long(std::floor(params_.trim * double(samples_)));
  int cb_lo, cb_hi, cr_lo, cr_hi;
  trimmed_range(cb_, skip, cb_lo, cb_hi);
  trimmed_range(cr_, skip, cr_lo, cr_hi);
  const std::string ranges = "Cb " + std::to_string(cb_lo) + ".." + std::to_string(cb_hi) + ", Cr " +
                             std::to_string(cr_lo) + ".." + std::to_string(cr_hi);
  if (cb_hi - cb_lo > params_.max_width || cr_hi - cr_lo > params_.max_width) {
    f.status = SkinFitStatus::too_wide;
    f.message = "the sampled chroma (" + ranges + ") is wider than one hand's (" + std::to_string(params_.max_width) +
                " levels); the skin model stays";
    return f;
  }
  const SkinParams& pl = params_.plausible;
  fitted_axis(cb_lo, cb_hi, params_, pl.cb_min, pl.cb_max, f.skin.cb_min, f.skin.cb_max);
  fitted_axis(cr_lo, cr_hi, params_, pl.cr_min, pl.cr_max, f.skin.cr_min, f.skin.cr_max);
  f.status = SkinFitStatus::ok;
  char inside[16];
  static_cast<void>(std::snprintf(inside, sizeof inside, "%.0f%%", 100 * f.inside_current));  // 0% to 100%: fits
  f.message = "skin model renewed from " + std::to_string(samples_) + " hand pixels (" + ranges + "; " + inside +
              " were inside the old box): Cb [" + std::to_string(f.skin.cb_min) + ", " + std::to_string(f.skin.cb_max) +
              "], Cr [" + std::to_string(f.skin.cr_min) + ", " + std::to_string(f.skin.cr_max) + "]";
  return f;
}

}  // namespace lippmann::vision

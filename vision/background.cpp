#include "vision/background.h"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

namespace lippmann::vision {

struct BackgroundModel::Impl {
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog;
  cv::Mat small, fg, background, moving;
  bool background_valid = false;
};

namespace {

/// 1/scale of the image, each output pixel the mean of a 2 x 2 sample of its
/// scale x scale block (noise down, a quarter of the block read). YUYV gives
/// Y, Cb, Cr channels: the subtractor does not care which three it gets.
void downscale(const ImageView& image, int scale, cv::Mat& out) {
  const int w = image.width / scale, h = image.height / scale;
  out.create(h, w, CV_8UC3);
  const int half = std::max(1, scale / 2);
  for (int r = 0; r < h; ++r) {
    const std::uint8_t* row0 = image.row(r * scale);
    const std::uint8_t* row1 = image.row(std::min(image.height - 1, r * scale + half));
    auto* o = out.ptr<std::uint8_t>(r);
    if (image.format == PixelFormat::bgr8) {
      for (int c = 0; c < w; ++c) {
        const std::size_t a = 3 * std::size_t(c * scale),
                          b = 3 * std::size_t(std::min(image.width - 1, c * scale + half));
        for (std::size_t k = 0; k < 3; ++k)
          o[3 * std::size_t(c) + k] = std::uint8_t((row0[a + k] + row0[b + k] + row1[a + k] + row1[b + k] + 2) / 4);
      }
    } else {
      // YUYV: Y of each pixel; Cb, Cr of its macropixel.
      for (int c = 0; c < w; ++c) {
        const int x0 = c * scale, x1 = std::min(image.width - 1, x0 + half);
        const std::size_t m0 = 4 * std::size_t(x0 / 2), m1 = 4 * std::size_t(x1 / 2);
        const std::size_t y0 = m0 + std::size_t(x0 & 1) * 2, y1 = m1 + std::size_t(x1 & 1) * 2;
        std::uint8_t* p = o + 3 * std::size_t(c);
        p[0] = std::uint8_t((row0[y0] + row0[y1] + row1[y0] + row1[y1] + 2) / 4);
        p[1] = std::uint8_t((row0[m0 + 1] + row0[m1 + 1] + row1[m0 + 1] + row1[m1 + 1] + 2) / 4);
        p[2] = std::uint8_t((row0[m0 + 3] + row0[m1 + 3] + row1[m0 + 3] + row1[m1 + 3] + 2) / 4);
      }
    }
  }
}

}  // namespace

BackgroundModel::BackgroundModel(BackgroundParams params) : params_(params), impl_(std::make_unique<Impl>()) {
  params_.scale = std::clamp(params_.scale, 1, 16);
  reset();
}
BackgroundModel::~BackgroundModel() = default;
BackgroundModel::BackgroundModel(BackgroundModel&&) noexcept = default;
BackgroundModel& BackgroundModel::operator=(BackgroundModel&&) noexcept = default;

void BackgroundModel::reset() {
  impl_->mog = cv::createBackgroundSubtractorMOG2(std::max(1, params_.history), params_.var_threshold, false);
  impl_->mog->setNMixtures(3);
  impl_->background_valid = false;
  learned_ = 0;
  quiet_ = 0;
  looked_ = 0;
  foreground_ = {};
  reference_.clear();
  ref_width_ = ref_height_ = 0;
  photometry_ = {};
  identity_ = true;
}

namespace {

/// The first column in [c, end) whose mask byte is set, or end: eight bytes at
/// a time (the mask is mostly clear, and a byte-wise scan of a full frame's
/// rows was most of keep_differing's time).
inline int next_set(const std::uint8_t* m, int c, int end) {
  if constexpr (std::endian::native == std::endian::little) {
    for (; c + 8 <= end; c += 8) {
      std::uint64_t w;
      std::memcpy(&w, m + c, sizeof w);
      if (w != 0) return c + std::countr_zero(w) / 8;
    }
  }
  while (c < end && m[c] == 0) ++c;
  return c;
}

/// The bytes of pixel x's three channels in a row: B, G, R, or (YUYV) its
/// Y and its macropixel's Cb, Cr.
inline std::array<std::size_t, 3> channel_bytes(bool bgr, int x) {
  if (bgr) {
    const std::size_t i0 = 3 * std::size_t(x);
    return {i0, i0 + 1, i0 + 2};
  }
  const std::size_t mp = 4 * std::size_t(x / 2);
  return {mp + std::size_t(x & 1) * 2, mp + 1, mp + 3};
}

}  // namespace

void BackgroundModel::keep_differing(const ImageView& image, int x0, int y0, int step, Mask& mask) const {
  if (reference_.empty() || image.width != ref_width_ || image.height != ref_height_ || image.format != ref_format_)
    return;
  const int t = params_.pixel_threshold * 16;
  const bool bgr = image.format == PixelFormat::bgr8;
  const int s = params_.scale;
  // The cell of column x: a shift for the usual power-of-two scale (a division per pixel costs).
  const int shift = std::has_single_bit(unsigned(s)) ? std::countr_zero(unsigned(s)) : -1;
  const auto needed = std::uint8_t(std::clamp(params_.min_learned_frames, 1, 255));
  // The mask columns inside the image: 0 <= x0 + c * step < width.
  const int c_begin = x0 >= 0 ? 0 : (-x0 + step - 1) / step;
  const int c_end = x0 < image.width ? std::min(mask.width, (image.width - x0 + step - 1) / step) : 0;
  for (int r = 0; r < mask.height; ++r) {
    const int y = y0 + r * step;
    std::uint8_t* m = mask.row(r);
    if (y < 0 || y >= image.height) continue;
    const std::uint8_t* row = image.row(y);
    const std::uint16_t* ref = reference_.data() + std::size_t(y) * ref_row_bytes_;
    const std::uint8_t* known = settled_.data() + std::size_t(y / s) * std::size_t(cell_cols_);
    const Normaliser* norm = identity_ ? nullptr : &normaliser(y);
    for (int c = next_set(m, c_begin, c_end); c < c_end; c = next_set(m, c + 1, c_end)) {
      const int x = x0 + c * step;
      if (known[shift >= 0 ? x >> shift : x / s] < needed) continue;
      const auto [i0, i1, i2] = channel_bytes(bgr, x);
      int d;
      if (!norm)
        d = std::max({std::abs(int(row[i0]) * 16 - int(ref[i0])), std::abs(int(row[i1]) * 16 - int(ref[i1])),
                      std::abs(int(row[i2]) * 16 - int(ref[i2]))});
      else
        d = std::max({std::abs((*norm)(0, row[i0]) - int(ref[i0])), std::abs((*norm)(1, row[i1]) - int(ref[i1])),
                      std::abs((*norm)(2, row[i2]) - int(ref[i2]))});
      if (d <= t) m[c] = 0;
    }
  }
}

void BackgroundModel::learn_reference(const ImageView& image, const cv::Mat& moving) {
  const std::size_t row_bytes = std::size_t(image.width) * (image.format == PixelFormat::bgr8 ? 3 : 2);
  if (reference_.empty() || image.width != ref_width_ || image.height != ref_height_ || image.format != ref_format_) {
    ref_width_ = image.width;
    ref_height_ = image.height;
    ref_format_ = image.format;
    ref_row_bytes_ = row_bytes;
    reference_.assign(row_bytes * std::size_t(image.height), 0);
    ref_frames_ = 0;
    cell_cols_ = (image.width + params_.scale - 1) / params_.scale;
    settled_.assign(std::size_t(cell_cols_) * std::size_t((image.height + params_.scale - 1) / params_.scale), 0);
  }
  // Weight 1 / 2^k: 1, 1/2, 1/4 ... down to the slowest rate.
  int k = 0;
  while (k < params_.reference_rate_log2 && (2L << k) <= ref_frames_ + 1) ++k;
  ++ref_frames_;
  // Never under what moves: the cells the coarse model calls foreground
  // (grown by one cell) keep their reference; the rest of the row is learned.
  // A still cell's bytes beyond pixel_threshold are counted over its rows
  // (before the update) to tell whether it matched the reference.
  const std::size_t bytes_per_px = image.format == PixelFormat::bgr8 ? 3 : 2;
  const int s = params_.scale;
  const int t = params_.pixel_threshold * 16;
  const std::size_t cell_bytes = std::size_t(s) * bytes_per_px;
  differing_.assign(std::size_t(cell_cols_), 0);
  const bool bgr = image.format == PixelFormat::bgr8;
  // The byte i of a row is channel kChannel[i % 12] (B G R, or Y Cb Y Cr as Y Cb Cr).
  static constexpr std::array<int, 12> kBgr{0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2},
      kYuyv{0, 1, 0, 2, 0, 1, 0, 2, 0, 1, 0, 2};
  const std::array<int, 12>& channel = bgr ? kBgr : kYuyv;
  for (int r = 0; r < image.height; ++r) {
    const std::uint8_t* src = image.row(r);
    std::uint16_t* ref = reference_.data() + std::size_t(r) * row_bytes;
    const Normaliser& norm = normaliser(r);
    auto value = [&](std::size_t i) {
      return identity_ ? int(src[i]) * 16 : std::clamp(norm(channel[i % 12], src[i]), 0, 65535);
    };
    const std::uint8_t* mv = k > 0 && r / s < moving.rows ? moving.ptr<std::uint8_t>(r / s) : nullptr;
    for (std::size_t i0 = 0, c = 0; i0 < row_bytes; i0 += cell_bytes, ++c) {
      if (mv && int(c) < moving.cols && mv[c] != 0) continue;
      const std::size_t i1 = std::min(row_bytes, i0 + cell_bytes);
      if (k == 0) {
        for (std::size_t i = i0; i < i1; ++i) ref[i] = std::uint16_t(value(i));
      } else {
        int differ = 0;
        for (std::size_t i = i0; i < i1; ++i) {
          const int d = value(i) - int(ref[i]);
          differ += std::abs(d) > t;
          ref[i] = std::uint16_t(int(ref[i]) + (d >> k));
        }
        differing_[c] = std::uint16_t(differing_[c] + differ);
      }
    }
    if (r % s != s - 1 && r != image.height - 1) continue;
    // The cell row is complete: a still cell that matched counts one more
    // settled frame, one that did not starts again; a moving one keeps its count.
    std::uint8_t* known = settled_.data() + std::size_t(r / s) * std::size_t(cell_cols_);
    const auto rows_in_cell = std::size_t(r % s) + 1;
    for (std::size_t i0 = 0, c = 0; i0 < row_bytes; i0 += cell_bytes, ++c) {
      if (mv && int(c) < moving.cols && mv[c] != 0) continue;
      const std::size_t bytes = (std::min(row_bytes, i0 + cell_bytes) - i0) * rows_in_cell;
      if (4 * std::size_t(differing_[c]) <= bytes)
        known[c] = std::uint8_t(std::min(255, known[c] + 1));
      else
        known[c] = 0;
      differing_[c] = 0;
    }
  }
}

namespace {

/// The median of a histogram of n values, bin b covering [lo + b w, lo + (b + 1) w),
/// interpolated within its bin.
double histogram_median(const std::uint32_t* h, int bins, long n, double lo, double w) {
  const double half = 0.5 * double(n);
  double acc = 0;
  for (int b = 0; b < bins; ++b) {
    if (acc + h[b] >= half && h[b] > 0) return lo + (b + (half - acc) / h[b]) * w;
    acc += h[b];
  }
  return lo + bins * w;
}

constexpr int kRatioBins = 1024;  // gains 0 .. 4 in 1/256 steps
constexpr double kRatioWidth = 4.0 / kRatioBins;
constexpr int kOffsetBins = 512;  // YUYV chroma offsets -64 .. 64 levels in 1/4 steps
constexpr double kOffsetLo = -64, kOffsetWidth = 128.0 / kOffsetBins;

}  // namespace

bool BackgroundModel::estimate_photometry(const ImageView& image) {
  auto identity = [&] {
    photometry_ = {};
    identity_ = true;
    return true;
  };
  if (!params_.photometry || reference_.empty() || image.width != ref_width_ || image.height != ref_height_ ||
      image.format != ref_format_)
    return identity();
  const bool bgr = image.format == PixelFormat::bgr8;
  // The grid: every 32nd column of every 8th row (1200 points on 640 x 480,
  // 40 in each 16-row band; 4800 points cost about 300 us a pair).
  const int s = params_.scale, step_x = 32, step_y = 8, band_rows = photometry_.band_rows;
  const int bands = (image.height + band_rows - 1) / band_rows;
  histogram_.assign(3 * std::size_t(kRatioBins), 0);
  samples_.clear();
  samples_.reserve(std::size_t(image.width / step_x + 1) * std::size_t(image.height / step_y + 1));
  // A grid point is room when no foreground cell of the last frame is within
  // two cells of it (the hand moves between the frames the coarse model
  // sees): the foreground cells (few) mark the grid points around them.
  const int gw = (image.width + step_x - 1) / step_x, gh = (image.height + step_y - 1) / step_y;
  near_.assign(std::size_t(gw) * std::size_t(gh), 0);
  const Mask& fg = foreground_;
  for (int r = 0; r < fg.height; ++r) {
    const std::uint8_t* f = fg.row(r);
    for (int c = next_set(f, 0, fg.width); c < fg.width; c = next_set(f, c + 1, fg.width)) {
      // Cells c +- 2 cover image columns [(c - 2) s, (c + 3) s).
      const int gx0 = std::max(0, ((c - 2) * s - step_x / 2 + step_x - 1) / step_x);
      const int gx1 = std::min(gw - 1, ((c + 3) * s - 1 - step_x / 2) / step_x);
      const int gy0 = std::max(0, ((r - 2) * s - step_y / 2 + step_y - 1) / step_y);
      const int gy1 = std::min(gh - 1, ((r + 3) * s - 1 - step_y / 2) / step_y);
      for (int gy = gy0; gy <= gy1; ++gy)
        for (int gx = gx0; gx <= gx1; ++gx) near_[std::size_t(gy) * std::size_t(gw) + std::size_t(gx)] = 1;
    }
  }
  long n = 0, all = 0;
  double sum_v = 0, sum_r = 0;  // every room point's first channel, usable or not
  for (int gy = 0, y = step_y / 2; y < image.height; ++gy, y += step_y) {
    const std::uint8_t* row = image.row(y);
    const std::uint16_t* ref = reference_.data() + std::size_t(y) * ref_row_bytes_;
    const std::uint8_t* near = near_.data() + std::size_t(gy) * std::size_t(gw);
    for (int gx = 0, x = step_x / 2; x < image.width; ++gx, x += step_x) {
      if (near[gx] != 0) continue;
      const std::array<std::size_t, 3> i = channel_bytes(bgr, x);
      Sample smp{y / band_rows, {}, {}};
      bool usable = true;
      for (int k = 0; k < 3; ++k) {
        smp.v[k] = double(row[i[std::size_t(k)]]);
        smp.r[k] = double(ref[i[std::size_t(k)]]) / 16.0;
      }
      sum_v += smp.v[0];
      sum_r += smp.r[0];
      ++all;
      // Ratios mean something away from black and from clipping (luma, or every channel).
      for (int k = 0; k < (bgr ? 3 : 1); ++k)
        usable = usable && smp.r[k] >= 24.0 && smp.r[k] <= 235.0 && smp.v[k] <= 250.0 && smp.v[k] >= 4.0;
      if (!usable) continue;
      for (int k = 0; k < (bgr ? 3 : 1); ++k) {
        const int b = std::min(kRatioBins - 1, int(smp.v[k] / smp.r[k] * (1.0 / kRatioWidth)));
        ++histogram_[std::size_t(k) * std::size_t(kRatioBins) + std::size_t(b)];
      }
      samples_.push_back(smp);
      ++n;
    }
  }
  const double range = std::max(1.0, params_.photometric_range);
  if (n < 64) {
    // Too few points to estimate from (a room too dark or too bright to
    // compare, or covered): keep the last estimate, unless the mean level
    // moved beyond any camera's gain (the lights went on in a dark room).
    const double mean_gain = (sum_v + double(all)) / (sum_r + double(all));
    return all < 64 || (mean_gain >= 1 / range && mean_gain <= range);
  }
  Photometry p;
  p.band_rows = band_rows;
  p.samples = int(n);
  for (int k = 0; k < (bgr ? 3 : 1); ++k)
    p.gain[std::size_t(k)] =
        histogram_median(histogram_.data() + std::ptrdiff_t(k) * kRatioBins, kRatioBins, n, 0, kRatioWidth);
  for (int k = 0; k < (bgr ? 3 : 1); ++k)
    if (!(p.gain[std::size_t(k)] >= 1 / range && p.gain[std::size_t(k)] <= range)) return false;
  if (!bgr) {  // the chroma offsets after the luma gain
    std::fill(histogram_.begin(), histogram_.end(), 0);
    for (const Sample& smp : samples_)
      for (int k = 1; k < 3; ++k) {
        const double d = (smp.v[k] - 128.0) - p.gain[0] * (smp.r[k] - 128.0);
        const int b = std::clamp(int((d - kOffsetLo) / kOffsetWidth), 0, kOffsetBins - 1);
        ++histogram_[std::size_t(k) * std::size_t(kRatioBins) + std::size_t(b)];
      }
    for (int k = 1; k < 3; ++k)
      p.gain[std::size_t(k)] =
          histogram_median(histogram_.data() + std::ptrdiff_t(k) * kRatioBins, kOffsetBins, n, kOffsetLo, kOffsetWidth);
  }
  // Bands of rows: what the global gain leaves (a rolling shutter's flicker),
  // on the sum of the channels (BGR) or luma.
  // The samples were taken row by row: those of a band are consecutive.
  p.band.assign(std::size_t(bands), 1.0f);
  band_ratios_.resize(samples_.size());
  for (std::size_t j = 0; j < samples_.size(); ++j) {
    const Sample& smp = samples_[j];
    const double predicted =
        bgr ? smp.r[0] * p.gain[0] + smp.r[1] * p.gain[1] + smp.r[2] * p.gain[2] : smp.r[0] * p.gain[0];
    const double seen = bgr ? smp.v[0] + smp.v[1] + smp.v[2] : smp.v[0];
    band_ratios_[j] = float(seen / std::max(1.0, predicted));
  }
  band_raw_.assign(std::size_t(bands), 1.0f);
  for (std::size_t j0 = 0; j0 < samples_.size();) {
    std::size_t j1 = j0;
    while (j1 < samples_.size() && samples_[j1].band == samples_[j0].band) ++j1;
    if (j1 - j0 >= 16) {  // fewer room points: the global gain alone
      const auto b0 = band_ratios_.begin() + std::ptrdiff_t(j0), b1 = band_ratios_.begin() + std::ptrdiff_t(j1);
      const auto mid = b0 + (b1 - b0) / 2;
      std::nth_element(b0, mid, b1);
      band_raw_[std::size_t(samples_[j0].band)] = std::clamp(*mid, 0.7f, 1.3f);
    }
    j0 = j1;
  }
  for (int b = 0; b < bands; ++b) {  // smoothed [1 2 1] / 4 (a flicker band spans several)
    const float l = band_raw_[std::size_t(std::max(0, b - 1))], r = band_raw_[std::size_t(std::min(bands - 1, b + 1))];
    p.band[std::size_t(b)] = 0.25f * l + 0.5f * band_raw_[std::size_t(b)] + 0.25f * r;
  }
  photometry_ = std::move(p);
  // Within 1 % of the reference (2.5 levels at full scale, far inside
  // pixel_threshold): compared and learned as it is, the fast path.
  bool near_identity = true;
  for (int k = 0; k < 3; ++k) {
    const double g = photometry_.gain[std::size_t(k)];
    near_identity = near_identity && (bgr || k == 0 ? std::abs(g - 1) < 0.01 : std::abs(g) < 0.5);
  }
  for (const float b : photometry_.band) near_identity = near_identity && std::abs(b - 1.0f) < 0.01f;
  identity_ = near_identity;
  // Per band and channel 16 v / (gain band) in 16.16 fixed point (YUYV
  // chroma: 16 (128 + (v - 128 - offset) / (gain band))).
  normalisers_.resize(std::size_t(bands));
  for (int b = 0; b < bands; ++b) {
    Normaliser& to_ref = normalisers_[std::size_t(b)];
    const auto band = double(photometry_.band[std::size_t(b)]);
    for (std::size_t k = 0; k < 3; ++k) {
      const double scale = 16.0 / ((bgr || k == 0 ? photometry_.gain[k] : photometry_.gain[0]) * band);
      to_ref.scale[k] = std::int64_t(std::llround(scale * 65536));
      const double base = !bgr && k > 0 ? 128 * 16 - (128 + photometry_.gain[k]) * scale : 0.0;
      to_ref.base[k] = std::int64_t(std::llround(base * 65536)) + 32768;
    }
  }
  return true;
}

void BackgroundModel::normalise_small(cv::Mat& small) const {
  if (identity_) return;
  for (int r = 0; r < small.rows; ++r) {
    const Normaliser& norm = normaliser(r * params_.scale);
    auto* o = small.ptr<std::uint8_t>(r);
    for (int c = 0; c < small.cols; ++c)
      for (int k = 0; k < 3; ++k) {
        std::uint8_t& v = o[3 * std::size_t(c) + std::size_t(k)];
        v = std::uint8_t(std::clamp((norm(k, v) + 8) / 16, 0, 255));
      }
  }
}

void BackgroundModel::apply(const ImageView& image, bool learn) {
  if (image.empty() || image.width < params_.scale || image.height < params_.scale) return;
  Impl& m = *impl_;
  const int cols = image.width / params_.scale, rows = image.height / params_.scale;
  if (learned_ > 0 && (cols != m.fg.cols || rows != m.fg.rows)) reset();  // another frame size: start again
  // The camera's photometry of this frame (every frame: the hand is found
  // through it). A gain beyond any camera's is the room's change: start again.
  if (!estimate_photometry(image)) {
    ++relearned_;
    reset();
  }
  const bool first = learned_ == 0;
  if (first) learn = true;  // nothing known yet: this frame starts the model
  // Once established the coarse model looks at every learn_every-th frame
  // only (learning from it, or checking for a global change); the hand is
  // found on the full-resolution reference in every frame.
  if (established() && looked_++ % std::max(1, params_.learn_every) != 0) return;
  downscale(image, params_.scale, m.small);
  normalise_small(m.small);
  if (learn) {
    // MOG2's own rate, 1 / min(2 * frames, history): fast from the first
    // frames, then slow.
    m.mog->apply(m.small, m.fg, -1);
    if (first) m.fg.setTo(0);  // the frame the model starts from is all background
    cv::dilate(m.fg, m.moving, cv::Mat());
    learn_reference(image, m.moving);
    ++learned_;
    m.background_valid = false;
  } else {
    if (!m.background_valid) {
      m.mog->getBackgroundImage(m.background);
      m.background_valid = !m.background.empty();
    }
    m.fg.create(m.small.size(), CV_8UC1);
    for (int r = 0; r < m.small.rows; ++r) {
      const std::uint8_t* s = m.small.ptr<std::uint8_t>(r);
      const std::uint8_t* b = m.background_valid ? m.background.ptr<std::uint8_t>(r) : s;
      auto* f = m.fg.ptr<std::uint8_t>(r);
      for (int c = 0; c < m.small.cols; ++c) {
        const std::uint8_t* sc = s + std::size_t(c) * 3;
        const std::uint8_t* bc = b + std::size_t(c) * 3;
        const int d = std::max({std::abs(sc[0] - bc[0]), std::abs(sc[1] - bc[1]), std::abs(sc[2] - bc[2])});
        f[c] = d > params_.frozen_threshold ? 255 : 0;
      }
    }
  }
  foreground_.resize(m.fg.cols, m.fg.rows);
  long count = 0;
  for (int r = 0; r < m.fg.rows; ++r) {
    const std::uint8_t* f = m.fg.ptr<std::uint8_t>(r);
    std::uint8_t* o = foreground_.row(r);
    for (int c = 0; c < m.fg.cols; ++c) {
      o[c] = f[c] == 255 ? 255 : 0;
      count += o[c] != 0;
    }
  }
  if (learn && !established()) {
    if (double(count) <= params_.quiet_frac * double(m.fg.total()))
      ++quiet_;
    else
      quiet_ = 0;
  }
  // Most of the frame changed at once: the room, not a hand. Start again from
  // this frame (it is all background now).
  if (learned_ > 1 && double(count) > params_.global_change_frac * double(m.fg.total())) {
    ++relearned_;
    reset();
    m.mog->apply(m.small, m.fg, -1);
    m.fg.setTo(0);
    learn_reference(image, m.fg);
    learned_ = 1;
    quiet_ = 1;
    foreground_.resize(m.fg.cols, m.fg.rows);
  }
}

}  // namespace lippmann::vision

#include "vision/background.h"

#include <algorithm>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

namespace lippmann::vision {

struct BackgroundModel::Impl {
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog;
  cv::Mat small, fg, background;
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
    for (int c = 0; c < w; ++c) {
      const int x0 = c * scale, x1 = std::min(image.width - 1, x0 + half);
      for (int k = 0; k < 3; ++k) {
        int sum;
        if (image.format == PixelFormat::bgr8) {
          sum = row0[3 * x0 + k] + row0[3 * x1 + k] + row1[3 * x0 + k] + row1[3 * x1 + k];
        } else {
          // YUYV: Y of each pixel; Cb, Cr of its macropixel.
          auto at = [&](const std::uint8_t* row, int x) {
            const std::uint8_t* m = row + std::size_t(x / 2) * 4;
            return k == 0 ? m[std::size_t(x & 1) * 2] : m[k == 1 ? 1 : 3];
          };
          sum = at(row0, x0) + at(row0, x1) + at(row1, x0) + at(row1, x1);
        }
        o[3 * c + k] = std::uint8_t((sum + 2) / 4);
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
  foreground_ = {};
}

bool BackgroundModel::is_foreground(int x, int y) const {
  const int c = x / params_.scale, r = y / params_.scale;
  if (c < 0 || r < 0 || c >= foreground_.width || r >= foreground_.height) return true;
  return foreground_.data[std::size_t(r) * std::size_t(foreground_.width) + std::size_t(c)] != 0;
}

void BackgroundModel::apply(const ImageView& image, bool learn) {
  if (image.empty() || image.width < params_.scale || image.height < params_.scale) return;
  Impl& m = *impl_;
  downscale(image, params_.scale, m.small);
  if (m.small.size() != m.fg.size() && learned_ > 0) reset();  // another frame size: start again
  if (learned_ == 0) learn = true;                             // nothing known yet: this frame starts the model
  if (learn) {
    // MOG2's own rate, 1 / min(2 * frames, history): fast from the first
    // frames, then slow.
    m.mog->apply(m.small, m.fg, -1);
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
  // Most of the frame changed at once: the room, not a hand. Start again from
  // this frame (it is all background now).
  if (learned_ > 1 && double(count) > params_.global_change_frac * double(m.fg.total())) {
    ++relearned_;
    reset();
    m.mog->apply(m.small, m.fg, -1);
    learned_ = 1;
    foreground_.resize(m.fg.cols, m.fg.rows);
  }
}

}  // namespace lippmann::vision

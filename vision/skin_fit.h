#pragma once
// Renewing the skin model from the user's own hand (what a calibration does
// besides the transform): the chroma of the pixels around the tracked
// fingertip, gathered over many frames, gives a chroma box fitted to this
// hand under this light. docs/vision.md, "Renewing the skin model".
//
//   vision::SkinSampler sampler(tracker.config().skin);
//   for (each tracked pair) { sampler.add(left, *r.left_px); sampler.add(right, *r.right_px); }
//   const vision::SkinFit fit = sampler.fit();
//   if (fit.status == vision::SkinFitStatus::ok) use(fit.skin);

#include <array>
#include <cstdint>
#include <string>

#include "vision/geometry.h"
#include "vision/image.h"
#include "vision/skin.h"

namespace lippmann::vision {

struct SkinFitParams {
  int radius_px = 40;  ///< the square window around the tip that is searched (half side, full-resolution px)
  int widen = 16;      ///< a pixel up to this many chroma levels outside the current box may be sampled
  int min_luma = 40, max_luma = 250;  ///< darker or clipped pixels have unreliable chroma: not sampled
  /// Where any skin box must lie. The neutral axis (Cb = Cr = 128: grey,
  /// white, black walls) stays outside because cr_min is above 128.
  SkinParams plausible{60, 140, 131, 195, 5, 300};
  double trim = 0.01;       ///< fraction of the samples ignored at each end of each chroma axis
  int pad = 4;              ///< levels added on each side of the trimmed range
  int min_width = 12;       ///< a fitted range narrower than this is widened about its centre
  int max_width = 64;       ///< a trimmed range wider than this means the sample is not one hand: no fit
  long min_samples = 2000;  ///< fewer sampled pixels (all frames, both cameras): no fit
  double max_fill = 0.5;    ///< a view whose sampled region fills more of the window is not sampled
};

enum class SkinFitStatus {
  ok,
  too_few_samples,  ///< not enough hand pixels were seen (hand never tracked, or too small)
  too_wide,         ///< the sampled chroma spreads wider than one hand's (a skin-coloured background touches it)
};
std::string to_string(SkinFitStatus s);

struct SkinFit {
  SkinFitStatus status = SkinFitStatus::too_few_samples;
  SkinParams skin;            ///< the fitted box (current median/area kept); the current box unless ok
  long samples = 0;           ///< pixels the fit used
  double inside_current = 0;  ///< fraction of them the current box already called skin
  std::string message;        ///< one line for the log and the status
};

/// Y, Cb, Cr of pixel (x, y) with the segmentation's own integer BT.601
/// formula (BGR) or the camera's values (YUYV: the pair's chroma). The pixel
/// must lie inside the image.
struct Ycbcr {
  int y = 0, cb = 0, cr = 0;
};
Ycbcr pixel_ycbcr(const ImageView& image, int x, int y);

class SkinSampler {
 public:
  explicit SkinSampler(SkinParams current, SkinFitParams params = {});

  /// Samples the hand around one tip: inside the window around tip_px, the
  /// pixels connected (4-neighbours) to the tip through pixels that the
  /// current box widened by `widen` calls skin, within the luma limits.
  /// Returns how many pixels it added (0 when the tip is off the image or on
  /// no such pixel). Connectedness keeps a skin-coloured background that does
  /// not touch the finger out of the sample; a region that fills more than
  /// max_fill of the window (a background that does touch it) is not added.
  int add(const ImageView& image, Vec2 tip_px);

  long samples() const { return samples_; }
  int views_rejected() const { return rejected_; }  ///< regions larger than a finger
  SkinFit fit() const;
  void clear();

 private:
  SkinParams current_, search_;
  SkinFitParams params_;
  std::array<std::uint32_t, 256> cb_{}, cr_{};
  long samples_ = 0, inside_ = 0;
  int accepted_ = 0, rejected_ = 0;
  // scratch for add()
  std::vector<std::uint8_t> state_;
  std::vector<int> stack_;
};

}  // namespace lippmann::vision

#pragma once
// The room behind the hand, learned: the cameras are fixed, so what does not
// move is background, and the hand is skin AND foreground. Two parts:
//  - OpenCV's Gaussian mixture subtractor (MOG2) at 1/scale resolution
//    decides about the room as a whole: when it is known (established: a few
//    quiet frames), and when most of it changed at once (the lights, a
//    knocked camera: learn again). While a hand is in view it learns nothing
//    (a hand held still for a minute is never absorbed), and the coarse
//    foreground is the difference to its background image.
//  - A full-resolution reference (a running average of the learned frames,
//    in the image's own layout) says whether one pixel is foreground: the
//    AND with skin is taken per pixel, so the fingertip's outline is the
//    camera's, not a 4 x 4 block's (a block-sized AND cut the tip and
//    doubled the 3D error on plain walls).
// Stateful, one per camera; no I/O, no threads.

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "vision/image.h"

namespace cv {
class Mat;
}

namespace lippmann::vision {

struct BackgroundParams {
  bool enabled = true;
  int scale = 4;              ///< the model's resolution: 1/scale of the image in each direction
  int history = 300;          ///< frames the mixture remembers (10 s at 30 fps)
  double var_threshold = 16;  ///< MOG2's squared Mahalanobis distance for "not background"
  /// While a hand is in view: a pixel differs from the background image by
  /// more than this (largest channel difference, 8-bit levels) = foreground.
  int frozen_threshold = 24;
  /// A pixel is foreground when a channel differs from the full-resolution
  /// reference by more than this (8-bit levels).
  int pixel_threshold = 16;
  /// The reference's running average weighs a learned frame 1 / 2^k, k
  /// growing from 0 (the first frame) to this (the slowest rate).
  int reference_rate_log2 = 5;
  /// More than this fraction of the frame foreground at once: a global change, relearn.
  double global_change_frac = 0.6;
  /// The model is established (its foreground means something) after this
  /// many consecutive quiet learned frames: frames in which at most
  /// quiet_frac of the model's pixels were foreground. Something moving
  /// (a hand waved in from the start) keeps it learning until the room is
  /// still; a still hand there from the start is learned as room and found
  /// again once it moves.
  int min_learned_frames = 5;
  double quiet_frac = 0.01;
  /// A room that never keeps still (someone walking about from the start)
  /// is taken as learned after this many frames anyway; 0: wait for quiet.
  int max_learning_frames = 60;
  /// Once established, the coarse model looks at every learn_every-th frame
  /// only: it learns from it (when it may) or checks it for a global change.
  /// A slow update is all a fixed camera needs; a global change is seen
  /// within learn_every frames. The hand is found on the full-resolution
  /// reference in every frame.
  int learn_every = 4;
  /// The camera's own photometry is expected to move (auto-exposure, auto
  /// white balance, mains flicker): every frame a global gain per channel
  /// and a gain per band of rows are estimated from the pixels known to be
  /// room (medians of ratios to the reference on a sparse grid, away from
  /// the last foreground) and the frame is compared, and learned, through
  /// them. false: the frame is compared as it is.
  bool photometry = true;
  /// A global gain outside [1 / range, range] of the learned room's is not
  /// the camera's exposure loop (a jumping AE stays within +-25 %, a smooth
  /// one within +-20 %): the room changed (the lights), learn again.
  double photometric_range = 1.6;
};

/// The camera's photometry of one frame relative to the reference: BGR:
/// value = reference * gain[k] * band; YUYV: Y = reference * gain[0] * band,
/// chroma - 128 = (reference - 128) * gain[0] * band + gain[k] (an offset,
/// levels).
struct Photometry {
  std::array<double, 3> gain{1, 1, 1};
  std::vector<float> band;  ///< per band_rows rows, a luma gain after the global one (empty: 1)
  int band_rows = 16;
  int samples = 0;  ///< grid points it was estimated from (0: not estimated)
};

class BackgroundModel {
 public:
  explicit BackgroundModel(BackgroundParams params = {});
  ~BackgroundModel();
  BackgroundModel(BackgroundModel&& other) noexcept;
  BackgroundModel& operator=(BackgroundModel&& other) noexcept;

  /// Classifies `image` (foreground()) and, when `learn`, learns from it.
  /// The first frame after a reset is all background (it starts the model).
  void apply(const ImageView& image, bool learn);

  /// The last frame's foreground at 1/scale (255 = foreground, 0 = background).
  /// Empty before the first frame.
  const Mask& foreground() const { return foreground_; }
  int scale() const { return params_.scale; }
  /// Clears the pixels of `mask` that do not differ from the reference:
  /// mask pixel (c, r) is image pixel (x0 + c * step, y0 + r * step). Leaves
  /// the mask as it is when there is no reference for this image, and leaves
  /// the pixels of the cells not yet settled: colour alone decides where the
  /// room is not known. A scale x scale cell is settled once it was learned
  /// on min_learned_frames consecutive frames in which it was still (not
  /// foreground to the coarse model) and matched the reference (at most a
  /// quarter of its bytes beyond pixel_threshold). A hand that moves from the
  /// first frame never lets the cells it passes over settle: the reference
  /// there is a blend of hand and wall, and comparing with it cut the hand
  /// apart (a tip 146 mm off).
  void keep_differing(const ImageView& image, int x0, int y0, int step, Mask& mask) const;

  /// The last frame's photometry relative to the reference (identity before
  /// there is one, or with photometry off).
  const Photometry& photometry() const { return photometry_; }

  /// Frames learned since the last reset.
  long learned_frames() const { return learned_; }
  /// Enough quiet frames learned for the foreground to mean something.
  bool established() const {
    return quiet_ >= params_.min_learned_frames ||
           (params_.max_learning_frames > 0 && learned_ >= params_.max_learning_frames);
  }
  /// How often a global change restarted the learning.
  long relearned() const { return relearned_; }
  /// Forget everything (the next frame starts the model).
  void reset();

 private:
  struct Impl;
  BackgroundParams params_;
  std::unique_ptr<Impl> impl_;
  Mask foreground_;
  // Full-resolution reference, the image's byte layout, 16x fixed point.
  std::vector<std::uint16_t> reference_;
  int ref_width_ = 0, ref_height_ = 0;
  std::size_t ref_row_bytes_ = 0;
  PixelFormat ref_format_ = PixelFormat::bgr8;
  long ref_frames_ = 0;
  // Per scale x scale cell (ceil(width / scale) columns): consecutive learned
  // frames in which it was still and matched the reference, saturating at 255.
  std::vector<std::uint8_t> settled_;
  int cell_cols_ = 0;
  std::vector<std::uint16_t> differing_;  // learn_reference's per-cell count, one cell row at a time
  void learn_reference(const ImageView& image, const cv::Mat& moving);
  /// Estimates photometry_ from `image` against the reference; false when the
  /// global gain is beyond photometric_range (not the camera: the room).
  bool estimate_photometry(const ImageView& image);
  /// The downscaled frame brought to the reference's photometry.
  void normalise_small(cv::Mat& small) const;
  /// Per channel (B G R, or Y Cb Cr) of a band of rows: 8-bit value v ->
  /// the reference's photometry, 16x fixed point: (base + v * scale) >> 16
  /// (v * 16 when the photometry is the identity).
  struct Normaliser {
    std::array<std::int64_t, 3> scale{16 << 16, 16 << 16, 16 << 16}, base{32768, 32768, 32768};
    int operator()(int k, int v) const { return int((base[std::size_t(k)] + v * scale[std::size_t(k)]) >> 16); }
  };
  const Normaliser& normaliser(int y) const {
    return identity_
               ? identity_normaliser_
               : normalisers_[std::size_t(std::clamp(y / photometry_.band_rows, 0, int(normalisers_.size()) - 1))];
  }
  Photometry photometry_;
  bool identity_ = true;
  Normaliser identity_normaliser_;
  std::vector<Normaliser> normalisers_;   // per band
  std::vector<std::uint32_t> histogram_;  // estimate_photometry's, reused
  struct Sample {
    int band;
    double v[3], r[3];
  };
  std::vector<Sample> samples_;
  std::vector<float> band_ratios_, band_raw_;  // estimate_photometry's, reused
  std::vector<std::uint8_t> near_;             // per grid point: near the last foreground
  long learned_ = 0, relearned_ = 0;
  int quiet_ = 0;    // consecutive quiet learned frames (counting stops once established)
  long looked_ = 0;  // frames since established
};

}  // namespace lippmann::vision

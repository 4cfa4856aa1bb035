#pragma once
// The room behind the hand, learned: the cameras are fixed, so what does not
// move is background, and the hand is skin AND foreground. OpenCV's Gaussian
// mixture subtractor (MOG2) learns each camera's background at 1/scale
// resolution while no hand is in view, slowly; while a hand is in view it
// learns nothing (a hand held still for a minute is never absorbed) and the
// foreground is the difference to the learned background image, which costs
// a few tens of microseconds instead of the mixture's update. A change of
// most of the frame at once (the lights, a knocked camera) starts the
// learning again. Stateful, one per camera; no I/O, no threads.

#include <cstdint>
#include <memory>

#include "vision/image.h"

namespace lippmann::vision {

struct BackgroundParams {
  bool enabled = true;
  int scale = 4;              ///< the model's resolution: 1/scale of the image in each direction
  int history = 300;          ///< frames the mixture remembers (10 s at 30 fps)
  double var_threshold = 16;  ///< MOG2's squared Mahalanobis distance for "not background"
  /// While a hand is in view: a pixel differs from the background image by
  /// more than this (largest channel difference, 8-bit levels) = foreground.
  int frozen_threshold = 24;
  /// More than this fraction of the frame foreground at once: a global change, relearn.
  double global_change_frac = 0.6;
  /// The foreground is used (skin AND foreground) only once this many
  /// frames were learned without a hand: before that the room is not known
  /// and colour alone decides, as without a model.
  int min_learned_frames = 5;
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
  /// Foreground at image pixel (x, y); true outside the mask (nothing known there).
  bool is_foreground(int x, int y) const;

  /// Frames learned since the last reset.
  long learned_frames() const { return learned_; }
  /// Enough frames learned for the foreground to mean something.
  bool established() const { return learned_ >= params_.min_learned_frames; }
  /// How often a global change restarted the learning.
  long relearned() const { return relearned_; }
  /// Forget everything (the next frame starts the model).
  void reset();

 private:
  struct Impl;
  BackgroundParams params_;
  std::unique_ptr<Impl> impl_;
  Mask foreground_;
  long learned_ = 0, relearned_ = 0;
};

}  // namespace lippmann::vision

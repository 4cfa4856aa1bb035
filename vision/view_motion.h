#pragma once
// One camera view's fingertip over time, in image pixels, so that a tip seen
// at one instant can be brought to another (docs/latency.md, "Skew"). Two
// USB webcams are never synchronised: their images of one pair are taken up
// to cameras.max_skew_ms apart, and at 300 mm/s the finger moves 6 mm in
// 20 ms, which the triangulation would turn into a larger error in depth.
// Each view's own track gives its image-plane motion; the tracker moves each
// view's candidates to the pair's common instant before it triangulates.
//
// The model is a polynomial fitted by least squares to the view's tip seen
// now and the ones before it: constant acceleration (a parabola through three
// tips, the default) or constant velocity (a line through two). Pure: the
// caller says when each tip was seen.

#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

#include "vision/geometry.h"

namespace lippmann::vision {

struct ViewMotionParams {
  enum class Model { off, velocity, acceleration };
  Model model = Model::acceleration;
  /// Tips fitted, the view's tip seen now among them; 0 (or fewer than the
  /// model needs): the model's fewest, 2 for velocity, 3 for acceleration.
  /// More tips are older motion: on a 25 mm circle at 313 mm/s a line
  /// through four tips (100 ms) points 36 degrees off the finger's way
  /// (docs/latency.md, "Skew").
  int history = 0;
  /// Tips older than this are not fitted: the finger's motion changes.
  double window_s = 0.2;
  /// A view whose last tip is older than this has no history (the hand was
  /// lost; a camera stalled).
  double max_gap_s = 0.12;
  /// A tip is never moved over more than this (a stale or wild estimate must
  /// not fling it).
  double max_shift_s = 0.06;
};

class ViewMotion {
 public:
  explicit ViewMotion(ViewMotionParams params = {});

  /// A tip seen at t_ns. A time at or before the last one (a driver
  /// restarted, a clock that stepped) starts the history afresh; so does a
  /// gap longer than max_gap_s.
  void observe(std::int64_t t_ns, Vec2 px);
  void forget() { samples_.clear(); }

  /// How far the tip moves in the image from `from_ns` (when it was seen) to
  /// `to_ns` (at most max_shift_s either way), by the fitted motion. Nothing
  /// when the view has no usable history (too few tips, too old, or the
  /// model is off): the tip is then used as it is.
  std::optional<Vec2> shift(std::int64_t from_ns, std::int64_t to_ns) const;
  /// The same for the view's tip seen now, at `from_ns`, not yet observed:
  /// it is fitted with the history as the newest sample, so the motion is
  /// the view's at that instant, not the history's (on a curve, a line
  /// through the last tips alone is the motion of 50 ms ago).
  std::optional<Vec2> shift(std::int64_t from_ns, Vec2 seen_px, std::int64_t to_ns) const;
  /// The fitted image velocity (px/s), when there is one.
  std::optional<Vec2> velocity_px_s() const;
  std::size_t samples() const { return samples_.size(); }

 private:
  /// The fitted polynomial's coefficients about t0: p(t) = c0 + c1 (t - t0) + c2 (t - t0)^2.
  struct Fit {
    std::int64_t t0_ns = 0;
    Vec2 c0, c1, c2;
  };
  std::optional<Fit> fit(std::int64_t at_ns) const;

  ViewMotionParams params_;
  std::deque<std::pair<std::int64_t, Vec2>> samples_;
};

}  // namespace lippmann::vision

#include "vision/tracker.h"

#include <algorithm>
#include <chrono>

namespace lippmann::vision {
namespace {

TrackStatus from_triangulation(TriangulationStatus s) {
  switch (s) {
    case TriangulationStatus::ok:
      return TrackStatus::ok;
    case TriangulationStatus::parallel_rays:
    case TriangulationStatus::behind_camera:
      return TrackStatus::no_intersection;
    case TriangulationStatus::epipolar_mismatch:
      return TrackStatus::epipolar_mismatch;
    case TriangulationStatus::outside_volume:
      return TrackStatus::outside_volume;
    case TriangulationStatus::invalid_input:
      return TrackStatus::invalid_input;
  }
  return TrackStatus::invalid_input;
}

}  // namespace

std::string to_string(TrackStatus s) {
  switch (s) {
    case TrackStatus::ok:
      return "ok";
    case TrackStatus::no_hand:
      return "no_hand";
    case TrackStatus::one_view:
      return "one_view";
    case TrackStatus::no_intersection:
      return "no_intersection";
    case TrackStatus::epipolar_mismatch:
      return "epipolar_mismatch";
    case TrackStatus::outside_volume:
      return "outside_volume";
    case TrackStatus::invalid_input:
      return "invalid_input";
    case TrackStatus::learning:
      return "learning";
    case TrackStatus::not_a_finger:
      return "not_a_finger";
  }
  return "invalid_input";
}

StereoTracker::StereoTracker(Rig rig, TrackerConfig config)
    : rig_(rig),
      pose_{camera_pose(rig, 0), camera_pose(rig, 1)},
      config_(config),
      volume_(config.volume.value_or(default_volume(rig))),
      background_{BackgroundModel(config.background), BackgroundModel(config.background)},
      motion_{ViewMotion(config.motion), ViewMotion(config.motion)} {
  // Only the candidates of the pairs tried need the sub-pixel tip (track_at).
  finder_[0].defer_subpixel(true);
  finder_[1].defer_subpixel(true);
  for (int c = 0; c < 2; ++c)
    window_[c] = config_.gate_volume ? volume_window(rig_, c, volume_) : PixelRect{0, 0, rig_.width_px, rig_.height_px};
}

void StereoTracker::reset() {
  last_[0].reset();
  last_[1].reset();
  motion_[0].forget();
  motion_[1].forget();
  // The stream restarts (a reopened camera may have moved): learn the room again.
  background_[0].reset();
  background_[1].reset();
  since_tip_ = 1 << 20;
  view_clear_[0] = view_clear_[1] = true;
}

bool StereoTracker::finger_width_plausible(const TipCandidate& a, const TipCandidate& b, Vec3 point_mm) const {
  if (!check_width_ || (config_.finger_width_min_mm <= 0 && config_.finger_width_max_mm <= 0)) return true;
  const TipCandidate* cand[2] = {&a, &b};
  for (int c = 0; c < 2; ++c) {
    if (!(cand[c]->width_px > 0)) continue;  // not measured
    const CameraPose& pose = pose_[c];
    const Vec3 d = pose.world_to_camera * (point_mm - pose.center_mm);  // camera frame: z is the depth
    const double f = 0.5 * (pose.intrinsics.fx_px + pose.intrinsics.fy_px);
    if (!(d.z > 0) || !(f > 0)) return false;
    const double width_mm = cand[c]->width_px * d.z / f;
    if (width_mm < config_.finger_width_min_mm) return false;
    if (config_.finger_width_max_mm > 0 && width_mm > config_.finger_width_max_mm) return false;
  }
  return true;
}

TrackStatus StereoTracker::learn_background(const ImageView& left, const ImageView& right) {
  for (const ImageView* v : {&left, &right})
    if (v->empty() || v->width != rig_.width_px || v->height != rig_.height_px) return TrackStatus::invalid_input;
  reset();
  const ImageView* views[2] = {&left, &right};
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < std::max(1, config_.background.min_learned_frames); ++k) background_[c].apply(*views[c], true);
  return TrackStatus::ok;
}

StereoResult StereoTracker::track(const ImageView& left, const ImageView& right) {
  return track_at(left, right, nullptr);
}

StereoResult StereoTracker::track(const ImageView& left, const ImageView& right, const PairTimes& times) {
  return track_at(left, right, &times);
}

StereoResult StereoTracker::track_at(const ImageView& left, const ImageView& right, const PairTimes* times) {
  const auto t0 = std::chrono::steady_clock::now();
  StereoResult out;
  if (times) {
    out.tip_time_ns = times->left_ns + (times->right_ns - times->left_ns) / 2;
    out.skew_ns = times->left_ns - times->right_ns;
  }
  const ImageView* views[2] = {&left, &right};
  bool sizes_ok = true;
  for (const ImageView* v : views)
    sizes_ok = sizes_ok && !v->empty() && v->width == rig_.width_px && v->height == rig_.height_px;
  if (!sizes_ok) {
    out.status = TrackStatus::invalid_input;
    reset();
    return out;
  }
  // The room is learned while no hand is in view: no tip for a while, and
  // in this view no skin that is foreground (the skin of the wall is room,
  // not hand, once the model knows it). Until the model is established it
  // learns every frame without a tip; after learn_anyway_frames without a tip
  // it learns what it sees (an object put down and left there).
  // A hand half seen (one view, rays that miss) is foreground and not learned.
  ViewResult res[2];
  for (int c = 0; c < 2; ++c) {
    const BackgroundModel* bg = nullptr;
    if (config_.background.enabled) {
      const bool learn =
          !background_[c].established() ||
          (!hold_background_ && since_tip_ > config_.learn_pause_frames &&
           (view_clear_[c] || (config_.learn_anyway_frames > 0 && since_tip_ > config_.learn_anyway_frames)));
      background_[c].apply(*views[c], learn);
      bg = &background_[c];
    }
    if (bg && !bg->established()) continue;
    res[c] = finder_[c].find(*views[c], config_.skin, config_.tip, last_[c], window_[c], bg);
  }
  if (config_.background.enabled && !(background_[0].established() && background_[1].established())) {
    out.status = TrackStatus::learning;
    last_[0].reset();
    last_[1].reset();
    view_clear_[0] = view_clear_[1] = true;
    out.track_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  out.left_roi = res[0].used_roi;
  out.right_roi = res[1].used_roi;
  const bool found0 = res[0].status == ViewStatus::found, found1 = res[1].status == ViewStatus::found;
  if (found0) out.left_px = res[0].tip;
  if (found1) out.right_px = res[1].tip;
  if (!found0 || !found1) {
    out.status = found0 || found1 ? TrackStatus::one_view : TrackStatus::no_hand;
  } else {
    // The chosen pair first, then the other candidate pairs by combined score.
    struct Pair {
      std::size_t i, j;
      double score;
    };
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i < res[0].candidates.size(); ++i)
      for (std::size_t j = 0; j < res[1].candidates.size(); ++j)
        pairs.push_back({i, j, res[0].candidates[i].score + res[1].candidates[j].score});
    std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.score > b.score; });
    // A tip is a pair of candidates whose rays meet inside the volume: the
    // first such pair in score order wins. Without one, the best pair's
    // reason is reported (outside_volume when some pair met, but outside).
    // A pair inside the volume whose finger widths do not fit its depth is
    // not a fingertip (not_a_finger when no pair is).
    bool first = true, met_outside = false, not_finger = false;
    // Skew: each view's candidates are brought to the pair's middle instant
    // by that view's own image motion; without a history, as they are. The
    // earlier view is extrapolated half the skew forward, the later one
    // interpolated half back (between its tip seen now and the one before):
    // one view's lateral error is a disparity error, magnified into depth,
    // and each millisecond the tip's instant moves back the estimator must
    // predict further (docs/latency.md, "Skew").
    Vec2 shift[2];
    for (int c = 0; c < 2 && times; ++c) {
      const std::int64_t seen = c == 0 ? times->left_ns : times->right_ns;
      if (const auto d = motion_[c].shift(seen, res[c].tip, out.tip_time_ns)) {
        shift[c] = *d;
        out.compensated[std::size_t(c)] = true;
        out.shift_px[std::size_t(c)] = *d;
      }
    }
    for (const Pair& p : pairs) {
      // Each view's finder refined its chosen candidate; the others are
      // refined when a pair first needs them (FingertipFinder::defer_subpixel).
      finder_[0].refine(left, config_.skin, config_.tip, res[0], p.i);
      finder_[1].refine(right, config_.skin, config_.tip, res[1], p.j);
      const Vec2 a = res[0].candidates[p.i].px, b = res[1].candidates[p.j].px;
      Triangulation t = triangulate(rig_, a + shift[0], b + shift[1], config_.limits);
      if (t.status == TriangulationStatus::ok && config_.gate_volume && !in_volume(rig_, volume_, *t.point_mm)) {
        t.status = TriangulationStatus::outside_volume;
        t.point_mm.reset();
        met_outside = true;
      }
      const bool met = t.status == TriangulationStatus::ok;
      const bool finger = met && finger_width_plausible(res[0].candidates[p.i], res[1].candidates[p.j], *t.point_mm);
      not_finger = not_finger || (met && !finger);
      if (first || finger) {
        out.triangulation = t.status;
        out.status = finger ? TrackStatus::ok : met ? TrackStatus::not_a_finger : from_triangulation(t.status);
        out.epipolar_error_px = t.epipolar_error_px;
        out.left_px = a;
        out.right_px = b;
        out.tip_mm = t.point_mm;
      }
      first = false;
      if (finger) break;
    }
    if (out.status != TrackStatus::ok && not_finger) out.status = TrackStatus::not_a_finger;
    if (out.status != TrackStatus::ok && met_outside) out.status = TrackStatus::outside_volume;
    if (out.status != TrackStatus::ok) out.tip_mm.reset();
  }
  out.left_candidates = res[0].candidates;
  out.right_candidates = res[1].candidates;
  since_tip_ = out.status == TrackStatus::ok ? 0 : std::min(since_tip_ + 1, 1 << 20);
  for (int c = 0; c < 2; ++c) view_clear_[c] = res[c].status == ViewStatus::no_hand;
  // The ROI follows the tips that were found, even in one view only; so does
  // each view's motion (the tips as seen, at the instants they were seen).
  for (int c = 0; c < 2; ++c) {
    const std::optional<Vec2>& tip = c == 0 ? out.left_px : out.right_px;
    if (res[c].status == ViewStatus::found) {
      last_[c] = tip;
      if (times && tip) motion_[c].observe(c == 0 ? times->left_ns : times->right_ns, *tip);
    } else {
      last_[c].reset();
    }
  }
  out.track_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace lippmann::vision

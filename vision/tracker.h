#pragma once
// The stereo fingertip tracker: two camera images in, one result out (status,
// the tip in both images, its 3D position in the rig frame, the candidates,
// timing). It keeps only what the region-of-interest search needs (the last
// tips); call reset() when the stream restarts.
//
//   vision::StereoTracker tracker(rig, config);
//   for (each frame) {
//     const vision::StereoResult r = tracker.track(left_view, right_view);
//     if (r.status == vision::TrackStatus::ok) use(*r.tip_mm);
//   }

#include <optional>
#include <string>
#include <vector>

#include "vision/fingertip.h"
#include "vision/image.h"
#include "vision/rig.h"
#include "vision/skin.h"
#include "vision/triangulate.h"

namespace lippmann::vision {

struct TrackerConfig {
  SkinParams skin;
  FingertipParams tip;
  TriangulationLimits limits;
};

enum class TrackStatus {
  ok,
  no_hand,            ///< no fingertip in either image
  one_view,           ///< a fingertip in one image only
  no_intersection,    ///< the rays do not meet in front of both cameras (parallel or behind)
  epipolar_mismatch,  ///< no pair of candidates is consistent with the rig's epipolar geometry
  outside_volume,     ///< they meet outside the working volume
  invalid_input,      ///< images of the wrong size or format for the rig
};
std::string to_string(TrackStatus s);

struct StereoResult {
  TrackStatus status = TrackStatus::no_hand;
  TriangulationStatus triangulation = TriangulationStatus::invalid_input;  ///< of the pair reported
  std::optional<Vec2> left_px, right_px;  ///< the tips used (image col, row)
  std::optional<Vec3> tip_mm;             ///< rig frame; only when status == ok
  double epipolar_error_px = 0;
  std::vector<TipCandidate> left_candidates, right_candidates;
  bool left_roi = false, right_roi = false;  ///< answered from the region of interest
  double track_us = 0;                       ///< both images plus triangulation
};

class StereoTracker {
 public:
  StereoTracker(Rig rig, TrackerConfig config);

  /// One stereo pair. Images must have the rig's size (else invalid_input).
  /// When the chosen tips do not triangulate, the other candidate pairs are
  /// tried, best combined score first, and the first consistent pair wins.
  StereoResult track(const ImageView& left, const ImageView& right);

  /// Forget the last tips (next frame searches the full frames).
  void reset();

  const Rig& rig() const { return rig_; }
  const TrackerConfig& config() const { return config_; }

 private:
  Rig rig_;
  TrackerConfig config_;
  FingertipFinder finder_[2];
  std::optional<Vec2> last_[2];
};

}  // namespace lippmann::vision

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

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "vision/background.h"
#include "vision/fingertip.h"
#include "vision/image.h"
#include "vision/rig.h"
#include "vision/skin.h"
#include "vision/triangulate.h"
#include "vision/view_motion.h"
#include "vision/volume.h"

namespace lippmann::vision {

struct TrackerConfig {
  SkinParams skin;
  FingertipParams tip;
  TriangulationLimits limits;
  /// Where a tip is accepted (rig frame); nothing: default_volume(rig).
  std::optional<InteractionVolume> volume;
  bool gate_volume = true;  ///< false: any triangulated tip (the tracker before the volume)
  BackgroundParams background;
  /// After a tip in the volume, the background learns nothing for this many
  /// frames (a hand lost for a moment is still there).
  int learn_pause_frames = 15;
  /// With no tip for this many frames the background learns whatever it sees
  /// (a skin-coloured object put down and left there becomes room); 0: never.
  int learn_anyway_frames = 300;
  /// Shape plausibility: a candidate pair is a fingertip only when both
  /// views' finger widths (TipCandidate::width_px at the triangulated depth)
  /// lie in this range. Anatomy, not our synthetic hand: an adult index
  /// finger is 14-20 mm across its last joint, a child's of six about 11,
  /// a gloved one up to about 25. A knuckle or the edge of a fist (5-9 cm)
  /// is refused. A candidate whose width could not be measured (a contour
  /// of fewer than 8 points) passes. min 0 and max 0: no check.
  double finger_width_min_mm = 8;
  double finger_width_max_mm = 32;
  /// How each view's tip is brought to the pair's common instant (timed
  /// track() only): view_motion.h.
  ViewMotionParams motion;
};

enum class TrackStatus {
  ok,
  no_hand,            ///< no fingertip in either image
  one_view,           ///< a fingertip in one image only
  no_intersection,    ///< the rays do not meet in front of both cameras (parallel or behind)
  epipolar_mismatch,  ///< no pair of candidates is consistent with the rig's epipolar geometry
  outside_volume,     ///< they meet outside the working volume
  invalid_input,      ///< images of the wrong size or format for the rig
  /// The background model is learning the room (the first frames after a
  /// start, a reset or a global change: BackgroundParams::min_learned_frames):
  /// colour alone cannot tell the hand from a skin-coloured wall, so no tip.
  learning,
  /// Candidate pairs met inside the volume, but none has a finger's width
  /// at that depth (TrackerConfig::finger_width_min_mm): a knuckle, a fist,
  /// a fragment of a hand the colour of the wall.
  not_a_finger,
};
std::string to_string(TrackStatus s);

/// When each view's image was taken (the midpoints of their exposures,
/// CLOCK_MONOTONIC ns). Two webcams are never synchronised: the tracker
/// brings each view's tip to one instant before it triangulates.
struct PairTimes {
  std::int64_t left_ns = 0, right_ns = 0;
};

struct StereoResult {
  TrackStatus status = TrackStatus::no_hand;
  TriangulationStatus triangulation = TriangulationStatus::invalid_input;  ///< of the pair reported
  std::optional<Vec2> left_px, right_px;                                   ///< the tips used (image col, row)
  std::optional<Vec3> tip_mm;                                              ///< rig frame; only when status == ok
  double epipolar_error_px = 0;
  /// Each view's candidates; those of the pairs tried are refined (sub-pixel),
  /// the others keep their apex's contour point (TipCandidate::refined).
  std::vector<TipCandidate> left_candidates, right_candidates;
  bool left_roi = false, right_roi = false;  ///< answered from the region of interest
  double track_us = 0;                       ///< both images plus triangulation
  /// The instant the tip is for (CLOCK_MONOTONIC ns; 0 when untimed): the
  /// middle of the two views' instants. Each view's candidates were moved to
  /// it by that view's own motion (shift_px, compensated) or, without a history, used
  /// as they are (compensated false: the pair is triangulated as if taken
  /// together).
  std::int64_t tip_time_ns = 0;
  std::int64_t skew_ns = 0;  ///< left image minus right image
  std::array<bool, 2> compensated{false, false};
  std::array<Vec2, 2> shift_px{};
};

class StereoTracker {
 public:
  StereoTracker(Rig rig, TrackerConfig config);

  /// One stereo pair. Images must have the rig's size (else invalid_input).
  /// When the chosen tips do not triangulate, the other candidate pairs are
  /// tried, best combined score first, and the first consistent pair wins.
  StereoResult track(const ImageView& left, const ImageView& right);
  /// The same for images taken at `times`: the tip is where it was at
  /// StereoResult::tip_time_ns (docs/latency.md, "Skew").
  StereoResult track(const ImageView& left, const ImageView& right, const PairTimes& times);

  /// Forget the last tips (next frame searches the full frames) and the room.
  void reset();

  /// Another skin colour box (a calibration renewed it): the learned room
  /// stays; the last tips are forgotten (they were found with the old box).
  void set_skin(const SkinParams& skin) {
    config_.skin = skin;
    last_[0].reset();
    last_[1].reset();
  }

  /// While held the room is not learned at all (a calibration: the user's
  /// hand is at the markers, still, and perhaps not yet skin to the old box).
  void hold_background(bool hold) { hold_background_ = hold; }
  bool background_held() const { return hold_background_; }

  /// Off: no finger-width check (TrackerConfig::finger_width_min_mm). For
  /// the calibration's first hold, which learns the hand's colour: with the
  /// wrong box the mask is a fragment of the hand, whose width says nothing,
  /// and the procedure's own still hold on the marker is the check.
  void check_finger_width(bool on) { check_width_ = on; }

  /// Learns a pair known to show no hand as the room (`lippmann track
  /// --background`): the models are established at once, the next pair is
  /// tracked against it. invalid_input when the pair does not fit the rig.
  TrackStatus learn_background(const ImageView& left, const ImageView& right);

  const Rig& rig() const { return rig_; }
  const TrackerConfig& config() const { return config_; }
  const InteractionVolume& volume() const { return volume_; }
  /// Each camera's background model (for status and tests).
  const BackgroundModel& background(int camera) const { return background_[camera]; }

 private:
  Rig rig_;
  CameraPose pose_[2];
  TrackerConfig config_;
  InteractionVolume volume_;
  PixelRect window_[2];
  FingertipFinder finder_[2];
  BackgroundModel background_[2];
  std::optional<Vec2> last_[2];
  ViewMotion motion_[2];
  int since_tip_ = 1 << 20;  // frames since the last tip in the volume
  bool view_clear_[2] = {true, true};
  bool hold_background_ = false;  // the last frame's view found no skin (foreground) component
  bool check_width_ = true;
  bool finger_width_plausible(const TipCandidate& a, const TipCandidate& b, Vec3 point_mm) const;
  StereoResult track_at(const ImageView& left, const ImageView& right, const PairTimes* times);
};

}  // namespace lippmann::vision

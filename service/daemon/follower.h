#pragma once
// Following the fingertip, pure: a raw fingertip (rig frame) or none per
// stereo pair in, where the interactive layer should be out. The tip is
// mapped to the display frame by the calibration, estimated over time
// (vision/tip_estimator.h) and predicted to the photon time of the frame
// the layer's move will be seen in, kept inside the interaction volume,
// clamped over the array and into the real-field depth range; with no hand
// the layer holds where it is for idle_hold_s, then goes home. A tip outside
// the display-frame volume, or inside it for fewer than enter_frames
// consecutive pairs, moves nothing: a stray detection in a cluttered room
// never makes the image jump.

#include <cstdint>
#include <memory>
#include <optional>

#include "calibration/rig_to_display.h"
#include "service/daemon/config.h"
#include "vision/geometry.h"
#include "vision/tip_estimator.h"

namespace lippmann::daemon {

class Follower {
 public:
  explicit Follower(const FollowConfig& config);

  /// A new scene: its interactive layer's home and the array's half size.
  void set_scene(vision::Vec3 home_mm, double half_width_mm, double half_height_mm);
  void set_config(const FollowConfig& config);

  /// What happened to a pair's tip.
  enum class Verdict { none, followed, entering, outside_volume };
  struct Step {
    std::optional<vision::Vec3> tip_display_mm;  ///< the estimated tip at its own instant, display frame
    std::optional<vision::Vec3> predicted_mm;    ///< the tip predicted to the photon time, in the volume
    std::optional<vision::Vec3> target_mm;       ///< move the layer here; nothing: leave it
    Verdict verdict = Verdict::none;
  };
  /// One pair's fingertip (nothing: no hand) for the instant tip_ns, seen at
  /// now_ns; the frame the layer's move goes into will be seen at photon_ns.
  Step feed(std::optional<vision::Vec3> tip_rig_mm, const calibration::RigToDisplay& to_display, std::int64_t tip_ns,
            std::int64_t photon_ns, std::int64_t now_ns);
  /// The layer's target for a frame seen at photon_ns from the tips so far
  /// (a frame presented later than planned); nothing without a hand.
  std::optional<vision::Vec3> retarget(std::int64_t photon_ns) const;
  /// No pairs arrive (no cameras): home once the hold has passed, else nothing.
  std::optional<vision::Vec3> idle(std::int64_t now_ns) const;
  /// Forget the filter's history and count the hand as seen at now_ns (after a
  /// calibration, a reopened source): the layer holds rather than jumps home.
  void restart(std::int64_t now_ns);
  /// Forget the estimate's history only (the tracker changed).
  void reset_filter() { estimator_->reset(); }

  bool hand() const { return hand_; }
  vision::Vec3 home_mm() const { return home_mm_; }
  /// The volume in force (display frame): the configured one or the default.
  std::pair<vision::Vec3, vision::Vec3> volume_mm() const;

 private:
  FollowConfig config_;
  /// Where the layer goes for a predicted tip: over the array, in the depth range.
  vision::Vec3 target_for(vision::Vec3 predicted_mm) const;
  /// A point kept inside the interaction volume.
  vision::Vec3 in_volume(vision::Vec3 p) const;

  std::unique_ptr<vision::TipEstimator> estimator_;
  vision::Vec3 home_mm_;
  double half_w_mm_ = 0, half_h_mm_ = 0;
  std::int64_t last_hand_ns_ = 0;
  bool hand_ = false;
  int inside_run_ = 0;  // consecutive pairs with the tip inside the volume
};

}  // namespace lippmann::daemon

#pragma once
// One guided calibration, from the button press to its outcome, pure: it owns
// the procedure (procedure.h), the marker the display shows (a frame it
// renders itself) and the skin sampling of the first hold. The daemon feeds
// it each pair's tracking result and images; it says when the marker moved,
// when the hand's colour was learned, and when it finished or was refused.
// Saving the result is the caller's (a file is I/O).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "calibration/procedure.h"
#include "common/image.h"
#include "common/parallel.h"
#include "render/cpu_renderer.h"
#include "render/display.h"
#include "vision/skin_fit.h"
#include "vision/tracker.h"

namespace lippmann::calibration {

/// The calibration marker, a ring with a cross drawn by code, at `at_mm` on
/// `display` (transparent elsewhere): the scene the session shows.
render::Scene marker_scene(const render::DisplayParams& display, vision::Vec3 at_mm);

class CalibrationSession {
 public:
  /// `tracking_skin` is the box the tracker uses now: the skin sampler grows
  /// its regions from it.
  CalibrationSession(const ProcedureConfig& config, const render::DisplayParams& display, common::ParallelFor parallel,
                     const vision::SkinParams& tracking_skin, std::int64_t now_ns);

  enum class Event {
    none,          ///< nothing changed
    marker_moved,  ///< the next marker is shown (frame() changed)
    skin_fitted,   ///< the first hold ended: track with renewed_skin() from now on (when set)
    finished,      ///< accepted: fit() holds the transform
    refused,       ///< timed out or the fit was refused; message() says why
  };

  /// One pair: the tracker's result on it and its two views (sampled during
  /// the first hold), seen at now_ns.
  Event feed(const vision::StereoResult& result, const common::ImageView& left, const common::ImageView& right,
             std::int64_t now_ns);

  /// The frame to show while calibrating (the marker).
  const render::ImageRGBA8& frame() const { return marker_->frame(); }
  vision::Vec3 marker_mm() const { return procedure_.target_mm(); }
  /// What the user is asked to do now, or the outcome.
  const std::string& message() const { return message_; }

  bool sampling_skin() const { return procedure_.sampling_skin(); }
  /// Hand pixels gathered so far in the first hold (0 outside it).
  long skin_samples() const { return sampler_ ? sampler_->samples() : 0; }
  /// The first hold's fit, once it ended.
  const std::optional<vision::SkinFit>& skin_fit() const { return skin_fit_; }
  /// The renewed box, when the fit succeeded: it is tried for the touches.
  std::optional<vision::SkinParams> renewed_skin() const;
  /// ", skin model renewed", ", skin model kept (STATUS)" or "" (no hold).
  std::string skin_note() const;

  /// After `finished`: the accepted fit and how many touches it used.
  const FitResult& fit() const { return fit_; }
  int points() const { return int(procedure_.touches_rig_mm().size()); }

 private:
  CalibrationProcedure procedure_;
  std::unique_ptr<render::CpuRenderer> marker_;
  std::unique_ptr<vision::SkinSampler> sampler_;  // during the first hold
  std::optional<vision::SkinFit> skin_fit_;
  FitResult fit_;
  std::string message_;
};

}  // namespace lippmann::calibration

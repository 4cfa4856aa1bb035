#pragma once
// The recalibrate command's life (docs/daemon.md, "Calibration"): the
// calibration in force (loaded at start from STATE_DIR/calibration.toml),
// and while one runs the CalibrationSession (calibration/session.h: pure)
// fed each pair, its typed events acted on, its outcome saved (an accepted
// fit) or dropped (refused, aborted). The tracker follows the skin box in
// force: a renewed one while it is tried, the calibration's, or the rig
// file's.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "calibration/procedure.h"
#include "calibration/session.h"
#include "common/parallel.h"
#include "formats/calibration_file.h"
#include "render/display.h"
#include "service/daemon/tracking_pipeline.h"
#include "vision/geometry.h"

namespace lippmann::daemon {

/// What the calibration tells the rest of the daemon, on the loop thread.
struct CalibrationEvents {
  /// The display shows a marker at this point (display frame), or none any more.
  std::function<void(std::optional<vision::Vec3> marker_mm)> marker_shown;
  /// The tracker's skin box changed mid-calibration: the filter's history is stale.
  std::function<void()> skin_renewed;
  /// The calibration ended (saved, refused or aborted).
  std::function<void()> ended;
};

class CalibrationController {
 public:
  CalibrationController(TrackingPipeline& tracking, CalibrationEvents events);
  ~CalibrationController();
  CalibrationController(const CalibrationController&) = delete;
  CalibrationController& operator=(const CalibrationController&) = delete;

  /// Reads STATE_DIR/calibration.toml (a bad or missing one: the default,
  /// with the warning kept for status). Never throws.
  void load(const std::filesystem::path& state_dir);
  const formats::Calibration& calibration() const { return calibration_; }

  /// The skin box in force: a renewed box being tried, else the saved
  /// calibration's, else the rig file's (or the default).
  vision::SkinParams active_skin() const;

  bool active() const { return session_ != nullptr; }
  /// Opens a session over `display`: the marker is shown, the room is not
  /// learned meanwhile, the hand's colour is sampled at the first hold.
  void start(const calibration::ProcedureConfig& config, const render::DisplayParams& display,
             common::ParallelFor parallel, std::int64_t now_ns);
  /// One pair's tracking result and views, seen at now_ns.
  void feed(const vision::StereoResult& result, const common::ImageView& left, const common::ImageView& right,
            std::int64_t now_ns);
  /// Ends the session without a result (no cameras, a camera went away).
  void abort(const std::string& why);
  /// The frame to show while calibrating (the marker); valid while active().
  const render::ImageRGBA8& frame() const { return session_->frame(); }

  /// {"calibration": ..., "skin": ...} for the status document.
  nlohmann::json report() const;

 private:
  void on_event(calibration::CalibrationSession::Event event);
  void finish();
  void end(const std::string& message, bool ok);

  TrackingPipeline& tracking_;
  CalibrationEvents events_;
  std::filesystem::path file_;  // STATE_DIR/calibration.toml
  formats::Calibration calibration_;
  std::string warning_, message_;
  std::unique_ptr<calibration::CalibrationSession> session_;
};

}  // namespace lippmann::daemon

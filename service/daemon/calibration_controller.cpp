#include "service/daemon/calibration_controller.h"

#include "common/clock.h"
#include "service/daemon/log.h"
#include "service/daemon/status_json.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;
using nlohmann::json;
using Event = calibration::CalibrationSession::Event;

CalibrationController::CalibrationController(TrackingPipeline& tracking, CalibrationEvents events)
    : tracking_(tracking), events_(std::move(events)) {}

CalibrationController::~CalibrationController() = default;

void CalibrationController::load(const fs::path& state_dir) {
  file_ = formats::calibration_path(state_dir);
  calibration_ = formats::load_calibration_or_default(file_, warning_);
  if (!warning_.empty())
    log_warning(warning_);
  else
    log_info("calibration loaded from " + calibration_.source);
}

vision::SkinParams CalibrationController::active_skin() const {
  // During a calibration a renewed box is tried before it is kept.
  if (session_)
    if (const auto renewed = session_->renewed_skin()) return *renewed;
  return formats::skin_with_calibration(tracking_.configured().skin, calibration_);
}

void CalibrationController::start(const calibration::ProcedureConfig& config, const render::DisplayParams& display,
                                  common::ParallelFor parallel, std::int64_t now_ns) {
  session_ = std::make_unique<calibration::CalibrationSession>(config, display, std::move(parallel),
                                                               tracking_.tracker().config().skin, now_ns);
  vision::StereoTracker& t = tracking_.tracker();
  t.hold_background(true);  // the hand is at the markers: the room is not learned meanwhile
  // Learning the hand's colour: the old box may see a fragment of the hand only.
  t.check_finger_width(!session_->sampling_skin());
  if (events_.marker_shown) events_.marker_shown(session_->marker_mm());
  message_ = session_->message();
  log_info(message_);
}

void CalibrationController::feed(const vision::StereoResult& result, const common::ImageView& left,
                                 const common::ImageView& right, std::int64_t now_ns) {
  if (session_) on_event(session_->feed(result, left, right, now_ns));
}

void CalibrationController::on_event(Event event) {
  switch (event) {
    case Event::none:
      return;
    case Event::marker_moved:
      if (events_.marker_shown) events_.marker_shown(session_->marker_mm());
      message_ = session_->message();
      log_info(message_);
      return;
    case Event::skin_fitted: {
      const vision::SkinFit& fit = *session_->skin_fit();
      tracking_.tracker().check_finger_width(true);
      if (session_->renewed_skin()) {
        // The remaining touches are measured with the renewed model (the
        // tracker keeps the room it learned: the hand is on the marker now).
        tracking_.set_skin(active_skin());
        if (events_.skin_renewed) events_.skin_renewed();
        log_info(fit.message);
      } else {
        log_warning("skin model not renewed (" + vision::to_string(fit.status) + "): " + fit.message);
      }
      message_ = session_->message();
      log_info(message_);
      return;
    }
    case Event::refused:
      end(session_->message(), false);
      return;
    case Event::finished:
      finish();
      return;
  }
}

void CalibrationController::finish() {
  const calibration::FitResult& fit = session_->fit();
  formats::Calibration c;
  c.transform = fit.transform;
  c.rms_mm = fit.rms_mm;
  c.points = session_->points();
  c.fitted_at = common::utc_now_iso8601();
  // The skin box: the renewed one, or (not renewed) the one in force before.
  if (const auto renewed = session_->renewed_skin()) {
    c.skin = *renewed;
    c.skin_samples = session_->skin_fit()->samples;
  } else {
    c.skin = calibration_.skin;
    c.skin_samples = calibration_.skin_samples;
  }
  c.source = file_.string();
  calibration_ = c;
  std::string saved = "saved to " + file_.string();
  try {
    formats::save_calibration(file_, c);
  } catch (const std::exception& e) {
    saved = std::string("NOT saved (in use until restart): ") + e.what();
    log_error(saved);
  }
  end(session_->message() + ", " + saved, true);
}

void CalibrationController::abort(const std::string& why) {
  if (session_) end(why, false);
}

void CalibrationController::end(const std::string& message, bool ok) {
  message_ = message;
  if (ok)
    log_info(message);
  else
    log_error(message);
  session_.reset();
  vision::StereoTracker& t = tracking_.tracker();
  t.hold_background(false);
  t.check_finger_width(true);
  if (events_.marker_shown) events_.marker_shown(std::nullopt);
  // Kept: calibration_ holds the renewed box. Refused: back to the old one.
  tracking_.set_skin(active_skin());
  if (events_.ended) events_.ended();
}

namespace {

/// The box in force and where it came from: a calibration's first hold
/// (being tried), the saved calibration, the rig file, or the default.
json skin_report(const vision::SkinParams& k, const formats::Calibration& c, bool rig_file,
                 const calibration::CalibrationSession* session) {
  const bool trying = session && session->renewed_skin();
  json j = {{"cb", {k.cb_min, k.cb_max}},
            {"cr", {k.cr_min, k.cr_max}},
            {"source", trying     ? "calibrating"
                       : c.skin   ? "calibration"
                       : rig_file ? "rig file"
                                  : "default"},
            {"samples", trying   ? session->skin_fit()->samples
                        : c.skin ? c.skin_samples
                                 : 0}};
  if (session && session->sampling_skin()) j["sampling"] = session->skin_samples();
  if (session && session->skin_fit())
    j["last_fit"] = {{"status", vision::to_string(session->skin_fit()->status)},
                     {"message", session->skin_fit()->message}};
  return j;
}

}  // namespace

json CalibrationController::report() const {
  const formats::Calibration& c = calibration_;
  return {{"calibration",
           {{"source", c.source},
            {"rms_mm", c.rms_mm},
            {"points", c.points},
            {"fitted_at", c.fitted_at},
            {"warning", warning_},
            {"message", message_},
            {"rotation", c.transform.rotation.m},
            {"translation_mm", vec_json(c.transform.translation_mm)},
            {"marker_mm", session_ ? vec_json(session_->marker_mm()) : json(nullptr)}}},
          {"skin", skin_report(tracking_.tracker().config().skin, c, tracking_.from_rig_file(), session_.get())}};
}

}  // namespace lippmann::daemon

// The recalibrate command's life in the daemon: a CalibrationSession is
// opened, fed each pair (daemon.cpp), and its outcome saved (an accepted fit)
// or dropped (refused, aborted); the tracker follows the skin box in force.

#include <ctime>

#include "calibration/session.h"
#include "drivers/gpio_buttons.h"
#include "service/daemon/daemon.h"
#include "service/daemon/log.h"
#include "service/thread_pool.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;

namespace {

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);  // 0: did not fit
  return {buf, n};
}

}  // namespace

void Daemon::start_calibration() {
  session_ = std::make_unique<calibration::CalibrationSession>(config_.calibration, scenes_.scene().display,
                                                               pool_->parallel_for(), tracker_->config().skin,
                                                               drivers::monotonic_now_ns());
  tracker_->hold_background(true);  // the hand is at the markers: the room is not learned meanwhile
  // Learning the hand's colour: the old box may see a fragment of the hand only.
  tracker_->check_finger_width(!session_->sampling_skin());
  cameras_->marker_shown(session_->marker_mm());
  calibration_message_ = session_->message();
  log_info(calibration_message_);
}

void Daemon::on_calibration_event(int event) {
  using Event = calibration::CalibrationSession::Event;
  switch (Event(event)) {
    case Event::none:
      return;
    case Event::marker_moved:
      cameras_->marker_shown(session_->marker_mm());
      calibration_message_ = session_->message();
      log_info(calibration_message_);
      return;
    case Event::skin_fitted: {
      const vision::SkinFit& fit = *session_->skin_fit();
      tracker_->check_finger_width(true);
      if (session_->renewed_skin()) {
        // The remaining touches are measured with the renewed model (the
        // tracker keeps the room it learned: the hand is on the marker now).
        tracker_->set_skin(active_skin());
        follower_.reset_filter();
        log_info(fit.message);
      } else {
        log_warning("skin model not renewed (" + vision::to_string(fit.status) + "): " + fit.message);
      }
      calibration_message_ = session_->message();
      log_info(calibration_message_);
      return;
    }
    case Event::refused:
      end_calibration(session_->message(), false);
      return;
    case Event::finished:
      break;
  }
  const calibration::FitResult& fit = session_->fit();
  formats::Calibration c;
  c.transform = fit.transform;
  c.rms_mm = fit.rms_mm;
  c.points = session_->points();
  c.fitted_at = utc_now();
  // The skin box: the renewed one, or (not renewed) the one in force before.
  if (const auto renewed = session_->renewed_skin()) {
    c.skin = *renewed;
    c.skin_samples = session_->skin_fit()->samples;
  } else {
    c.skin = calibration_.skin;
    c.skin_samples = calibration_.skin_samples;
  }
  const fs::path file = formats::calibration_path(config_.state_dir);
  c.source = file.string();
  calibration_ = c;
  std::string saved = "saved to " + file.string();
  try {
    formats::save_calibration(file, c);
  } catch (const std::exception& e) {
    saved = std::string("NOT saved (in use until restart): ") + e.what();
    log_error(saved);
  }
  end_calibration(session_->message() + ", " + saved, true);
}

void Daemon::end_calibration(const std::string& message, bool ok) {
  calibration_message_ = message;
  if (ok)
    log_info(message);
  else
    log_error(message);
  session_.reset();
  tracker_->hold_background(false);
  tracker_->check_finger_width(true);
  cameras_->marker_shown(std::nullopt);
  // Kept: calibration_ holds the renewed box. Refused: back to the old one.
  tracker_->set_skin(active_skin());
  follower_.restart(drivers::monotonic_now_ns());
}

}  // namespace lippmann::daemon

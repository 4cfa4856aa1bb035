#include "service/daemon/camera_pair_source.h"

#include <cmath>

#include "drivers/v4l2_camera.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

CameraPairSource::CameraPairSource(const CameraConfig& c)
    : config_(c), pairer_(std::int64_t(std::llround(c.max_skew_ms * 1e6))) {
  if (c.kind == CameraConfig::Kind::libcamera) {
    manager_ = std::make_unique<drivers::LibcameraManager>();
    drivers::LibcameraConfig lc;
    lc.width = c.width_px;
    lc.height = c.height_px;
    lc.camera = c.left;
    left_ = std::make_unique<drivers::LibcameraCamera>(*manager_, lc);
    lc.camera = c.right;
    right_ = std::make_unique<drivers::LibcameraCamera>(*manager_, lc);
    return;
  }
  drivers::V4l2Config vc;
  vc.width = c.width_px;
  vc.height = c.height_px;
  vc.fps = c.fps;
  vc.auto_white_balance = c.auto_white_balance;
  vc.device = c.left;
  left_ = std::make_unique<drivers::V4l2Camera>(vc);
  vc.device = c.right;
  right_ = std::make_unique<drivers::V4l2Camera>(vc);
}

CameraPairSource::~CameraPairSource() {
  // The cameras go before the libcamera manager they were made from.
  left_.reset();
  right_.reset();
}

std::string CameraPairSource::describe() const {
  return to_string(config_.kind) + " " + config_.left + " + " + config_.right;
}

std::vector<int> CameraPairSource::poll_fds() const {
  return {left_->poll_fd(), right_->poll_fd()};
}

SourceEvent CameraPairSource::poll() {
  SourceEvent ev;
  for (int side = 0; side < 2; ++side) {
    drivers::CameraSource& cam = side == 0 ? *left_ : *right_;
    for (;;) {
      drivers::CaptureEvent e = cam.next();
      if (e.kind == drivers::CaptureEvent::Kind::None) break;
      if (e.kind == drivers::CaptureEvent::Kind::Lost) {
        ev.kind = SourceEvent::Kind::lost;
        ev.message = cam.name() + ": " + e.message;
        return ev;
      }
      if (log_enabled(LogLevel::debug))
        log(LogLevel::debug, std::string(side == 0 ? "left" : "right") + " frame " + std::to_string(e.frame.sequence) +
                                 " at " + std::to_string(e.frame.timestamp_ns / 1000) + " us");
      (side == 0 ? timing_.left : timing_.right) = CameraTiming::of(e.frame);
      if (side == 0)
        pairer_.push_left(std::move(e.frame));
      else
        pairer_.push_right(std::move(e.frame));
    }
    // A driver that had to convert or replace its timestamps says so once.
    if (!timestamp_note_logged_[side] && !cam.timestamp_note().empty()) {
      timestamp_note_logged_[side] = true;
      log(LogLevel::notice, cam.timestamp_note());
    }
  }
  if (auto p = pairer_.pop_newest(&ev.superseded)) {
    ev.kind = SourceEvent::Kind::pair;
    ev.pair = std::move(*p);
  }
  return ev;
}

}  // namespace lippmann::daemon

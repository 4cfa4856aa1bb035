#include "service/daemon/cameras.h"

#include <algorithm>
#include <cstdio>

#include "drivers/device_error.h"
#include "drivers/gpio_buttons.h"
#include "service/daemon/camera_pair_source.h"
#include "service/daemon/log.h"
#include "service/daemon/simulated_stereo.h"

namespace lippmann::daemon {

using nlohmann::json;

Cameras::Cameras(EventLoop& loop, std::uint64_t source_tag, std::uint64_t retry_tag)
    : loop_(loop), source_tag_(source_tag) {
  loop_.watch(retry_.fd(), retry_tag);
}

Cameras::~Cameras() {
  close("stopping");
}

void Cameras::configure(const DaemonConfig& config, const vision::Rig& rig, std::int64_t start_ns) {
  config_ = config.cameras;
  simulation_ = config.simulation;
  rig_ = rig;
  start_ns_ = start_ns;
  retry_.set_limits(config.retry_initial_s, config.retry_max_s);
}

bool Cameras::open() {
  try {
    if (config_.kind == CameraConfig::Kind::simulated)
      source_ = std::make_unique<SimulatedStereo>(simulation_, rig_, start_ns_);
    else
      source_ = std::make_unique<CameraPairSource>(config_);
    for (int fd : source_->poll_fds()) loop_.watch(fd, source_tag_);
    error_.clear();
    retry_.succeeded();
    last_pair_ns_ = drivers::monotonic_now_ns();
    log_info("cameras: " + source_->describe());
    return true;
  } catch (const std::exception& e) {
    source_.reset();
    error_ = e.what();
    const double delay_s = retry_.after_failure();
    log_warning("cameras unavailable (" + error_ + "); retrying in " + std::to_string(delay_s) + " s");
    return false;
  }
}

void Cameras::close(const std::string& reason) {
  if (!source_) return;
  for (int fd : source_->poll_fds()) loop_.unwatch(fd);
  log_info("cameras closed: " + reason);
  rejected_closed_ += source_->frames_rejected();
  source_.reset();
}

void Cameras::lost(const std::string& why) {
  log_error("camera lost: " + why);
  close(why);
  error_ = why;
  retry_.after_loss();
}

bool Cameras::on_retry_timer() {
  if (!retry_.consume() || source_) return false;
  return open();
}

void Cameras::device_added(const std::string& what) {
  if (source_ || config_.kind == CameraConfig::Kind::simulated) return;
  log_info("device added (" + what + "): retrying the cameras now");
  retry_.soon();
}

SourceEvent Cameras::poll() {
  if (!source_) return {};
  SourceEvent ev = source_->poll();
  if (ev.kind == SourceEvent::Kind::lost) {
    lost(ev.message);
    return ev;
  }
  if (source_->rearm_after_poll()) {
    for (int fd : source_->poll_fds()) {
      loop_.unwatch(fd);
      loop_.watch(fd, source_tag_);
    }
  }
  if (ev.kind == SourceEvent::Kind::pair) last_pair_ns_ = drivers::monotonic_now_ns();
  return ev;
}

bool Cameras::check_stall(std::int64_t now_ns, bool loop_was_blocked) {
  // A loop that was itself blocked has not been looking at the cameras: they
  // get a fresh window rather than the blame.
  if (loop_was_blocked) last_pair_ns_ = std::max(last_pair_ns_, now_ns);
  if (!source_ || config_.stall_s <= 0 || double(now_ns - last_pair_ns_) * 1e-9 <= config_.stall_s) return false;
  char buf[96];
  // Fits: the seconds since the last pair are at most the machine's uptime.
  static_cast<void>(std::snprintf(buf, sizeof buf, "no stereo pair for %.1f s", double(now_ns - last_pair_ns_) * 1e-9));
  lost(source_->describe() + ": " + buf);
  return true;
}

void Cameras::marker_shown(std::optional<vision::Vec3> display_mm) {
  if (source_) source_->marker_shown(display_mm);
}

json Cameras::report() const {
  json pairing = nullptr;
  if (const auto p = source_ ? source_->pairing() : std::nullopt)
    pairing = {{"pairs", p->pairs},
               {"dropped_left", p->dropped_left},
               {"dropped_right", p->dropped_right},
               {"skew_ms",
                {{"median", double(p->median_abs_skew_ns) * 1e-6},
                 {"p95", double(p->p95_abs_skew_ns) * 1e-6},
                 {"max", double(p->max_abs_skew_ns) * 1e-6}}}};
  const std::uint64_t rejected = rejected_closed_ + (source_ ? source_->frames_rejected() : 0);
  return {{"cameras", source_ ? json(source_->describe()) : json(nullptr)},
          {"pairing", pairing},
          {"frames_rejected", rejected}};
}

}  // namespace lippmann::daemon

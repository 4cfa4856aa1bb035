#include "service/daemon/cameras.h"

#include <algorithm>
#include <cstdio>

#include "common/clock.h"
#include "drivers/device_error.h"
#include "service/daemon/camera_pair_source.h"
#include "service/daemon/log.h"
#include "service/daemon/simulated_stereo.h"

namespace lippmann::daemon {

using nlohmann::json;

json timing_json(const TimingReport& t) {
  auto camera = [](const std::optional<CameraTiming>& c) {
    if (!c) return json(nullptr);
    auto ms = [](std::int64_t ns) { return ns > 0 ? json(double(ns) * 1e-6) : json(nullptr); };
    return json{{"timestamp_source", drivers::to_string(c->timestamp_source)},
                {"exposure_ms", ms(c->exposure_ns)},
                {"period_ms", ms(c->frame_period_ns)}};
  };
  return {{"left", camera(t.left)}, {"right", camera(t.right)}};
}

Cameras::Cameras(EventLoop& loop, CameraEvents events)
    : loop_(loop), events_(std::move(events)), retry_(loop, [this] {
        if (!source_) open();
      }) {
  // Both cameras may be ready in one wake-up: one poll after the batch serves them together.
  loop_.add_after_batch([this] {
    if (std::exchange(readable_, false)) drain();
  });
}

Cameras::~Cameras() {
  close_source();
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
    if (config_.kind == CameraConfig::Kind::simulated) {
      auto sim = std::make_unique<SimulatedStereo>(simulation_, config_.max_skew_ms, rig_, start_ns_);
      probe_ = sim.get();
      source_ = std::move(sim);
    } else {
      source_ = std::make_unique<CameraPairSource>(config_);
    }
    for (int fd : source_->poll_fds()) watches_.push_back(loop_.add_fd(fd, [this] { readable_ = true; }));
    error_.clear();
    retry_.succeeded();
    last_pair_ns_ = common::monotonic_now_ns();
    log_info("cameras: " + source_->describe());
    policy_ = CameraControlPolicy({.lock = config_.lock_controls,
                                   .power_line_hz = config_.power_line_hz,
                                   .settle_s = config_.settle_s,
                                   .white_balance_configured = config_.auto_white_balance.has_value()});
    // Real cameras, or simulated webcams (their controls stand in for a UVC camera's).
    if (config_.kind != CameraConfig::Kind::simulated || source_->controls(0) || source_->controls(1))
      for (const std::string& line : policy_.open({source_->controls(0), source_->controls(1)}, last_pair_ns_))
        log_info(line);
  } catch (const std::exception& e) {
    close_source();
    error_ = e.what();
    const double delay_s = retry_.after_failure();
    log_warning("cameras unavailable (" + error_ + "); retrying in " + std::to_string(delay_s) + " s");
    if (events_.gone) events_.gone(error_);
    return false;
  }
  if (events_.opened) events_.opened();
  return true;
}

void Cameras::close_source() {
  policy_.close();  // before the controls it acts on go
  watches_.clear();
  probe_ = nullptr;
  if (source_) rejected_closed_ += source_->frames_rejected();
  source_.reset();
  readable_ = false;
}

void Cameras::close(const std::string& reason) {
  if (!source_) return;
  log_info("cameras closed: " + reason);
  close_source();
}

void Cameras::lost(const std::string& why) {
  log_error("camera lost: " + why);
  if (source_) log_info("cameras closed: " + why);
  close_source();
  error_ = why;
  retry_.after_loss();
  if (events_.gone) events_.gone(why);
}

void Cameras::device_added(const std::string& what) {
  if (source_ || config_.kind == CameraConfig::Kind::simulated) return;
  log_info("device added (" + what + "): retrying the cameras now");
  retry_.soon();
}

void Cameras::drain() {
  if (!source_) return;
  const std::int64_t t0 = common::monotonic_now_ns();
  SourceEvent ev = source_->poll();
  if (ev.kind == SourceEvent::Kind::lost) {
    lost(ev.message);
    return;
  }
  if (source_->rearm_after_poll())
    for (EventLoop::Watch& w : watches_) w.rearm();
  if (ev.kind != SourceEvent::Kind::pair) return;
  last_pair_ns_ = common::monotonic_now_ns();
  if (events_.pair) events_.pair(ev, double(last_pair_ns_ - t0) * 1e-3);
}

void Cameras::after_pair(const std::array<RoomState, 2>& rooms) {
  if (!source_) return;
  for (const std::string& line : policy_.step(rooms, common::monotonic_now_ns())) log_info(line);
}

void Cameras::check_stall(std::int64_t now_ns, bool loop_was_blocked) {
  // A loop that was itself blocked has not been looking at the cameras: they
  // get a fresh window rather than the blame.
  if (loop_was_blocked) last_pair_ns_ = std::max(last_pair_ns_, now_ns);
  if (!source_ || config_.stall_s <= 0 || double(now_ns - last_pair_ns_) * 1e-9 <= config_.stall_s) return;
  char buf[96];
  // Fits: the seconds since the last pair are at most the machine's uptime.
  static_cast<void>(std::snprintf(buf, sizeof buf, "no stereo pair for %.1f s", double(now_ns - last_pair_ns_) * 1e-9));
  lost(source_->describe() + ": " + buf);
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
  if (const auto t = source_ ? source_->timing() : std::nullopt; t && pairing.is_object())
    pairing["timing"] = timing_json(*t);
  const std::uint64_t rejected = rejected_closed_ + (source_ ? source_->frames_rejected() : 0);
  return {
      {"cameras", source_ ? json(source_->describe()) : json(nullptr)},
      {"pairing", pairing},
      {"frames_rejected", rejected},
      {"camera_controls", policy_.phase() == CameraControlPolicy::Phase::closed ? json(nullptr) : policy_.report()}};
}

}  // namespace lippmann::daemon

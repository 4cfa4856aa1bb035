#include "service/daemon/daemon.h"

#include <signal.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "drivers/device_error.h"
#include "drivers/device_monitor.h"
#include "drivers/gpio_buttons.h"
#include "calibration/procedure.h"
#include "service/daemon/camera_pair_source.h"
#include "service/daemon/control_socket.h"
#include "service/daemon/headless_sink.h"
#include "service/daemon/kms_sink.h"
#include "service/daemon/log.h"
#include "service/daemon/scene_library.h"
#include "service/daemon/simulated_stereo.h"
#include "formats/errors.h"
#include "formats/rig_file.h"
#include "service/thread_pool.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;
using nlohmann::json;
using vision::Vec3;

std::string to_string(DaemonState s) {
  switch (s) {
    case DaemonState::starting: return "starting";
    case DaemonState::tracking: return "tracking";
    case DaemonState::idle: return "idle";
    case DaemonState::calibrating: return "calibrating";
    case DaemonState::degraded: return "degraded";
  }
  return "unknown";
}

namespace {

enum Tag : std::uint64_t { tag_signal = 1, tag_tick, tag_retry, tag_control, tag_buttons, tag_source, tag_output, tag_output_retry, tag_devices };

std::int64_t now_ns() { return drivers::monotonic_now_ns(); }
double us_between(std::int64_t a, std::int64_t b) { return double(b - a) * 1e-3; }

json vec_json(const std::optional<Vec3>& v) {
  if (!v) return nullptr;
  return json::array({v->x, v->y, v->z});
}

json percentiles(const LatencyWindow& w) {
  return {{"p50", w.percentile(0.5) * 1e-3}, {"p99", w.percentile(0.99) * 1e-3}, {"samples", w.count()}};
}

void arm_timer(int fd, double first_s, double interval_s) {
  auto ts = [](double s) {
    timespec t{};
    t.tv_sec = time_t(s);
    t.tv_nsec = long((s - double(t.tv_sec)) * 1e9);
    if (s > 0 && t.tv_sec == 0 && t.tv_nsec == 0) t.tv_nsec = 1;
    return t;
  };
  itimerspec spec{};
  spec.it_value = ts(first_s);
  spec.it_interval = ts(interval_s);
  ::timerfd_settime(fd, 0, &spec, nullptr);
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// The calibration marker: a ring with a cross, drawn by code (transparent elsewhere).
render::Scene marker_scene(const render::DisplayParams& display, Vec3 at_mm) {
  const int n = 64;
  auto img = std::make_shared<render::ImageRGBA8>(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double dx = c + 0.5 - n / 2.0, dy = r + 0.5 - n / 2.0, d = std::hypot(dx, dy);
      const bool ring = d > 24 && d < 31, cross = (std::abs(dx) < 3 || std::abs(dy) < 3) && d < 20;
      std::uint8_t* p = img->at(c, r);
      if (ring || cross) {
        p[0] = 255;
        p[1] = ring ? 60 : 255;
        p[2] = ring ? 40 : 255;
        p[3] = 255;
      }
    }
  render::Scene s;
  s.display = display;
  render::Layer l;
  l.name = "marker";
  l.image = img;
  l.width_mm = l.height_mm = 12;
  l.center_x_mm = at_mm.x;
  l.center_y_mm = at_mm.y;
  l.depth_mm = at_mm.z;
  l.interactive = true;
  s.layers.push_back(l);
  return s;
}

}  // namespace

Daemon::Daemon(DaemonOptions options) : options_(std::move(options)) {
  // Signals go through the signalfd: blocked before any thread starts (the
  // thread pool, the PNG writer) so that every thread inherits the mask.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
  signal_.reset(::signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK));
  epoll_.reset(::epoll_create1(EPOLL_CLOEXEC));
  tick_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK));
  retry_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK));
  output_retry_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK));
  if (!signal_.valid() || !epoll_.valid() || !tick_.valid() || !retry_.valid() || !output_retry_.valid())
    throw std::runtime_error("cannot create the event loop's descriptors");
  if (const char* d = std::getenv("LIPPMANN_DEBUG"); d && *d == '1') set_log_threshold(LogLevel::debug);

  config_required_ = options_.config_file.has_value();
  config_file_ = options_.config_file.value_or(kDefaultConfigFile);
  apply_config(load_config(config_file_, config_required_), true);

  start_ns_ = now_ns();
  last_hand_ns_ = start_ns_;
  watch(signal_.get(), tag_signal);
  watch(tick_.get(), tag_tick);
  watch(retry_.get(), tag_retry);
  watch(output_retry_.get(), tag_output_retry);
  arm_timer(tick_.get(), 0.1, 0.1);

  const fs::path sock = config_.runtime_dir / "control.sock";
  try {
    control_ = std::make_unique<ControlServer>(sock, [this](const std::string& r) { return on_control(r); });
    watch(control_->poll_fd(), tag_control);
  } catch (const std::exception& e) {
    log_warning(std::string("control socket disabled: ") + e.what());
  }
  try {
    devices_ = std::make_unique<drivers::DeviceMonitor>();
    watch(devices_->poll_fd(), tag_devices);
  } catch (const std::exception& e) {
    log_warning(std::string("no device events (devices that come back wait for the next retry): ") + e.what());
  }
  open_buttons();
  open_source();
  log_info("running: scene " + scenes_->entries()[scene_index_].name + ", cameras " +
           (source_ ? source_->describe() : "missing") + ", output " + sink_->describe() +
           (control_ ? ", control " + control_->path().string() : ""));
}

Daemon::~Daemon() {
  if (frames_log_) std::fclose(frames_log_);
}

void Daemon::watch(int fd, std::uint64_t tag) {
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.u64 = tag;
  ::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &ev);
}

void Daemon::unwatch(int fd) { ::epoll_ctl(epoll_.get(), EPOLL_CTL_DEL, fd, nullptr); }

// ---------------------------------------------------------------- configuration

void Daemon::apply_config(DaemonConfig next, bool first) {
  if (options_.simulate) {
    next.cameras.kind = CameraConfig::Kind::simulated;
    next.output.kind = OutputConfig::Kind::headless;
  }
  if (options_.output_dir) next.output.dir = *options_.output_dir;

  // Everything that can fail is built first, so a failure leaves the old state.
  vision::Rig rig;
  vision::TrackerConfig tracker_config;
  if (!next.rig_file.empty()) {
    const formats::RigFile rf = formats::load_rig_file(next.rig_file);
    rig = rf.rig;
    tracker_config = rf.tracker;
  }
  auto scenes = std::make_unique<SceneLibrary>(next.scenes_dir, next.display);

  const bool cameras_changed = first || next.cameras.kind != config_.cameras.kind ||
                               next.cameras.left != config_.cameras.left || next.cameras.right != config_.cameras.right ||
                               next.cameras.width_px != config_.cameras.width_px || next.cameras.fps != config_.cameras.fps ||
                               next.rig_file != config_.rig_file;
  const bool output_changed = first || next.output.dir != config_.output.dir || next.output.every != config_.output.every ||
                              next.output.kind != config_.output.kind || next.output.device != config_.output.device ||
                              next.output.connector != config_.output.connector ||
                              next.output.mode_width_px != config_.output.mode_width_px ||
                              next.output.mode_height_px != config_.output.mode_height_px;
  const std::string current_scene = first ? next.initial_scene : scenes_->entries()[scene_index_].name;

  config_ = std::move(next);
  ++config_generation_;
  if (first) {
    calibration_ = formats::load_calibration_or_default(formats::calibration_path(config_.state_dir), calibration_warning_);
    if (!calibration_warning_.empty()) log_warning(calibration_warning_);
    else log_info("calibration loaded from " + calibration_.source);
  }
  rig_ = rig;
  tracker_config_ = tracker_config;
  rebuild_tracker();
  filter_ = vision::OneEuroFilter3(config_.follow.filter);
  if (first || !pool_ || pool_->threads() != config_.output.threads)
    pool_ = std::make_unique<service::ThreadPool>(config_.output.threads);
  scenes_ = std::move(scenes);

  if (output_changed) {
    open_output(false);
    if (frames_log_) std::fclose(frames_log_);
    frames_log_ = nullptr;
    if (!config_.output.dir.empty()) {
      fs::create_directories(config_.output.dir);
      frames_log_ = std::fopen((config_.output.dir / "frames.jsonl").c_str(), "w");
    }
  }
  const auto idx = scenes_->find(current_scene);
  if (!current_scene.empty() && !idx) log_warning("scene " + current_scene + " not found; starting with the first");
  load_scene_at(idx.value_or(0));
  if (!first && cameras_changed) {
    close_source("configuration changed");
    open_source();
  }
}

void Daemon::reload_config() {
  notifier_.reloading();
  try {
    DaemonConfig next = load_config(config_file_, config_required_);
    if (next.runtime_dir != config_.runtime_dir || next.state_dir != config_.state_dir)
      log_warning("reload: the control and state directories change only on restart");
    next.runtime_dir = config_.runtime_dir;
    next.state_dir = config_.state_dir;
    apply_config(std::move(next), false);
    reload_error_.clear();
    log_info("configuration reloaded (generation " + std::to_string(config_generation_) + ")");
  } catch (const std::exception& e) {
    reload_error_ = e.what();
    log_error(std::string("reload failed, the previous configuration stays in force: ") + e.what());
  }
  notifier_.send("READY=1");
}

// ---------------------------------------------------------------- scenes

void Daemon::load_scene_at(std::size_t start) {
  std::vector<std::string> errors;
  formats::LoadedScene s = scenes_->load_from(start, scene_index_, &errors);
  for (auto& e : errors) scene_errors_.push_back(std::move(e));
  if (scene_errors_.size() > 16) scene_errors_.erase(scene_errors_.begin(), scene_errors_.end() - 16);
  auto r = std::make_unique<render::CpuRenderer>(s.scene, s.effects, pool_->parallel_for());
  r->render();
  scene_ = std::move(s);
  renderer_ = std::move(r);
  interactive_ = render::interactive_layer(scene_.scene);
  if (const auto* kms = dynamic_cast<const KmsSink*>(sink_.get())) {
    const render::DisplayParams& d = scene_.scene.display;
    if (kms->output().width() != d.panel_w_px || kms->output().height() != d.panel_h_px)
      log_warning("the panel's mode " + std::to_string(kms->output().width()) + "x" +
                  std::to_string(kms->output().height()) + " differs from the display's " + std::to_string(d.panel_w_px) +
                  "x" + std::to_string(d.panel_h_px) + " pixels: frames are centred, not scaled (set [display])");
  }
  if (interactive_ >= 0) {
    const render::Layer& l = scene_.scene.layers[std::size_t(interactive_)];
    home_mm_ = {l.center_x_mm, l.center_y_mm, l.depth_mm};
    layer_mm_ = home_mm_;
  }
  log_info("scene " + scenes_->entries()[scene_index_].name + " (" + std::to_string(scene_.scene.layers.size()) +
           " layers" + (interactive_ >= 0 ? ", interactive " + scene_.scene.layers[std::size_t(interactive_)].name : "") + ")");
}

// ---------------------------------------------------------------- sources

void Daemon::open_source() {
  try {
    if (config_.cameras.kind == CameraConfig::Kind::simulated) {
      auto sim = std::make_unique<SimulatedStereo>(config_.simulation, rig_, start_ns_);
      sim_ = sim.get();
      source_ = std::move(sim);
    } else {
      source_ = std::make_unique<CameraPairSource>(config_.cameras);
      sim_ = nullptr;
    }
    for (int fd : source_->poll_fds()) watch(fd, tag_source);
    source_error_.clear();
    retry_delay_s_ = 0;
    last_pair_ns_ = now_ns();
    tracker_->reset();
    filter_.reset();
    if (state_ == DaemonState::degraded && output_error_.empty()) set_state(DaemonState::idle);
    log_info("cameras: " + source_->describe());
  } catch (const std::exception& e) {
    source_.reset();
    sim_ = nullptr;
    source_error_ = e.what();
    retry_delay_s_ = retry_delay_s_ <= 0 ? config_.retry_initial_s : std::min(config_.retry_max_s, retry_delay_s_ * 2);
    log_warning("cameras unavailable (" + source_error_ + "); retrying in " + std::to_string(retry_delay_s_) + " s");
    arm_timer(retry_.get(), retry_delay_s_, 0);
    if (procedure_) end_calibration("calibration aborted: the cameras went away", false);
    set_state(DaemonState::degraded);
  }
}

void Daemon::close_source(const std::string& reason) {
  if (!source_) return;
  for (int fd : source_->poll_fds()) unwatch(fd);
  log_info("cameras closed: " + reason);
  source_.reset();
  sim_ = nullptr;
}

void Daemon::open_output(bool retrying) {
  const OutputConfig& o = config_.output;
  // The panel is released before it is opened again: a DRM card has one
  // master, and the old sink would hold it (a reload that changes the mode).
  set_sink(nullptr);
  const bool had_error = !output_error_.empty();
  auto recovered = [&] {
    output_error_.clear();
    output_retry_s_ = 0;
    arm_timer(output_retry_.get(), 0, 0);
    if (had_error && state_ == DaemonState::degraded && source_) set_state(DaemonState::idle);
  };
  if (o.kind != OutputConfig::Kind::headless) {
    drivers::KmsOutputConfig k;
    k.device = o.device;
    k.connector = o.connector;
    k.width_px = o.mode_width_px;
    k.height_px = o.mode_height_px;
    try {
      set_sink(std::make_unique<KmsSink>(k));
      log_info("output: " + sink_->describe());
      recovered();
      return;
    } catch (const std::exception& e) {
      if (o.kind == OutputConfig::Kind::kms || retrying) {
        // The panel is configured (or was there) but is missing.
        output_failed(e.what());
        return;
      }
      log_info(std::string("no panel (") + e.what() + "): headless output");
    }
  }
  set_sink(std::make_unique<HeadlessSink>(o.dir, o.every));
  recovered();
}

void Daemon::set_sink(std::unique_ptr<FrameSink> sink) {
  if (sink_ && sink_->poll_fd() >= 0) unwatch(sink_->poll_fd());
  sink_ = std::move(sink);
  if (sink_ && sink_->poll_fd() >= 0) watch(sink_->poll_fd(), tag_output);
}

void Daemon::output_failed(const std::string& what) {
  // Frames go to memory meanwhile (screenshots keep working); the panel is retried.
  set_sink(std::make_unique<HeadlessSink>(std::filesystem::path(), 0));
  output_error_ = what;
  output_retry_s_ = output_retry_s_ <= 0 ? config_.retry_initial_s : std::min(config_.retry_max_s, output_retry_s_ * 2);
  log_warning("display unavailable (" + what + "); retrying in " + std::to_string(output_retry_s_) + " s");
  arm_timer(output_retry_.get(), output_retry_s_, 0);
  set_state(DaemonState::degraded);
}

std::string Daemon::degraded_reason() const {
  std::string r = source_ ? "" : source_error_;
  if (!output_error_.empty()) r += (r.empty() ? "" : "; ") + output_error_;
  return r;
}

void Daemon::open_buttons() {
  buttons_.reset();
  if (config_.buttons.chip.empty()) return;
  drivers::GpioButtonsConfig bc;
  bc.chip = config_.buttons.chip;
  bc.active_low = config_.buttons.active_low;
  bc.debounce_ns = std::int64_t(config_.buttons.debounce_ms * 1e6);
  bc.long_press_ns = std::int64_t(config_.buttons.long_press_ms * 1e6);
  if (!config_.buttons.next_scene_line.empty()) bc.buttons.push_back({"next_scene", config_.buttons.next_scene_line});
  if (!config_.buttons.recalibrate_line.empty()) bc.buttons.push_back({"recalibrate", config_.buttons.recalibrate_line});
  try {
    buttons_ = std::make_unique<drivers::GpioButtons>(bc);
    watch(buttons_->poll_fd(), tag_buttons);
    log_info("buttons on " + buttons_->chip_name());
  } catch (const std::exception& e) {
    log_warning(std::string("running without buttons: ") + e.what());
  }
}

// ---------------------------------------------------------------- the loop

int Daemon::run() {
  std::array<epoll_event, 16> events{};
  while (!stop_) {
    const int n = ::epoll_wait(epoll_.get(), events.data(), int(events.size()), 1000);
    if (n < 0 && errno != EINTR) throw std::runtime_error("epoll_wait failed");
    bool source_ready = false;
    for (int i = 0; i < n && !stop_; ++i) {
      switch (events[std::size_t(i)].data.u64) {
        case tag_signal: on_signal(); break;
        case tag_tick: on_tick(); break;
        case tag_retry: {
          std::uint64_t x;
          if (::read(retry_.get(), &x, sizeof x) > 0 && !source_) open_source();
          break;
        }
        case tag_control:
          if (control_) control_->serve_ready();
          break;
        case tag_buttons: on_buttons(); break;
        case tag_devices: on_devices(); break;
        case tag_source: source_ready = true; break;
        case tag_output:
          try {
            sink_->handle_events();
          } catch (const std::exception& e) {
            output_failed(e.what());
          }
          break;
        case tag_output_retry: {
          std::uint64_t x;
          if (::read(output_retry_.get(), &x, sizeof x) > 0 && !output_error_.empty()) open_output(true);
          break;
        }
      }
    }
    // Both cameras may be ready in one wake-up: one poll serves them together.
    if (source_ready && !stop_) on_source_ready();
    if (stall_ms_ > 0) {
      // Test hook: the loop is stuck (no frames, no watchdog).
      std::this_thread::sleep_for(std::chrono::milliseconds(std::exchange(stall_ms_, 0)));
    }
  }
  if (auto* h = dynamic_cast<HeadlessSink*>(sink_.get())) h->flush();
  write_status_file();
  if (frames_log_) std::fflush(frames_log_);
  notifier_.stopping();
  log_info("stopped after " + std::to_string(frames_presented_) + " frames");
  return exit_status_;
}

void Daemon::on_signal() {
  signalfd_siginfo si{};
  while (::read(signal_.get(), &si, sizeof si) == ssize_t(sizeof si)) {
    if (si.ssi_signo == SIGHUP) {
      log_info("SIGHUP: reloading " + config_file_.string());
      reload_config();
    } else {
      log_info(std::string("signal ") + strsignal(int(si.ssi_signo)) + ": stopping");
      stop_ = true;
    }
  }
}

void Daemon::on_source_ready() {
  if (!source_) return;
  const std::int64_t t0 = now_ns();
  SourceEvent ev = source_->poll();
  const double poll_us = us_between(t0, now_ns());
  if (ev.kind == SourceEvent::Kind::lost) {
    source_lost(ev.message);
    return;
  }
  if (source_->rearm_after_poll()) {
    for (int fd : source_->poll_fds()) {
      unwatch(fd);
      watch(fd, tag_source);
    }
  }
  if (ev.kind == SourceEvent::Kind::pair) on_pair(ev, poll_us);
}

void Daemon::source_lost(const std::string& why) {
  log_error("camera lost: " + why);
  close_source(why);
  source_error_ = why;
  retry_delay_s_ = config_.retry_initial_s;
  arm_timer(retry_.get(), retry_delay_s_, 0);
  if (procedure_) end_calibration("calibration aborted: a camera went away", false);
  set_state(DaemonState::degraded);
}

void Daemon::on_pair(SourceEvent& ev, double poll_us) {
  ++pairs_;
  last_pair_ns_ = now_ns();
  superseded_ += ev.superseded;
  lat_source_.add(poll_us);
  if (sim_) lat_synthesis_.add(ev.capture_us);
  truth_display_mm_ = ev.truth_display_mm;
  const std::int64_t capture_ns = std::min(ev.pair.left.timestamp_ns, ev.pair.right.timestamp_ns);
  const std::int64_t t0 = now_ns();
  const vision::StereoResult r = tracker_->track(frame_view(ev.pair.left), frame_view(ev.pair.right));
  const std::int64_t t1 = now_ns();
  track_status_ = vision::to_string(r.status);
  if (skin_sampler_ && procedure_ && procedure_->sampling_skin()) {
    // The skin phase: the hand around each tip found teaches the model (in
    // the loop's time: about 20 us per view, only while this phase lasts).
    if (r.left_px) skin_sampler_->add(frame_view(ev.pair.left), *r.left_px);
    if (r.right_px) skin_sampler_->add(frame_view(ev.pair.right), *r.right_px);
  }
  std::optional<Vec3> tip;
  if (r.status == vision::TrackStatus::ok && r.tip_mm) tip = *r.tip_mm;
  if (procedure_) calibrate_step(tip, t1);
  else follow(tip, capture_ns, t1);
  const std::int64_t t2 = now_ns();
  present(capture_ns, t0, us_between(t0, t1), us_between(t1, t2));
}

void Daemon::follow(std::optional<Vec3> tip_rig, std::int64_t capture_ns, std::int64_t now) {
  tip_rig_mm_ = tip_rig;
  if (tip_rig) {
    const Vec3 filtered = filter_.filter(*tip_rig, double(capture_ns) * 1e-9);
    const Vec3 d = calibration_.transform.apply(filtered);
    tip_display_mm_ = d;
    last_hand_ns_ = now;
    if (state_ != DaemonState::degraded) set_state(DaemonState::tracking);
    const render::DisplayParams& disp = scene_.scene.display;
    const double hx = disp.lens_nx * disp.lens_pitch_mm / 2, hy = disp.lens_ny * disp.lens_pitch_mm / 2;
    // The layer stays over the array and inside the real-field depth range the
    // display can show; the fingertip itself may wander further.
    Vec3 target{std::clamp(d.x, -hx, hx), std::clamp(d.y, -hy, hy), home_mm_.z};
    if (config_.follow.follow_depth) target.z = std::clamp(d.z, config_.follow.depth_min_mm, config_.follow.depth_max_mm);
    move_layer_to(target);
    return;
  }
  tip_display_mm_.reset();
  filter_.reset();
  if (state_ == DaemonState::tracking || state_ == DaemonState::starting) set_state(DaemonState::idle);
  if (double(now - last_hand_ns_) * 1e-9 >= config_.follow.idle_hold_s) move_layer_to(home_mm_);
}

bool Daemon::skin_renewed() const { return skin_fit_ && skin_fit_->status == vision::SkinFitStatus::ok; }

vision::SkinParams Daemon::active_skin() const {
  // During a calibration a renewed box is tried before it is kept.
  if (skin_renewed()) return skin_fit_->skin;
  return formats::skin_with_calibration(tracker_config_.skin, calibration_);
}

void Daemon::rebuild_tracker() {
  vision::TrackerConfig c = tracker_config_;
  c.skin = active_skin();
  tracker_ = std::make_unique<vision::StereoTracker>(rig_, c);
}

void Daemon::move_layer_to(Vec3 target) {
  if (interactive_ < 0) return;
  if (vision::norm(target - layer_mm_) < 1e-6) return;
  const render::MoveResult m = renderer_->move_layer(interactive_, target.x, target.y, target.z);
  if (!m.ok) {
    log(LogLevel::debug, "move refused: " + m.error);
    return;
  }
  layer_mm_ = target;
}

const render::ImageRGBA8& Daemon::current_frame() const {
  return marker_renderer_ ? marker_renderer_->frame() : renderer_->frame();
}

void Daemon::present(std::int64_t capture_ns, std::int64_t frame_start_ns, double track_us, double render_us) {
  const std::int64_t t0 = now_ns();
  try {
    sink_->present(current_frame(), frames_presented_ + 1);
  } catch (const std::exception& e) {
    log_error(std::string("output failed: ") + e.what());
    output_failed(e.what());
    return;
  }
  const std::int64_t t1 = now_ns();
  ++frames_presented_;
  last_present_ns_ = t1;
  if (capture_ns > 0) {
    lat_capture_to_present_.add(us_between(capture_ns, t1));
    lat_track_.add(track_us);
    lat_render_.add(render_us);
    lat_present_.add(us_between(t0, t1));
  }
  (void)frame_start_ns;
  present_times_ns_.push_back(t1);
  while (!present_times_ns_.empty() && t1 - present_times_ns_.front() > 2'000'000'000) present_times_ns_.pop_front();
  if (state_ == DaemonState::starting) set_state(DaemonState::idle);
  if (!ready_sent_) {
    ready_sent_ = true;
    notifier_.ready();
    log_info("first frame presented: ready");
  }
  // Liveness is told from here only: a loop that stops presenting stops the kicks.
  notifier_.watchdog_kick(t1);
  if (frames_log_) {
    json j = {{"frame", frames_presented_}, {"t_s", double(t1 - start_ns_) * 1e-9}, {"state", to_string(state_)},
              {"track", track_status_}, {"tip_display_mm", vec_json(tip_display_mm_)},
              {"layer_mm", interactive_ >= 0 ? vec_json(layer_mm_) : json(nullptr)},
              {"truth_display_mm", vec_json(truth_display_mm_)}};
    std::fprintf(frames_log_, "%s\n", j.dump().c_str());
  }
  if (options_.max_frames > 0 && frames_presented_ >= options_.max_frames) stop_ = true;
}

void Daemon::set_state(DaemonState s) {
  if (s == state_) return;
  log_info("state " + to_string(state_) + " -> " + to_string(s) +
           (s == DaemonState::degraded ? " (" + degraded_reason() + ")" : ""));
  state_ = s;
  notifier_.status(to_string(state_));
}

double Daemon::fps() const {
  if (present_times_ns_.size() < 2) return 0;
  const double span_s = double(present_times_ns_.back() - present_times_ns_.front()) * 1e-9;
  return span_s > 0 ? double(present_times_ns_.size() - 1) / span_s : 0;
}

void Daemon::on_tick() {
  std::uint64_t x;
  if (::read(tick_.get(), &x, sizeof x) <= 0) return;
  const std::int64_t now = now_ns();
  // No pairs arrive while degraded: the scene is still shown (held or gone
  // home), at a low rate, so the output and the watchdog see a live loop.
  if (!source_ || state_ == DaemonState::degraded) {
    if (double(now - last_hand_ns_) * 1e-9 >= config_.follow.idle_hold_s) move_layer_to(home_mm_);
    if (double(now - last_present_ns_) * 1e-9 >= 1.0 / config_.output.degraded_fps) present(0, now, 0, 0);
  }
  if (procedure_ && !source_) end_calibration("calibration aborted: no cameras", false);
  // A loop that was itself blocked (ticks 100 ms apart) has not been looking
  // at the cameras: they get a fresh window rather than the blame.
  if (now - std::exchange(last_tick_ns_, now) > 500'000'000) last_pair_ns_ = std::max(last_pair_ns_, now);
  if (source_ && config_.cameras.stall_s > 0 && double(now - last_pair_ns_) * 1e-9 > config_.cameras.stall_s) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "no stereo pair for %.1f s", double(now - last_pair_ns_) * 1e-9);
    source_lost(source_->describe() + ": " + buf);
  }
  if (now - last_status_ns_ >= 1'000'000'000) {
    last_status_ns_ = now;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f fps", fps());
    notifier_.status(to_string(state_) + ", " + buf + ", scene " + scenes_->entries()[scene_index_].name +
                     (state_ == DaemonState::degraded ? ", " + degraded_reason() : ""));
    write_status_file();
  }
}

void Daemon::on_buttons() {
  if (!buttons_) return;
  for (const drivers::ButtonEvent& e : buttons_->read()) {
    log_info("button " + e.name);
    if (e.name == "next_scene") execute(Command::next_scene);
    else if (e.name == "recalibrate") execute(Command::recalibrate);
  }
}

void Daemon::on_devices() {
  if (!devices_) return;
  // A device that appeared may be what a retry waits for: retry soon (udevd,
  // when it runs, sets the node's group a moment after the kernel's event)
  // instead of at the end of the backoff.
  constexpr double kSoon_s = 0.3;
  for (const drivers::DeviceEvent& e : devices_->read()) {
    log(LogLevel::debug, "uevent: " + e.action + " " + e.subsystem + " " + e.devname);
    if (e.action != "add" && e.action != "bind") continue;
    const std::string what = e.subsystem + " " + (e.devname.empty() ? std::string("device") : e.devname);
    if ((e.subsystem == "video4linux" || e.subsystem == "media") && !source_ &&
        config_.cameras.kind != CameraConfig::Kind::simulated) {
      log_info("device added (" + what + "): retrying the cameras now");
      retry_delay_s_ = 0;
      arm_timer(retry_.get(), kSoon_s, 0);
    } else if (e.subsystem == "drm" && !output_error_.empty()) {
      log_info("device added (" + what + "): retrying the display now");
      output_retry_s_ = 0;
      arm_timer(output_retry_.get(), kSoon_s, 0);
    } else if (e.subsystem == "gpio" && !buttons_ && !config_.buttons.chip.empty()) {
      log_info("device added (" + what + "): opening the buttons");
      open_buttons();
    }
  }
}

// ---------------------------------------------------------------- commands

std::pair<bool, std::string> Daemon::execute(Command c) {
  switch (c) {
    case Command::next_scene: {
      if (procedure_) return {false, "calibrating: finish or wait for the calibration first"};
      load_scene_at(scene_index_ + 1);
      return {true, "scene " + scenes_->entries()[scene_index_].name};
    }
    case Command::recalibrate: {
      if (procedure_) return {false, "already calibrating"};
      if (!source_) return {false, "cannot calibrate without cameras (" + source_error_ + ")"};
      start_calibration();
      return {true, "calibration started: touch each marker"};
    }
  }
  return {false, "unknown command"};
}

void Daemon::start_calibration() {
  procedure_ = std::make_unique<calibration::CalibrationProcedure>(config_.calibration, now_ns());
  const formats::LoadedScene marker =
      formats::finish_scene(marker_scene(scene_.scene.display, procedure_->target_mm()), "calibration marker");
  marker_renderer_ = std::make_unique<render::CpuRenderer>(marker.scene, marker.effects, pool_->parallel_for());
  marker_renderer_->render();
  if (sim_) sim_->set_user_target(procedure_->target_mm());
  skin_fit_.reset();
  skin_sampler_.reset();
  if (procedure_->sampling_skin())
    skin_sampler_ = std::make_unique<vision::SkinSampler>(tracker_->config().skin, config_.calibration.skin_fit);
  set_state(DaemonState::calibrating);
  calibration_message_ = procedure_->sampling_skin()
                             ? "calibrating: hold the fingertip on marker 1 (learning the hand's colour)"
                             : "calibrating: marker 1 of " + std::to_string(procedure_->target_count());
  log_info(calibration_message_);
}

void Daemon::skin_sampled() {
  skin_fit_ = skin_sampler_->fit();
  skin_sampler_.reset();
  if (skin_renewed()) {
    // The remaining touches are measured with the renewed model.
    rebuild_tracker();
    filter_.reset();
    log_info(skin_fit_->message);
  } else {
    log_warning("skin model not renewed (" + vision::to_string(skin_fit_->status) + "): " + skin_fit_->message);
  }
  calibration_message_ = std::string("calibrating: ") +
                         (skin_renewed() ? "skin model renewed" : "skin model kept") +
                         "; marker 1 of " + std::to_string(procedure_->target_count());
  log_info(calibration_message_);
}

void Daemon::calibrate_step(std::optional<Vec3> tip_rig, std::int64_t now) {
  tip_rig_mm_ = tip_rig;
  tip_display_mm_ = tip_rig ? std::optional<Vec3>(calibration_.transform.apply(*tip_rig)) : std::nullopt;
  const std::size_t before = procedure_->target_index();
  const calibration::CalibrationProcedure::Step step = procedure_->feed(tip_rig, now);
  if (step == calibration::CalibrationProcedure::Step::timed_out) {
    end_calibration(procedure_->sampling_skin()
                        ? "calibration refused: timed out while learning the hand's colour (no fingertip held still "
                          "on marker 1); the old calibration stays"
                        : "calibration refused: timed out after " + std::to_string(procedure_->target_index()) +
                              " of " + std::to_string(procedure_->target_count()) +
                              " markers; the old calibration stays",
                    false);
    return;
  }
  if (step == calibration::CalibrationProcedure::Step::skin_sampled) {
    skin_sampled();
    return;
  }
  if (step == calibration::CalibrationProcedure::Step::finished) {
    const calibration::FitResult fit = procedure_->fit();
    if (fit.status != calibration::FitStatus::ok) {
      end_calibration("calibration refused (" + to_string(fit.status) + "): " + fit.message +
                          "; the old calibration stays",
                      false);
      return;
    }
    formats::Calibration c;
    c.transform = fit.transform;
    c.rms_mm = fit.rms_mm;
    c.points = int(procedure_->touches_rig_mm().size());
    c.fitted_at = utc_now();
    // The skin box: the renewed one, or (not renewed) the one in force before.
    std::string skin_note;
    if (skin_renewed()) {
      c.skin = skin_fit_->skin;
      c.skin_samples = skin_fit_->samples;
      skin_note = ", skin model renewed";
    } else {
      c.skin = calibration_.skin;
      c.skin_samples = calibration_.skin_samples;
      if (skin_fit_) skin_note = ", skin model kept (" + vision::to_string(skin_fit_->status) + ")";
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
    end_calibration("calibration " + fit.message + skin_note + ", " + saved, true);
    return;
  }
  if (procedure_->target_index() != before) {
    const Vec3 t = procedure_->target_mm();
    marker_renderer_->move_layer(0, t.x, t.y, t.z);
    if (sim_) sim_->set_user_target(t);
    calibration_message_ = "calibrating: marker " + std::to_string(procedure_->target_index() + 1) + " of " +
                           std::to_string(procedure_->target_count());
    log_info(calibration_message_);
  }
}

void Daemon::end_calibration(const std::string& message, bool ok) {
  calibration_message_ = message;
  if (ok) log_info(message);
  else log_error(message);
  procedure_.reset();
  marker_renderer_.reset();
  if (sim_) sim_->set_user_target(std::nullopt);
  // Kept: calibration_ holds the renewed box. Refused: back to the old one.
  skin_sampler_.reset();
  skin_fit_.reset();
  rebuild_tracker();
  filter_.reset();
  last_hand_ns_ = now_ns();
  set_state(source_ && output_error_.empty() ? DaemonState::idle : DaemonState::degraded);
}

ControlReply Daemon::on_control(const std::string& request) {
  ControlReply reply;
  const auto space = request.find(' ');
  const std::string verb = request.substr(0, space);
  const std::string arg = space == std::string::npos ? "" : request.substr(space + 1);
  auto result = [&](std::pair<bool, std::string> r) {
    return json{{"ok", r.first}, {r.first ? "message" : "error", r.second}}.dump();
  };
  if (verb == "status") {
    json s = status();
    s["ok"] = true;
    reply.json = s.dump();
  } else if (verb == "next-scene") {
    reply.json = result(execute(Command::next_scene));
  } else if (verb == "recalibrate") {
    reply.json = result(execute(Command::recalibrate));
  } else if (verb == "screenshot") {
    const render::ImageRGBA8& f = sink_->shown().empty() ? current_frame() : sink_->shown();
    cv::Mat rgba(f.height, f.width, CV_8UC4, const_cast<std::uint8_t*>(f.pixels.data()));
    cv::Mat bgra;
    cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
    std::vector<std::uint8_t> png;
    cv::imencode(".png", bgra, png);
    reply.payload.assign(png.begin(), png.end());
    reply.json = json{{"ok", true}, {"png_bytes", png.size()}, {"frame", frames_presented_},
                      {"width", f.width}, {"height", f.height}, {"layer_mm", vec_json(layer_mm_)},
                      {"truth_display_mm", vec_json(truth_display_mm_)}}
                     .dump();
  } else if (verb == "test-stall" && config_.control_test_commands) {
    stall_ms_ = std::clamp(std::atoi(arg.c_str()), 0, 60000);
    reply.json = result({true, "stalling the loop for " + std::to_string(stall_ms_) + " ms"});
  } else {
    reply.json = result({false, "unknown request \"" + verb + "\" (status, next-scene, recalibrate, screenshot)"});
  }
  return reply;
}

// ---------------------------------------------------------------- status

json Daemon::status() const {
  json scenes = json::array();
  for (const auto& e : scenes_->entries()) scenes.push_back(e.name);
  json j = {
      {"state", to_string(state_)},
      {"scene", scenes_->entries()[scene_index_].name},
      {"scene_index", scene_index_},
      {"scenes", scenes},
      {"scene_errors", scene_errors_},
      {"fingertip",
       {{"track", track_status_}, {"rig_mm", vec_json(tip_rig_mm_)}, {"display_mm", vec_json(tip_display_mm_)}}},
      {"layer_mm", interactive_ >= 0 ? vec_json(layer_mm_) : json(nullptr)},
      {"home_mm", interactive_ >= 0 ? vec_json(home_mm_) : json(nullptr)},
      {"fps", fps()},
      {"frames", frames_presented_},
      {"pairs", pairs_},
      {"superseded_pairs", superseded_},
      {"latency_ms",
       {{"capture_to_present", percentiles(lat_capture_to_present_)},
        {"track", percentiles(lat_track_)},
        {"render", percentiles(lat_render_)},
        {"present", percentiles(lat_present_)},
        {"source", percentiles(lat_source_)},
        {"simulated_capture", percentiles(lat_synthesis_)}}},
      {"cameras", source_ ? json(source_->describe()) : json(nullptr)},
      {"pairing", [&]() -> json {
         const auto p = source_ ? source_->pairing() : std::nullopt;
         if (!p) return nullptr;
         return {{"pairs", p->pairs}, {"dropped_left", p->dropped_left}, {"dropped_right", p->dropped_right},
                 {"skew_ms", {{"median", double(p->median_abs_skew_ns) * 1e-6},
                              {"p95", double(p->p95_abs_skew_ns) * 1e-6},
                              {"max", double(p->max_abs_skew_ns) * 1e-6}}}};
       }()},
      {"degraded", state_ == DaemonState::degraded ? json(degraded_reason()) : json(nullptr)},
      {"calibration",
       {{"source", calibration_.source},
        {"rms_mm", calibration_.rms_mm},
        {"points", calibration_.points},
        {"fitted_at", calibration_.fitted_at},
        {"warning", calibration_warning_},
        {"message", calibration_message_},
        {"rotation", calibration_.transform.rotation.m},
        {"translation_mm", vec_json(calibration_.transform.translation_mm)},
        {"marker_mm", procedure_ ? vec_json(procedure_->target_mm()) : json(nullptr)}}},
      {"skin", [&] {
         const vision::SkinParams& k = tracker_->config().skin;
         const bool trying = skin_renewed();
         json k_json = {{"cb", {k.cb_min, k.cb_max}}, {"cr", {k.cr_min, k.cr_max}},
                   {"source", trying ? "calibrating" : calibration_.skin ? "calibration" : config_.rig_file.empty() ? "default" : "rig file"},
                   {"samples", trying ? skin_fit_->samples : calibration_.skin ? calibration_.skin_samples : 0}};
         if (skin_sampler_) k_json["sampling"] = skin_sampler_->samples();
         if (skin_fit_) k_json["last_fit"] = {{"status", vision::to_string(skin_fit_->status)}, {"message", skin_fit_->message}};
         return k_json;
       }()},
      {"config",
       {{"generation", config_generation_},
        {"files", [&] {
           json f = json::array();
           for (const auto& p : config_.files) f.push_back(p.string());
           return f;
         }()},
        {"reload_error", reload_error_},
        {"idle_hold_s", config_.follow.idle_hold_s}}},
      {"output", sink_->describe()},
      {"uptime_s", double(now_ns() - start_ns_) * 1e-9},
  };
  if (sim_) j["simulated"] = {{"truth_display_mm", vec_json(truth_display_mm_)}};
  return j;
}

void Daemon::write_status_file() {
  if (config_.output.dir.empty()) return;
  try {
    formats::write_file_atomically(config_.output.dir / "status.json", status().dump(2) + "\n");
  } catch (const std::exception& e) {
    log_warning(std::string("status file: ") + e.what());
  }
}

}  // namespace lippmann::daemon

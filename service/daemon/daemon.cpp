#include "service/daemon/daemon.h"

#include <sys/signalfd.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <thread>

#include "calibration/session.h"
#include "drivers/device_error.h"
#include "drivers/device_monitor.h"
#include "drivers/gpio_buttons.h"
#include "formats/image_io.h"
#include "formats/rig_file.h"
#include "render/gpu/egl_context.h"
#include "service/daemon/control_socket.h"
#include "service/daemon/log.h"
#include "service/daemon/status_json.h"
#include "service/thread_pool.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;
using nlohmann::json;
using vision::Vec3;

namespace {

enum Tag : std::uint64_t {
  tag_signal = 1,
  tag_tick,
  tag_camera_retry,
  tag_control,
  tag_buttons,
  tag_source,
  tag_output,
  tag_output_retry,
  tag_devices,
  tag_scene_loaded,
  tag_reload
};

/// SIGHUPs closer together than this are one reload.
constexpr double kMinReloadInterval_s = 1.0;

std::int64_t now_ns() {
  return drivers::monotonic_now_ns();
}
double us_between(std::int64_t a, std::int64_t b) {
  return double(b - a) * 1e-3;
}

sigset_t handled_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  return set;
}

/// Signals go through the signalfd: blocked before any thread starts (the
/// thread pool, the PNG writer, the simulated cameras) so that every thread
/// inherits the mask.
drivers::UniqueFd block_signals_into_fd() {
  const sigset_t set = handled_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  if (::signal(SIGPIPE, SIG_IGN) == SIG_ERR) throw std::runtime_error("cannot ignore SIGPIPE");
  drivers::UniqueFd fd(::signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK));
  if (!fd.valid()) throw std::runtime_error("cannot create the signalfd");
  return fd;
}

/// The signal's description ("Terminated"), as strsignal(3) gives it but
/// without its buffer, which another thread's call may overwrite.
std::string signal_text(int signo) {
  const char* d = sigdescr_np(signo);
  return d ? std::string(d) : "Unknown signal " + std::to_string(signo);
}

}  // namespace

Daemon::Daemon(DaemonOptions options)
    : options_(std::move(options)), signal_(block_signals_into_fd()), follower_(FollowConfig{}) {
  if (const char* d = std::getenv("LIPPMANN_DEBUG"); d && *d == '1') set_log_threshold(LogLevel::debug);
  backend_.set_notifier(&notifier_);  // a GPU renderer built on the loop widens the watchdog
  cameras_ = std::make_unique<Cameras>(loop_, tag_source, tag_camera_retry);
  output_ = std::make_unique<Output>(loop_, tag_output, tag_output_retry);
  output_->on_sink_change([this](bool closing) { sink_changed(closing); });

  config_required_ = options_.config_file.has_value();
  config_file_ = options_.config_file.value_or(kDefaultConfigFile);
  start_ns_ = now_ns();
  loader_ = std::make_unique<SceneLoader>();  // after the signals are blocked: its thread inherits the mask
  apply_config(load_config(config_file_, config_required_), true);
  follower_.restart(start_ns_);

  loop_.watch(signal_.get(), tag_signal);
  loop_.watch(tick_.fd(), tag_tick);
  tick_.arm(0.1, 0.1);
  loop_.watch(loader_->poll_fd(), tag_scene_loaded);
  loop_.watch(reload_timer_.fd(), tag_reload);

  const fs::path sock = config_.runtime_dir / "control.sock";
  try {
    control_ = std::make_unique<ControlServer>(sock, [this](const ControlRequest& r) { return on_control(r); });
    loop_.watch(control_->poll_fd(), tag_control);
  } catch (const std::exception& e) {
    log_warning(std::string("control socket disabled: ") + e.what());
  }
  try {
    devices_ = std::make_unique<drivers::DeviceMonitor>();
    loop_.watch(devices_->poll_fd(), tag_devices);
  } catch (const std::exception& e) {
    log_warning(std::string("no device events (devices that come back wait for the next retry): ") + e.what());
  }
  open_buttons();
  if (cameras_->open()) cameras_opened();
  update_state();
  log_info("running: scene " + scenes_.name() + ", cameras " + cameras_->describe() + ", output " +
           output_->describe() + (control_ ? ", control " + control_->path().string() : ""));
}

Daemon::~Daemon() = default;

// ---------------------------------------------------------------- the loop

int Daemon::run() {
  std::array<epoll_event, 16> events{};
  while (!stop_) {
    const int n = loop_.wait(events, 1000);
    bool source_ready = false;
    for (int i = 0; i < n && !stop_; ++i) dispatch(events[std::size_t(i)].data.u64, source_ready);
    // Both cameras may be ready in one wake-up: one poll serves them together.
    if (source_ready && !stop_) on_source_ready();
    update_state();
    if (stall_ms_ > 0) {
      // Test hook: the loop is stuck (no frames, no watchdog).
      std::this_thread::sleep_for(std::chrono::milliseconds(std::exchange(stall_ms_, 0)));
    }
  }
  output_->flush();
  write_status_file();
  notifier_.stopping();
  log_info("stopped after " + std::to_string(frames_presented_) + " frames");
  return 0;
}

void Daemon::dispatch(std::uint64_t tag, bool& source_ready) {
  switch (tag) {
    case tag_signal:
      on_signal();
      break;
    case tag_tick:
      on_tick();
      break;
    case tag_camera_retry:
      if (cameras_->on_retry_timer()) cameras_opened();
      break;
    case tag_control:
      if (control_) control_->serve_ready();
      break;
    case tag_buttons:
      on_buttons();
      break;
    case tag_devices:
      on_devices();
      break;
    case tag_source:
      source_ready = true;
      break;
    case tag_output:
      output_->handle_events();
      for (const FrameSink::Scanout& so : output_->take_scanouts())
        stats_.scanned_out(so.capture_ns, so.scanout_ns, scanout_backend_);
      // A frame held back while a flip was pending: the newest state, now.
      if (present_waiting_ && output_->ready()) present(*std::exchange(present_waiting_, std::nullopt));
      break;
    case tag_output_retry:
      output_->on_retry_timer();
      break;
    case tag_scene_loaded:
      on_scene_loaded();
      break;
    case tag_reload:
      on_reload_timer();
      break;
    default:
      break;
  }
}

void Daemon::on_signal() {
  signalfd_siginfo si{};
  while (::read(signal_.get(), &si, sizeof si) == ssize_t(sizeof si)) {
    if (si.ssi_signo == SIGHUP) {
      ++sighups_pending_;
    } else {
      log_info("signal " + signal_text(int(si.ssi_signo)) + ": stopping");
      stop_ = true;
    }
  }
  // SIGHUPs are coalesced: the first reloads soon, those that follow within
  // kMinReloadInterval_s of a reload are one more reload at its end (a storm
  // of them costs one reload a second, not one each).
  if (sighups_pending_ > 0 && !reload_pending_ && !stop_) {
    reload_pending_ = true;
    const double since_s = double(now_ns() - last_reload_ns_) * 1e-9;
    reload_timer_.arm(std::max(0.01, kMinReloadInterval_s - since_s));
  }
}

void Daemon::on_reload_timer() {
  if (!reload_timer_.consume() || !reload_pending_) return;
  reload_pending_ = false;
  const int n = std::exchange(sighups_pending_, 0);
  log_info("SIGHUP" + (n > 1 ? " (" + std::to_string(n) + " coalesced)" : std::string()) + ": reloading " +
           config_file_.string());
  reload_config();
}

void Daemon::on_tick() {
  if (!tick_.consume()) return;
  const std::int64_t now = now_ns();
  // No pairs arrive while degraded: the scene is still shown (held or gone
  // home), at a low rate, so the output and the watchdog see a live loop.
  if (state() == DaemonState::degraded) {
    if (const auto home = follower_.idle(now); home && !alignment_.on()) scenes_.move_layer_to(*home);
    if (double(now - last_present_ns_) * 1e-9 >= 1.0 / config_.output.degraded_fps) present({});
  }
  if (session_ && !cameras_->is_open()) end_calibration("calibration aborted: no cameras", false);
  const bool loop_was_blocked = now - std::exchange(last_tick_ns_, now) > 500'000'000;  // ticks are 100 ms apart
  if (cameras_->check_stall(now, loop_was_blocked)) cameras_gone(cameras_->error());
  if (now - last_status_ns_ >= 1'000'000'000) {
    last_status_ns_ = now;
    char buf[64];
    static_cast<void>(std::snprintf(buf, sizeof buf, "%.1f fps", stats_.fps()));  // fits: a frame rate
    const DaemonState s = state();
    notifier_.status(to_string(s) + ", " + buf + ", scene " + scenes_.name() +
                     (s == DaemonState::degraded ? ", " + degraded_reason() : ""));
    write_status_file();
  }
}

void Daemon::on_source_ready() {
  const std::int64_t t0 = now_ns();
  const SourceEvent ev = cameras_->poll();
  if (ev.kind == SourceEvent::Kind::lost) cameras_gone(ev.message);
  if (ev.kind != SourceEvent::Kind::pair) return;
  stats_.pair_taken(us_between(t0, now_ns()), ev.synthesis_us);
  on_pair(ev);
}

void Daemon::on_pair(const SourceEvent& ev) {
  ++pairs_;
  superseded_ += ev.superseded;
  truth_display_mm_ = ev.truth_display_mm;
  StageTimes times;
  times.capture_ns = std::min(ev.pair.left.timestamp_ns, ev.pair.right.timestamp_ns);
  const PairViews views = pair_views(ev.pair);
  const std::int64_t t0 = now_ns();
  const vision::StereoResult r = tracker_->track(views.left, views.right);
  const std::int64_t t1 = now_ns();
  track_status_ = vision::to_string(r.status);
  if (r.status != vision::TrackStatus::ok) ++rejected_[track_status_];
  std::optional<Vec3> tip;
  if (r.status == vision::TrackStatus::ok && r.tip_mm) tip = *r.tip_mm;
  tip_rig_mm_ = tip;
  if (session_) {
    tip_display_mm_ = tip ? std::optional<Vec3>(calibration_.transform.apply(*tip)) : std::nullopt;
    on_calibration_event(int(session_->feed(r, views.left, views.right, t1)));
  } else {
    const Follower::Step step = follower_.feed(tip, calibration_.transform, double(times.capture_ns) * 1e-9, t1);
    tip_display_mm_ = step.tip_display_mm;
    if (step.target_mm && !alignment_.on()) scenes_.move_layer_to(*step.target_mm);  // aligning: nothing moves
    if (step.verdict == Follower::Verdict::outside_volume) ++rejected_["outside_display_volume"];
    if (step.verdict == Follower::Verdict::entering) ++rejected_["entering"];
  }
  const std::int64_t t2 = now_ns();
  times.track_us = us_between(t0, t1);
  times.follow_us = us_between(t1, t2);
  present(times);
}

void Daemon::open_buttons() {
  if (config_.buttons.chip.empty()) return;
  try {
    buttons_ = std::make_unique<drivers::GpioButtons>(buttons_config(config_.buttons));
    loop_.watch(buttons_->poll_fd(), tag_buttons);
    log_info("buttons on " + buttons_->chip_name());
  } catch (const std::exception& e) {
    log_warning(std::string("running without buttons: ") + e.what());
  }
}

void Daemon::on_buttons() {
  if (!buttons_) return;
  for (const drivers::ButtonEvent& e : buttons_->read()) on_button(e.name, e.press);
}

void Daemon::on_button(const std::string& name, const drivers::Press& press) {
  const bool long_press = press.kind == drivers::PressKind::Long;
  log_info("button " + name + (long_press ? " (long press)" : ""));
  std::pair<bool, std::string> r{true, ""};
  if (name == "next_scene")
    r = execute(long_press ? Command::align_toggle : Command::next_scene);
  else if (name == "recalibrate")
    r = execute(Command::recalibrate);
  if (!r.first) log_warning("button " + name + ": " + r.second);
}

void Daemon::on_devices() {
  if (!devices_) return;
  // A device that appeared may be what a retry waits for.
  for (const drivers::DeviceEvent& e : devices_->read()) {
    log(LogLevel::debug, "uevent: " + e.action + " " + e.subsystem + " " + e.devname);
    if (e.action != "add" && e.action != "bind") continue;
    const std::string what = e.subsystem + " " + (e.devname.empty() ? std::string("device") : e.devname);
    if (e.subsystem == "video4linux" || e.subsystem == "media") {
      cameras_->device_added(what);
    } else if (e.subsystem == "drm") {
      output_->device_added(what);
    } else if (e.subsystem == "gpio" && !buttons_ && !config_.buttons.chip.empty()) {
      log_info("device added (" + what + "): opening the buttons");
      open_buttons();
    }
  }
}

void Daemon::cameras_opened() {
  tracker_->reset();
  follower_.reset_filter();
}

void Daemon::cameras_gone(const std::string& why) {
  (void)why;
  if (session_) end_calibration("calibration aborted: a camera went away", false);
}

// ---------------------------------------------------------------- commands

std::pair<bool, std::string> Daemon::execute(Command c) {
  switch (c) {
    case Command::next_scene: {
      if (session_) return {false, "calibrating: finish or wait for the calibration first"};
      // Pressed again while one loads: the one after that.
      const bool busy = loader_->busy();
      request_scene(busy ? requested_library_ : scenes_.library_ptr(), (busy ? requested_start_ : scenes_.index()) + 1);
      return {true, "loading the next scene"};
    }
    case Command::align_toggle:
      return align(AlignRequest{});
    case Command::recalibrate:
      if (session_) return {false, "already calibrating"};
      if (alignment_.on()) return {false, "align mode is on: `align off` (or a long press of next-scene) first"};
      if (!cameras_->is_open()) return {false, "cannot calibrate without cameras (" + cameras_->error() + ")"};
      start_calibration();
      return {true, "calibration started: touch each marker"};
  }
  return {false, "unknown command"};
}

std::pair<bool, std::string> Daemon::align(const AlignRequest& r) {
  const bool turns_on =
      r.action == AlignRequest::Action::on || (r.action == AlignRequest::Action::toggle && !alignment_.on());
  if (session_ && turns_on) return {false, "calibrating: finish or wait for the calibration first"};
  const Alignment::Outcome o = alignment_.handle(r, scenes_.nominal_display(), scenes_.effects().viewer_distance);
  follow_registration();
  if (o.ok) present({});  // the panel changes now, pairs or not
  return {o.ok, o.message};
}

void Daemon::follow_registration() {
  if (alignment_.on()) return;  // the pattern is on show: the scene follows when the mode goes off
  const bool busy = loader_->busy();
  const std::shared_ptr<const SceneLibrary>& lib = busy ? requested_library_ : scenes_.library_ptr();
  if (!lib || lib->registration() == alignment_.active()) return;
  log_info("the scene follows the registration in effect: reloading it");
  request_scene(lib->with_registration(alignment_.active()), busy ? requested_start_ : scenes_.index());
}

ControlReply Daemon::on_control(const ControlRequest& request) {
  ControlReply reply;
  const std::string& verb = request.verb;
  const std::string& arg = request.arg;
  auto result = [&](std::pair<bool, std::string> r) {
    return json_text(json{{"ok", r.first}, {r.first ? "message" : "error", r.second}});
  };
  if (verb == "status") {
    json s = status();
    s["ok"] = true;
    reply.json = json_text(s);
  } else if (verb == "reload") {
    // What the unit's ExecReload asks for (`lippmannd --reload`): the same
    // reload as SIGHUP, answered when it is done, so that `systemctl reload`
    // fails, with the reason, when the configuration is refused.
    log_info("reload asked for over the control socket: reloading " + config_file_.string());
    reload_config();
    reply.json = reload_error_.empty()
                     ? result({true, "configuration reloaded (generation " + std::to_string(config_generation_) + ")"})
                     : result({false, "the previous configuration stays in force: " + reload_error_});
  } else if (verb == "next-scene") {
    reply.json = result(execute(Command::next_scene));
  } else if (verb == "recalibrate") {
    reply.json = result(execute(Command::recalibrate));
  } else if (verb == "align") {
    std::string error;
    const std::optional<AlignRequest> a = parse_align(arg, error);
    reply.json = a ? result(align(*a)) : result({false, error});
  } else if (verb == "screenshot") {
    // Encoding takes the loop some milliseconds: a storm of screenshot
    // requests gets the same PNG for up to a second (one encode a second at most).
    const std::int64_t now = now_ns();
    if (screenshot_.png.empty() || now - screenshot_.made_ns >= 1'000'000'000) {
      // What the panel shows (a GPU sink: through the writeback connector);
      // a GPU sink without one: the scene drawn offscreen and read back now,
      // only because a screenshot was asked for.
      const render::ImageRGBA8& on_panel = output_->sink().shown();
      if (on_panel.empty() && !session_ && !alignment_.on()) draw_scene(0, false);
      const render::ImageRGBA8& f = on_panel.empty() ? current_frame() : on_panel;
      const std::vector<std::uint8_t> png = formats::encode_png(f);
      screenshot_ = {.png = std::string(png.begin(), png.end()),
                     .frame = frames_presented_,
                     .width = f.width,
                     .height = f.height,
                     .made_ns = now};
    }
    reply.payload = screenshot_.png;
    reply.json = json_text(json{{"ok", true},
                                {"png_bytes", screenshot_.png.size()},
                                {"frame", screenshot_.frame},
                                {"width", screenshot_.width},
                                {"height", screenshot_.height},
                                {"layer_mm", vec_json(scenes_.layer_mm())},
                                {"truth_display_mm", vec_json(truth_display_mm_)}});
  } else if (verb == "test-camera-loss" && config_.test.hooks) {
    // Test hook (the soak): the cameras fail as a pulled USB cable makes them.
    if (!cameras_->is_open()) return {result({false, "the cameras are not open"}), {}};
    cameras_->lost("test: camera loss injected");
    cameras_gone(cameras_->error());
    reply.json = result({true, "cameras lost; they come back at the next retry"});
  } else if (verb == "test-button" && config_.test.hooks) {
    // Test hook: a press as the GPIO driver reports it ("next_scene long").
    const auto space = arg.find(' ');
    const std::string name = arg.substr(0, space), kind = space == std::string::npos ? "" : arg.substr(space + 1);
    if ((name != "next_scene" && name != "recalibrate") || (kind != "short" && kind != "long"))
      return {result({false, "test-button NAME short|long, NAME next_scene or recalibrate"}), {}};
    on_button(name, drivers::Press{.kind = kind == "long" ? drivers::PressKind::Long : drivers::PressKind::Short});
    reply.json = result({true, "pressed " + name + " (" + kind + ")"});
  } else if (verb == "test-stall" && config_.test.hooks) {
    stall_ms_ = int(std::clamp(std::strtol(arg.c_str(), nullptr, 10), 0L, 60000L));
    reply.json = result({true, "stalling the loop for " + std::to_string(stall_ms_) + " ms"});
  } else {
    reply.json = result(
        {false, "unknown request \"" + verb + "\" (status, reload, next-scene, recalibrate, align, screenshot)"});
  }
  return reply;
}

// ---------------------------------------------------------------- frames and state

const render::ImageRGBA8& Daemon::current_frame() const {
  if (session_) return session_->frame();
  return alignment_.on() ? alignment_.frame() : scenes_.frame();
}

bool Daemon::draw_scene(std::int64_t capture_ns, bool to_sink) {
  try {
    if (backend_.forced_draw_failure(frames_presented_))
      throw render::gpu::GpuError("LIPPMANN_TEST_GPU_FAIL=draw (test hook): the GPU context is lost");
    if (to_sink && output_->present_drawn(scenes_.renderer(), capture_ns)) return true;
    scenes_.sync_frame();
  } catch (const render::gpu::GpuError& e) {
    backend_.gpu_failed(e.what());
    scenes_.renew_renderer(backend_, pool_->parallel_for());
    // The panel's own context may be the one lost: the CPU's frames go
    // through dumb buffers from now on.
    if (output_->gpu_context()) open_output();
  }
  return false;
}

void Daemon::open_output() {
  const bool gpu_scanout =
      config_.render.backend != RenderConfig::Backend::cpu && !backend_.failed() && !backend_.forced_context_failure();
  output_->open(config_.output, gpu_scanout, config_.retry_initial_s, config_.retry_max_s);
}

void Daemon::present(const StageTimes& times) {
  if (!output_->ready()) {
    // A flip is pending: a frame drawn now would never be shown. The newest
    // state is drawn when the flip completes (tag_output).
    present_waiting_ = times;
    return;
  }
  const std::int64_t t0 = now_ns();
  const bool scene = !session_ && !alignment_.on();
  const bool drawn = scene && draw_scene(times.capture_ns, true);
  if (!drawn) output_->note_capture(times.capture_ns);
  if (!drawn && !output_->present(current_frame(), frames_presented_ + 1)) return;
  const std::int64_t t1 = now_ns();
  ++frames_presented_;
  last_present_ns_ = t1;
  scanout_backend_ = scene ? scenes_.renderer().backend() : "cpu";
  stats_.presented(times, t0, t1, scanout_backend_);
  if (!ready_sent_) {
    ready_sent_ = true;
    notifier_.ready();
    log_info("first frame presented: ready");
  }
  // Liveness is told from here only: a loop that stops presenting stops the kicks.
  notifier_.watchdog_kick(t1);
  output_->log_frame({{"frame", frames_presented_},
                      {"t_s", double(t1 - start_ns_) * 1e-9},
                      {"state", to_string(state())},
                      {"track", track_status_},
                      {"tip_display_mm", vec_json(tip_display_mm_)},
                      {"layer_mm", scenes_.has_interactive() ? vec_json(scenes_.layer_mm()) : json(nullptr)},
                      {"truth_display_mm", vec_json(truth_display_mm_)}});
  if (options_.max_frames > 0 && frames_presented_ >= options_.max_frames) stop_ = true;
}

StateFacts Daemon::facts() const {
  return {.cameras = cameras_->is_open(),
          .output_failed = output_->failed(),
          .calibrating = session_ != nullptr,
          .presented = frames_presented_ > 0,
          .hand = follower_.hand()};
}

std::string Daemon::degraded_reason() const {
  std::string r = cameras_->is_open() ? "" : cameras_->error();
  if (output_->failed()) r += (r.empty() ? "" : "; ") + output_->error();
  return r;
}

void Daemon::update_state() {
  const DaemonState s = state();
  if (s == logged_state_) return;
  log_info("state " + to_string(logged_state_) + " -> " + to_string(s) +
           (s == DaemonState::degraded ? " (" + degraded_reason() + ")" : ""));
  logged_state_ = s;
  notifier_.status(to_string(s));
}

void Daemon::write_status_file() const {
  if (!output_->writes_dir()) return;
  try {
    formats::write_file_atomically(config_.output.dir / "status.json", json_text(status(), 2) + "\n");
  } catch (const std::exception& e) {
    log_warning(std::string("status file: ") + e.what());
  }
}

}  // namespace lippmann::daemon

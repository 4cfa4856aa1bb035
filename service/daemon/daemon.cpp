#include "service/daemon/daemon.h"

#include <sys/resource.h>

#include <charconv>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/clock.h"
#include "formats/calibration_file.h"
#include "formats/registration_file.h"
#include "formats/rig_file.h"
#include "service/control/socket_address.h"
#include "service/daemon/build_info.h"
#include "service/daemon/control_socket.h"
#include "service/daemon/log.h"
#include "service/daemon/memory_limit.h"
#include "service/daemon/slot_report.h"
#include "service/daemon/status_json.h"
#include "service/thread_pool.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;
using nlohmann::json;
using vision::Vec3;

namespace {

std::int64_t now_ns() {
  return common::monotonic_now_ns();
}
double us_between(std::int64_t a, std::int64_t b) {
  return double(b - a) * 1e-3;
}

// Each camera's room model as the control policy sees it: without a room
// model (background off), a room that is always known and never changes.
std::array<RoomState, 2> room_states(const vision::StereoTracker& t) {
  std::array<RoomState, 2> rooms{};
  for (int side = 0; side < 2; ++side) {
    if (!t.config().background.enabled) {
      rooms[side] = {true, 0};
      continue;
    }
    const vision::BackgroundModel& b = t.background(side);
    rooms[side] = {b.established(), b.relearned()};
  }
  return rooms;
}

// User + system CPU time of the whole process (every thread): with frames,
// the CPU a frame costs, and so what is left for the tracker.
double process_cpu_s() {
  rusage u{};
  if (::getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  auto s = [](const timeval& t) { return double(t.tv_sec) + double(t.tv_usec) * 1e-6; };
  return s(u.ru_utime) + s(u.ru_stime);
}

}  // namespace

Daemon::Daemon(DaemonOptions options)
    : options_(std::move(options)),
      signals_(loop_, {.stop =
                           [this](const std::string& what) {
                             log_info("signal " + what + ": stopping");
                             loop_.stop();
                           },
                       .hangup = [this] { reloads_.request(); }}),
      tick_watch_(loop_.add_timer(tick_, [this] { on_tick(); })),
      calibration_(tracking_, {.marker_shown =
                                   [this](std::optional<Vec3> m) {
                                     if (SimulationProbe* p = cameras_.simulation()) p->marker_shown(m);
                                   },
                               .skin_renewed = [this] { follower_.reset_filter(); },
                               .ended = [this] { follower_.restart(now_ns()); }}),
      follower_(FollowConfig{}),
      presenter_(loop_, &notifier_, hooks_,
                 {.scanned_out =
                      [this](const Scanout& s, std::int64_t photon_ns, const std::string& backend) {
                        stats_.scanned_out(s.capture_ns, s.scanout_ns, backend);
                        stats_.photon(s.capture_ns, s.scanout_ns, photon_ns);
                      },
                  .ready =
                      [this] {
                        // A frame held back while a flip was pending: the newest state, now.
                        if (present_waiting_) present(*std::exchange(present_waiting_, std::nullopt));
                      }}),
      scenes_(loop_, presenter_, [this] { on_scene_shown(); }),
      cameras_(loop_,
               {.pair = [this](const SourceEvent& ev, double poll_us) { on_pair(ev, poll_us); },
                .opened =
                    [this] {
                      tracking_.reset();
                      follower_.reset_filter();
                    },
                .gone = [this](const std::string&) { calibration_.abort("calibration aborted: a camera went away"); }}),
      buttons_(loop_, [this](const std::string& name, const drivers::Press& p) { on_button(name, p); }),
      reloads_(loop_, [this](const std::string& why) { reload(why); }) {
  if (const char* d = std::getenv("LIPPMANN_DEBUG"); d && *d == '1') set_log_threshold(LogLevel::debug);
  log_info(build_summary());
  config_required_ = options_.config_file.has_value();
  config_file_ = options_.config_file.value_or(kDefaultConfigFile);
  start_ns_ = now_ns();
  apply_config(load_config(config_file_, config_required_), true);
  follower_.restart(start_ns_);
  tick_.arm(0.1, 0.1);
  loop_.add_after_batch([this] {
    update_state();
    hooks_.after_batch();
  });

  bind_verbs();
  const fs::path sock = config_.runtime_dir / "control.sock";
  try {
    control_ = std::make_unique<ControlServer>(
        sock, [this](const ControlRequest& r) { return router_.route(r); }, ControlLimits{}, admin_socket_beside(sock));
    if (!control_->admin_error().empty())
      log_warning("admin socket disabled (control.sock alone): " + control_->admin_error());
    control_watch_ = loop_.add_fd(control_->poll_fd(), [this] { control_->serve_ready(); });
  } catch (const std::exception& e) {
    log_warning(std::string("control socket disabled: ") + e.what());
  }
  devices_ = std::make_unique<DeviceEvents>(
      loop_, DeviceAdded{.camera = [this](const std::string& what) { cameras_.device_added(what); },
                         .display = [this](const std::string& what) { presenter_.output().device_added(what); },
                         .gpio = [this](const std::string& what) { buttons_.device_added(what); }});
  buttons_.open(config_.buttons);
  cameras_.open();
  update_state();
  log_info("running: scene " + scenes_.name() + ", cameras " + cameras_.describe() + ", output " +
           presenter_.output().describe() +
           (control_ ? ", control " + control_->path().string() +
                           (control_->admin_path().empty() ? "" : " and " + control_->admin_path().string())
                     : ""));
}

Daemon::~Daemon() = default;

int Daemon::run() {
  loop_.run();
  presenter_.output().flush();
  write_status_file();
  notifier_.stopping();
  log_info("stopped after " + std::to_string(presenter_.frames()) + " frames");
  return 0;
}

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
  std::string rig_text;  // what the tracker is made from, to tell a reload that changed it
  if (!next.rig_file.empty()) {
    // Read before it is loaded: a file replaced in between is then told as
    // changed by the next reload, never kept stale.
    std::ifstream in(next.rig_file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    rig_text = bytes.str();
    const formats::RigFile rf = formats::load_rig_file(next.rig_file);
    rig = rf.rig;
    tracker_config = rf.tracker;
  }
  if (first) alignment_.load(formats::registration_path(next.state_dir));  // never throws
  // What a scene may hold: read each time, the unit's MemoryMax= may have
  // been changed with a daemon-reload (systemctl set-property).
  const MemoryLimit memory = current_memory_limit();
  next.scene_limits.memory_limit = memory.bytes;
  next.scene_limits.count_gpu = next.render.backend != RenderConfig::Backend::cpu;
  if (first || memory.bytes != config_.scene_limits.memory_limit)
    log_info("memory: " +
             (memory.bytes ? std::to_string(memory.bytes >> 20) + " MiB (" + memory.source + ")"
                           : std::string("no limit known")) +
             "; a scene may hold " +
             std::to_string(
                 formats::scene_byte_budget(next.scene_limits, next.display.value_or(render::DisplayParams{})) >> 20) +
             " MiB");
  auto library =
      std::make_shared<const SceneLibrary>(next.scenes_dir, next.display, next.scene_limits, alignment_.active());

  const ReloadPlan plan = plan_reload(config_, next, first);
  const std::string current_scene = first ? next.initial_scene : scenes_.name();
  config_ = std::move(next);
  ++config_generation_;
  if (first) {
    // Temporaries a killed predecessor left (its atomic saves): removed
    // before anything is saved. A live writer's stay.
    for (const fs::path& f :
         {formats::calibration_path(config_.state_dir), formats::registration_path(config_.state_dir),
          config_.output.dir.empty() ? fs::path() : config_.output.dir / "status.json"})
      if (!f.empty())
        if (const std::size_t n = formats::remove_stale_temporaries(f))
          log_info("removed " + std::to_string(n) + " stale temporary file(s) of " + f.string());
    calibration_.load(config_.state_dir);
  }
  tracker_config.motion.model = config_.follow.skew_model;
  // A reload that changed nothing the tracker is made from (the rig file's
  // bytes, the skew model) keeps it: its learned room, its last tips and the
  // follower's filter (issue 26: one SIGHUP was 3 s of `learning`).
  const std::string tracker_identity =
      config_.rig_file.string() + '\n' + rig_text + "\nskew_model=" + std::to_string(int(config_.follow.skew_model));
  if (tracking_.configure(rig, tracker_config, !config_.rig_file.empty(), tracker_identity)) {
    tracking_.set_skin(calibration_.active_skin());
    if (!first) log_info("reload: the tracker is new (rig or tracking settings changed): the room is learned anew");
  }
  follower_.set_config(config_.follow);
  hooks_.configure(config_.test);
  router_.enable_test_verbs(hooks_.verbs());
  if (plan.new_thread_pool || !pool_) {
    pool_ = std::make_unique<service::ThreadPool>(config_.output.threads);
    presenter_.set_parallel(pool_->parallel_for());  // the old pool is gone; the next scene may take a while
  }
  cameras_.configure(config_, tracking_.rig(), start_ns_);
  presenter_.set_state_dir(config_.state_dir);
  presenter_.configure(config_.output, config_.render, config_.retry_initial_s, config_.retry_max_s, plan.reopen_output,
                       !first && plan.new_renderer);
  const auto idx = library->find(current_scene);
  if (!current_scene.empty() && !idx) log_warning("scene " + current_scene + " not found; starting with the first");
  if (first)
    scenes_.show_now(std::move(library), idx.value_or(0));
  else
    scenes_.request(std::move(library), idx.value_or(0));
  if (!first && plan.reopen_cameras) {
    cameras_.close("configuration changed");
    cameras_.open();
  }
}

void Daemon::reload(const std::string& why) {
  log_info(why + ": reloading " + config_file_.string());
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

// ---------------------------------------------------------------- events

void Daemon::on_tick() {
  const std::int64_t now = now_ns();
  // No pairs arrive while degraded: the scene is still shown (held or gone
  // home), at a low rate, so the output and the watchdog see a live loop.
  if (state() == DaemonState::degraded) {
    if (const auto home = follower_.idle(now); home && !alignment_.on()) scenes_.move_layer_to(*home);
    if (double(now - last_present_ns_) * 1e-9 >= 1.0 / config_.output.degraded_fps) present({});
  }
  if (!cameras_.is_open()) calibration_.abort("calibration aborted: no cameras");
  const bool loop_was_blocked = now - std::exchange(last_tick_ns_, now) > 500'000'000;  // ticks are 100 ms apart
  cameras_.check_stall(now, loop_was_blocked);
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

void Daemon::on_pair(const SourceEvent& ev, double poll_us) {
  const SimulationProbe* sim = cameras_.simulation();
  stats_.pair_taken(poll_us, sim ? sim->synthesis_us() : std::nullopt);
  StageTimes times;
  const std::int64_t t0 = now_ns();
  times.arrival_ns = t0;
  const vision::StereoResult r = tracking_.track(ev.pair, ev.superseded);
  cameras_.after_pair(room_states(tracking_.tracker()));
  const std::int64_t t1 = now_ns();
  times.capture_ns = r.tip_time_ns;
  const std::optional<Vec3>& tip = tracking_.tip_rig_mm();
  const calibration::RigToDisplay& to_display = calibration_.calibration().transform;
  if (calibration_.active()) {
    tracking_.set_tip_display_mm(tip ? std::optional<Vec3>(to_display.apply(*tip)) : std::nullopt);
    const PairViews views = pair_views(ev.pair);
    calibration_.feed(r, views.left, views.right, t1);
  } else {
    // The layer goes where the finger will be when this frame's light
    // leaves the panel (docs/latency.md).
    const Follower::Step step =
        follower_.feed(tip, to_display, r.tip_time_ns, presenter_.expected_photon_ns(now_ns()), t1);
    tracking_.set_tip_display_mm(step.tip_display_mm);
    if (step.target_mm && !alignment_.on()) scenes_.move_layer_to(*step.target_mm);  // aligning: nothing moves
    if (step.verdict == Follower::Verdict::outside_volume) tracking_.reject("outside_display_volume");
    if (step.verdict == Follower::Verdict::entering) tracking_.reject("entering");
  }
  times.track_us = us_between(t0, t1);
  times.follow_us = us_between(t1, now_ns());
  present(times);
}

void Daemon::on_scene_shown() {
  follower_.set_scene(scenes_.home_mm(), scenes_.half_width_mm(), scenes_.half_height_mm());
  if (alignment_.on()) alignment_.redraw(scenes_.nominal_display(), scenes_.effects().viewer_distance);
  const render::DisplayParams& d = scenes_.scene().display;
  if (const auto& m = presenter_.mode_px(); m && (m->first != d.panel_w_px || m->second != d.panel_h_px))
    log_warning("the panel's mode " + std::to_string(m->first) + "x" + std::to_string(m->second) +
                " differs from the display's " + std::to_string(d.panel_w_px) + "x" + std::to_string(d.panel_h_px) +
                " pixels: frames are centred, not scaled (set [display])");
}

void Daemon::on_button(const std::string& name, const drivers::Press& press) {
  const bool long_press = press.kind == drivers::PressKind::Long;
  log_info("button " + name + (long_press ? " (long press)" : ""));
  std::pair<bool, std::string> r{true, ""};
  if (name == "next_scene")
    r = long_press ? align(AlignRequest{}) : next_scene();
  else if (name == "recalibrate")
    r = recalibrate();
  if (!r.first) log_warning("button " + name + ": " + r.second);
}

// ---------------------------------------------------------------- commands

void Daemon::bind_verbs() {
  auto result = [](const std::pair<bool, std::string>& r) { return ok_reply(r.first, r.second); };
  router_.bind("status", [this](const std::string&) {
    json s = status();
    s["ok"] = true;
    return ControlReply{json_text(s), {}};
  });
  router_.bind("reload", [this](const std::string& arg) { return reload_verb(arg); });
  // Verbs that start work are rate limited (rate_limit.h); a request the
  // state refuses anyway (calibrating, already calibrating) starts nothing
  // and is answered at once.
  router_.bind("next-scene", [this, result](const std::string&) {
    if (calibration_.active()) return result(next_scene());
    if (const double wait = next_scene_limit_.take(now_ns()); wait > 0)
      return ControlReply{retry_reply("next-scene: at most two a second", wait, "next-scene"), {}};
    return result(next_scene());
  });
  router_.bind("recalibrate", [this, result](const std::string&) {
    if (calibration_.active() || alignment_.on() || !cameras_.is_open()) return result(recalibrate());
    if (const double wait = recalibrate_limit_.take(now_ns()); wait > 0)
      return ControlReply{retry_reply("recalibrate: at most one a second", wait, "recalibrate"), {}};
    return result(recalibrate());
  });
  router_.bind("align", [this, result](const std::string& arg) {
    std::string error;
    const std::optional<AlignRequest> a = parse_align(arg, error);
    return a ? result(align(*a)) : ok_reply(false, error);
  });
  router_.bind("screenshot", [this](const std::string&) { return screenshot(); });
  hooks_.bind_verbs(router_, cameras_,
                    [this](const std::string& name, const drivers::Press& p) { on_button(name, p); });
}

ControlReply Daemon::reload_verb(const std::string& arg) {
  // What the unit's ExecReload asks for (`lippmannd --reload`): the same
  // reload as SIGHUP, through the same coalescer, answered when it is done,
  // so that `systemctl reload` fails, with the reason, when the
  // configuration is refused. Within a second of the last reload the verb
  // schedules the coalesced one and is told to ask "reload since N" (N: the
  // reloads so far) after it: the retry is answered by the first reload that
  // began after the request, however many peers ask meanwhile, and a storm
  // of verbs costs one reload a second (issue 26).
  auto outcome = [this] {
    return reload_error_.empty()
               ? ok_reply(true, "configuration reloaded (generation " + std::to_string(config_generation_) + ")")
               : ok_reply(false, "the previous configuration stays in force: " + reload_error_);
  };
  std::optional<std::uint64_t> since;
  if (!arg.empty()) {
    std::uint64_t n = 0;
    const char* end = arg.data() + arg.size();
    if (arg.rfind("since ", 0) != 0 || std::from_chars(arg.data() + 6, end, n).ptr != end || arg.size() == 6)
      return ok_reply(false, "reload takes no argument, or \"since N\" (a retry)");
    since = n;
  }
  if (since && reloads_.reloads() > *since) return outcome();
  if (reloads_.due()) {
    reloads_.reload_now("the reload verb");
    return outcome();
  }
  const std::uint64_t n = since.value_or(reloads_.reloads());
  reloads_.request("the reload verb");
  return {retry_reply("a reload is due in " + std::to_string(int(reloads_.wait_s() * 1e3)) +
                          " ms (reloads are at most one a second)",
                      reloads_.wait_s() + 0.02, "reload since " + std::to_string(n)),
          {}};
}

std::pair<bool, std::string> Daemon::next_scene() {
  if (calibration_.active()) return {false, "calibrating: finish or wait for the calibration first"};
  scenes_.next();
  return {true, "loading the next scene"};
}

std::pair<bool, std::string> Daemon::recalibrate() {
  if (calibration_.active()) return {false, "already calibrating"};
  if (alignment_.on()) return {false, "align mode is on: `align off` (or a long press of next-scene) first"};
  if (!cameras_.is_open()) return {false, "cannot calibrate without cameras (" + cameras_.error() + ")"};
  calibration_.start(config_.calibration, scenes_.scene().display, pool_->parallel_for(), now_ns());
  return {true, "calibration started: touch each marker"};
}

std::pair<bool, std::string> Daemon::align(const AlignRequest& r) {
  const bool turns_on =
      r.action == AlignRequest::Action::on || (r.action == AlignRequest::Action::toggle && !alignment_.on());
  if (calibration_.active() && turns_on) return {false, "calibrating: finish or wait for the calibration first"};
  const Alignment::Outcome o = alignment_.handle(r, scenes_.nominal_display(), scenes_.effects().viewer_distance);
  // The scene on show follows the registration in effect, once the pattern is off.
  if (!alignment_.on()) scenes_.follow_registration(alignment_.active());
  if (o.ok) present({});  // the panel changes now, pairs or not
  return {o.ok, o.message};
}

ControlReply Daemon::screenshot() {
  const SimulationProbe* sim = cameras_.simulation();
  return screenshots_.reply(now_ns(), presenter_.frames(),
                            [this]() -> const render::ImageRGBA8& {
                              const bool scene = !calibration_.active() && !alignment_.on();
                              const render::ImageRGBA8& f = presenter_.screenshot(scene);
                              if (!f.empty()) return f;
                              return calibration_.active() ? calibration_.frame() : alignment_.frame();
                            },
                            {{"layer_mm", vec_json(scenes_.layer_mm())},
                             {"truth_display_mm", vec_json(sim ? sim->truth_display_mm() : std::nullopt)}});
}

// ---------------------------------------------------------------- frames and state

void Daemon::present(const StageTimes& times) {
  const std::int64_t t0 = now_ns();
  const bool scene = !calibration_.active() && !alignment_.on();
  const Presenter::Result r = scene                   ? presenter_.present_scene(times.capture_ns)
                              : calibration_.active() ? presenter_.present_image(calibration_.frame(), times.capture_ns)
                                                      : presenter_.present_image(alignment_.frame(), times.capture_ns);
  if (r == Presenter::Result::waiting) {
    // A flip is pending: a frame drawn now would never be shown. The newest
    // state is drawn when the flip completes (the presenter's ready event).
    present_waiting_ = times;
    return;
  }
  if (r != Presenter::Result::presented) return;
  const std::int64_t t1 = now_ns();
  last_present_ns_ = t1;
  stats_.presented(times, t0, t1, presenter_.last_backend());
  // Headless, the photon time is the present's; a panel's is known at its flip (scanned_out).
  const std::int64_t photon = presenter_.last_photon_ns();
  if (!presenter_.mode_px()) stats_.photon(times.capture_ns, t1, photon);
  if (!ready_sent_) {
    ready_sent_ = true;
    notifier_.ready();
    log_info("first frame presented: ready");
  }
  // Liveness is told from here only: a loop that stops presenting stops the kicks.
  notifier_.watchdog_kick(t1);
  const SimulationProbe* sim = cameras_.simulation();
  // The triangulated tip before the estimator, in the display frame.
  std::optional<Vec3> measured;
  if (tracking_.tip_rig_mm()) measured = calibration_.calibration().transform.apply(*tracking_.tip_rig_mm());
  presenter_.output().log_frame({{"frame", presenter_.frames()},
                                 {"t_s", double(t1 - start_ns_) * 1e-9},
                                 {"state", to_string(state())},
                                 {"track", tracking_.status()},
                                 {"tip_display_mm", vec_json(tracking_.tip_display_mm())},
                                 {"tip_measured_mm", vec_json(measured)},
                                 {"tip_t_s", double(tracking_.tip_time_ns() - start_ns_) * 1e-9},
                                 {"skew_ms", double(tracking_.skew_ns()) * 1e-6},
                                 {"compensated", tracking_.compensated()},
                                 {"layer_mm", scenes_.has_interactive() ? vec_json(scenes_.layer_mm()) : json(nullptr)},
                                 {"photon_t_s", double(photon - start_ns_) * 1e-9},
                                 {"truth_display_mm", vec_json(sim ? sim->truth_display_mm() : std::nullopt)},
                                 {"truth_photon_mm", vec_json(sim ? sim->truth_at(photon) : std::nullopt)}});
  if (options_.max_frames > 0 && presenter_.frames() >= options_.max_frames) loop_.stop();
}

StateFacts Daemon::facts() const {
  return {.cameras = cameras_.is_open(),
          .output_failed = presenter_.output().failed(),
          .calibrating = calibration_.active(),
          .presented = presenter_.frames() > 0,
          .hand = follower_.hand()};
}

std::string Daemon::degraded_reason() const {
  std::string r = cameras_.is_open() ? "" : cameras_.error();
  if (presenter_.output().failed()) r += (r.empty() ? "" : "; ") + presenter_.output().error();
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

json Daemon::status() const {
  const DaemonState s = state();
  const Output& out = presenter_.output();
  json j = {
      {"state", to_string(s)},
      {"fps", stats_.fps()},
      {"frames", presenter_.frames()},
      {"latency_ms", stats_.latency_report()},
      {"render", presenter_.report()},
      {"degraded", s == DaemonState::degraded ? json(degraded_reason()) : json(nullptr)},
      {"config",
       {{"generation", config_generation_},
        {"files",
         [&] {
           json f = json::array();
           for (const auto& p : config_.files) f.push_back(p.string());
           return f;
         }()},
        {"reload_error", reload_error_},
        {"reloads", reloads_.report()},
        {"idle_hold_s", config_.follow.idle_hold_s}}},
      {"registration", alignment_.report(scenes_.nominal_display())},
      {"output", out.describe()},
      {"output_dir_error", out.dir_error().empty() ? json(nullptr) : json(out.dir_error())},
      {"frame_files",
       [&] {
         const std::optional<FrameFiles> f = out.sink().frame_files();
         if (!f) return json(nullptr);
         return json{{"written", f->written},
                     {"skipped", f->skipped},
                     {"failed", f->failed},
                     {"last_error", f->last_error.empty() ? json(nullptr) : json(f->last_error)}};
       }()},
      {"uptime_s", double(now_ns() - start_ns_) * 1e-9},
      {"cpu_s", process_cpu_s()},
      {"build", build_report()},
      {"slots", read_slot_report(config_.slots_report.string())},
  };
  j.update(tracking_.report());
  j.update(calibration_.report());
  j.update(scenes_.report());
  if (control_) {
    const ControlCounters& c = control_->counters();
    j["control"] = {{"connections", control_->connections()},
                    {"served", c.served},
                    {"refused_busy", c.refused_busy},
                    {"bad_requests", c.bad_requests},
                    {"timed_out", c.timed_out},
                    {"disconnected", c.disconnected},
                    {"throttled", c.throttled},
                    {"rate_limited",
                     {{"next-scene", next_scene_limit_.refused()},
                      {"recalibrate", recalibrate_limit_.refused()},
                      {"screenshot", screenshots_.retries()}}},
                    {"screenshots_encoded_off_loop", screenshots_.encoded_off_loop()}};
  }
  j.update(cameras_.report());
  if (const SimulationProbe* sim = cameras_.simulation())
    j["simulated"] = {{"truth_display_mm", vec_json(sim->truth_display_mm())}};
  return j;
}

void Daemon::write_status_file() const {
  if (!presenter_.output().writes_dir()) return;
  try {
    formats::write_file_atomically(config_.output.dir / "status.json", json_text(status(), 2) + "\n");
  } catch (const std::exception& e) {
    log_warning(std::string("status file: ") + e.what());
  }
}

}  // namespace lippmann::daemon

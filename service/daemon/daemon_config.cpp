// The daemon's configuration at start and on SIGHUP: what a reload rebuilds
// (plan_reload), the scene shown, the tracker and its skin box.

#include "calibration/session.h"
#include "drivers/gpio_buttons.h"
#include "formats/calibration_file.h"
#include "formats/registration_file.h"
#include "formats/rig_file.h"
#include "service/daemon/daemon.h"
#include "service/daemon/log.h"
#include "service/thread_pool.h"

namespace lippmann::daemon {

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
  if (first) alignment_.load(formats::registration_path(next.state_dir));  // never throws
  auto library =
      std::make_shared<const SceneLibrary>(next.scenes_dir, next.display, next.scene_limits, alignment_.active());

  const ReloadPlan plan = plan_reload(config_, next, first);
  const std::string current_scene = first ? next.initial_scene : scenes_.name();
  config_ = std::move(next);
  ++config_generation_;
  if (first) {
    // Temporaries a killed predecessor left (its atomic saves): removed
    // before anything is saved. A live writer's stay.
    for (const std::filesystem::path& f :
         {formats::calibration_path(config_.state_dir), formats::registration_path(config_.state_dir),
          config_.output.dir.empty() ? std::filesystem::path() : config_.output.dir / "status.json"})
      if (!f.empty())
        if (const std::size_t n = formats::remove_stale_temporaries(f))
          log_info("removed " + std::to_string(n) + " stale temporary file(s) of " + f.string());
    calibration_ =
        formats::load_calibration_or_default(formats::calibration_path(config_.state_dir), calibration_warning_);
    if (!calibration_warning_.empty())
      log_warning(calibration_warning_);
    else
      log_info("calibration loaded from " + calibration_.source);
  }
  rig_ = rig;
  tracker_config_ = tracker_config;
  rebuild_tracker();
  follower_.set_config(config_.follow);
  if (plan.new_thread_pool || !pool_) {
    pool_ = std::make_unique<service::ThreadPool>(config_.output.threads);
    scenes_.set_parallel(pool_->parallel_for());  // the old pool is gone; the next scene may take a while
  }
  cameras_->configure(config_, rig_, start_ns_);

  // The output's sink changes call sink_changed(), which chooses the backend
  // again; a new [render] on the same sink chooses here.
  if (!first && plan.new_renderer) backend_.clear_failure();
  if (plan.reopen_output)
    open_output();
  else if (plan.new_renderer)
    sink_changed(false);
  const auto idx = library->find(current_scene);
  if (!current_scene.empty() && !idx) log_warning("scene " + current_scene + " not found; starting with the first");
  if (first) {
    scenes_.load_at(std::move(library), idx.value_or(0), pool_->parallel_for(), backend_);
    scene_shown();
  } else {
    request_scene(std::move(library), idx.value_or(0));
  }
  if (!first && plan.reopen_cameras) {
    cameras_->close("configuration changed");
    if (cameras_->open())
      cameras_opened();
    else
      cameras_gone(cameras_->error());
  }
}

void Daemon::sink_changed(bool closing) {
  if (closing) {
    // A GPU renderer drawing with the closing sink's context goes first.
    if (backend_.gpu() && backend_.context() == output_->gpu_context()) {
      backend_.choose(RenderConfig::Backend::cpu, nullptr);
      scenes_.renew_renderer(backend_, pool_ ? pool_->parallel_for() : common::ParallelFor{});
    }
    return;
  }
  backend_.choose(config_.render.backend, output_->gpu_context(), output_->gpu_note());
  scenes_.renew_renderer(backend_, pool_ ? pool_->parallel_for() : common::ParallelFor{});
}

void Daemon::reload_config() {
  last_reload_ns_ = drivers::monotonic_now_ns();  // SIGHUPs within a second of any reload wait for its end (on_signal)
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

void Daemon::request_scene(std::shared_ptr<const SceneLibrary> library, std::size_t start) {
  requested_library_ = library;
  requested_start_ = start;
  loader_->request(std::move(library), start);
}

void Daemon::on_scene_loaded() {
  std::optional<PreparedScene> p = loader_->take();
  if (!p) return;
  if (!loader_->busy()) requested_library_.reset();
  if (scenes_.show(std::move(*p), pool_->parallel_for(), backend_)) scene_shown();
}

void Daemon::scene_shown() {
  follower_.set_scene(scenes_.home_mm(), scenes_.half_width_mm(), scenes_.half_height_mm());
  if (alignment_.on()) alignment_.redraw(scenes_.nominal_display(), scenes_.effects().viewer_distance);
  const render::DisplayParams& d = scenes_.scene().display;
  if (const auto m = output_->sink().mode_px(); m && (m->first != d.panel_w_px || m->second != d.panel_h_px))
    log_warning("the panel's mode " + std::to_string(m->first) + "x" + std::to_string(m->second) +
                " differs from the display's " + std::to_string(d.panel_w_px) + "x" + std::to_string(d.panel_h_px) +
                " pixels: frames are centred, not scaled (set [display])");
}

vision::SkinParams Daemon::active_skin() const {
  // During a calibration a renewed box is tried before it is kept.
  if (session_)
    if (const auto renewed = session_->renewed_skin()) return *renewed;
  return formats::skin_with_calibration(tracker_config_.skin, calibration_);
}

void Daemon::rebuild_tracker() {
  vision::TrackerConfig c = tracker_config_;
  c.skin = active_skin();
  tracker_ = std::make_unique<vision::StereoTracker>(rig_, c);
}

}  // namespace lippmann::daemon

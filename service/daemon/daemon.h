#pragma once
// lippmannd's wiring (docs/daemon.md, docs/architecture.md "The daemon's
// parts"): it makes the parts, connects their events, and owns the
// configuration they are built from. Each part registers its own
// descriptors in the event loop (cameras, output, buttons, control socket,
// scene loader, reloads); per stereo pair the tracking pipeline tracks, then
// the follower moves the scene's layer (or the calibration takes the tip),
// then the presenter draws and shows the frame. The state is derived from
// the parts' facts after each batch of events (daemon_state.h); the status
// document is the parts' own reports put together (Daemon::status).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "drivers/press_detector.h"
#include "service/daemon/alignment.h"
#include "service/daemon/buttons.h"
#include "service/daemon/calibration_controller.h"
#include "service/daemon/cameras.h"
#include "service/daemon/command_router.h"
#include "service/daemon/config.h"
#include "service/daemon/daemon_state.h"
#include "service/daemon/device_events.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/follower.h"
#include "service/daemon/frame_stats.h"
#include "service/daemon/presenter.h"
#include "service/daemon/rate_limit.h"
#include "service/daemon/reload_coalescer.h"
#include "service/daemon/scene_player.h"
#include "service/daemon/screenshot_cache.h"
#include "service/daemon/sd_notify.h"
#include "service/daemon/signals.h"
#include "service/daemon/test_hooks.h"
#include "service/daemon/tracking_pipeline.h"

namespace lippmann::service {
class ThreadPool;
}

namespace lippmann::daemon {

class ControlServer;

struct DaemonOptions {
  std::optional<std::filesystem::path> config_file;  ///< none: /etc/lippmann/lippmann.toml if present
  bool simulate = false;                             ///< simulated cameras + headless output
  std::optional<std::filesystem::path> output_dir;   ///< headless output directory
  std::uint64_t max_frames = 0;                      ///< stop after this many presented frames (0 = never)
};

class Daemon {
 public:
  /// Loads the configuration, calibration and first scene, opens the output,
  /// the control socket, the buttons and the cameras (a camera that cannot be
  /// opened means degraded, not failure). Throws formats::InputError on a bad
  /// configuration, std::runtime_error when the daemon cannot run at all.
  explicit Daemon(DaemonOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Runs the loop until SIGTERM/SIGINT or max_frames. Returns the exit status.
  int run();

  /// The status document (`lippmann ctl status`, OUTPUT_DIR/status.json).
  nlohmann::json status() const;
  DaemonState state() const { return derive_state(facts()); }
  std::uint64_t frames_presented() const { return presenter_.frames(); }
  const DaemonConfig& config() const { return config_; }

 private:
  // configuration
  void apply_config(DaemonConfig next, bool first);
  void reload(const std::string& why);

  // what the parts tell
  void on_tick();
  void on_pair(const SourceEvent& ev, double poll_us);
  void on_scene_shown();
  void on_button(const std::string& name, const drivers::Press& press);
  void bind_verbs();

  // what the buttons and the control socket ask for: one code path for both
  ControlReply reload_verb(const std::string& arg);
  std::pair<bool, std::string> next_scene();
  std::pair<bool, std::string> recalibrate();
  std::pair<bool, std::string> align(const AlignRequest& r);
  ControlReply screenshot();

  /// Presents the scene (or the marker, or the pattern) for the pair
  /// captured at `times.capture_ns` (0: none); a frame refused while a flip
  /// is pending is presented when the flip completes.
  void present(const StageTimes& times);
  StateFacts facts() const;
  void update_state();
  std::string degraded_reason() const;
  void write_status_file() const;

  DaemonOptions options_;
  std::filesystem::path config_file_;
  bool config_required_ = false;
  DaemonConfig config_;
  int config_generation_ = 0;
  std::string reload_error_;

  Notifier notifier_;
  TestHooks hooks_;
  EventLoop loop_;
  // Before any part that starts a thread (the scene loader, the cameras, the
  // pool), so that every thread inherits the blocked signals.
  Signals signals_;
  std::unique_ptr<service::ThreadPool> pool_;
  Timer tick_;
  EventLoop::Watch tick_watch_;

  TrackingPipeline tracking_;
  CalibrationController calibration_;
  Follower follower_;
  Alignment alignment_;
  Presenter presenter_;
  ScenePlayer scenes_;
  Cameras cameras_;
  Buttons buttons_;
  ReloadCoalescer reloads_;
  RateLimit next_scene_limit_{0.5}, recalibrate_limit_{1.0};
  CommandRouter router_;
  ScreenshotCache screenshots_;
  std::unique_ptr<ControlServer> control_;
  EventLoop::Watch control_watch_;
  std::unique_ptr<DeviceEvents> devices_;  // after the parts it tells

  FrameStats stats_;
  std::optional<StageTimes> present_waiting_;  // refused while a flip was pending
  DaemonState logged_state_ = DaemonState::starting;
  bool ready_sent_ = false;
  std::int64_t start_ns_ = 0, last_present_ns_ = 0, last_status_ns_ = 0, last_tick_ns_ = 0;
};

}  // namespace lippmann::daemon

#pragma once
// lippmannd's core: the epoll loop and the dispatch. Every descriptor the
// loop waits on (signals, the tick, the cameras and their retry, the output
// and its retry, the buttons, device events, the control socket) is tagged;
// run() hands each event to the part that owns it. Per stereo pair: track,
// then follow the fingertip (Follower) or feed the calibration
// (CalibrationSession), then present. The state is derived from the parts'
// facts after each event (daemon_state.h); the status document is built
// from the parts' own reports (daemon_status.cpp). docs/daemon.md.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "drivers/press_detector.h"
#include "formats/calibration_file.h"
#include "service/daemon/alignment.h"
#include "service/daemon/cameras.h"
#include "service/daemon/config.h"
#include "service/daemon/daemon_state.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/follower.h"
#include "service/daemon/frame_stats.h"
#include "service/daemon/output.h"
#include "service/daemon/scene_loader.h"
#include "service/daemon/scene_player.h"
#include "service/daemon/sd_notify.h"
#include "vision/tracker.h"

namespace lippmann::calibration {
class CalibrationSession;
}
namespace lippmann::drivers {
class DeviceMonitor;
class GpioButtons;
}  // namespace lippmann::drivers
namespace lippmann::service {
class ThreadPool;
}

namespace lippmann::daemon {

class ControlServer;
struct ControlReply;
struct ControlRequest;

struct DaemonOptions {
  std::optional<std::filesystem::path> config_file;  ///< none: /etc/lippmann/lippmann.toml if present
  bool simulate = false;                             ///< simulated cameras + headless output
  std::optional<std::filesystem::path> output_dir;   ///< headless output directory
  std::uint64_t max_frames = 0;                      ///< stop after this many presented frames (0 = never)
};

/// What the buttons and the control socket can ask for: one code path for both.
/// align_toggle: a long press of the next-scene button, `lippmann ctl align`.
enum class Command { next_scene, recalibrate, align_toggle };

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

  /// Both the buttons and the control socket end here. Returns a message for the caller.
  std::pair<bool, std::string> execute(Command c);
  /// `align ARG` (docs/daemon.md, "Alignment"); Command::align_toggle is `align`.
  std::pair<bool, std::string> align(const AlignRequest& r);
  /// A button's press (the GPIO lines, or `test-button` in tests): next_scene
  /// short = next scene, long = align mode on/off; recalibrate = recalibrate.
  void on_button(const std::string& name, const drivers::Press& press);

  /// The status document (`lippmann ctl status`, OUTPUT_DIR/status.json).
  nlohmann::json status() const;
  DaemonState state() const { return derive_state(facts()); }
  std::uint64_t frames_presented() const { return frames_presented_; }
  const DaemonConfig& config() const { return config_; }

 private:
  // configuration and scenes
  void apply_config(DaemonConfig next, bool first);
  void reload_config();
  /// Hands the loader the library and start (the scene on show stays until it is ready).
  void request_scene(std::shared_ptr<const SceneLibrary> library, std::size_t start);
  void on_scene_loaded();
  /// What follows a new scene on show: the follower's bounds, the panel check.
  void scene_shown();
  void on_reload_timer();
  /// The scene on show follows the active registration: reloaded with it
  /// when they differ and the alignment pattern is not on show.
  void follow_registration();
  void rebuild_tracker();
  vision::SkinParams active_skin() const;

  // events
  void dispatch(std::uint64_t tag, bool& source_ready);
  void on_signal();
  void on_tick();
  void on_source_ready();
  void on_pair(const SourceEvent& ev);
  void open_buttons();
  void on_buttons();
  void on_devices();
  ControlReply on_control(const ControlRequest& request);
  void cameras_opened();
  void cameras_gone(const std::string& why);

  // calibration
  void start_calibration();
  void on_calibration_event(int event);
  void end_calibration(const std::string& message, bool ok);

  void present(const StageTimes& times);
  /// Opens the output as config_ asks: for the GPU's scanout unless the backend is the CPU or the GPU failed.
  void open_output();
  /// The output's sink is about to change (`closing`) or changed: the backend chosen again.
  void sink_changed(bool closing);
  /// The sink was not ready (a flip pending): presented when it is.
  std::optional<StageTimes> present_waiting_;
  /// Who drew the frame presented last (its scanout is counted for it).
  std::string scanout_backend_ = "cpu";
  /// Draws the scene: straight into the sink when `to_sink` and it can (the
  /// GPU on the panel: true), else brings frame() up to date (false). A GPU
  /// failure leaves the CPU drawing.
  bool draw_scene(std::int64_t capture_ns, bool to_sink);
  const render::ImageRGBA8& current_frame() const;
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
  std::unique_ptr<service::ThreadPool> pool_;

  EventLoop loop_;
  Timer tick_;
  drivers::UniqueFd signal_;
  std::unique_ptr<Cameras> cameras_;
  std::unique_ptr<Output> output_;
  std::unique_ptr<ControlServer> control_;
  std::unique_ptr<drivers::GpioButtons> buttons_;
  std::unique_ptr<drivers::DeviceMonitor> devices_;  // uevents: a device came back

  RenderBackend backend_;  // before scenes_: a GPU renderer on show needs its context
  ScenePlayer scenes_;
  std::unique_ptr<SceneLoader> loader_;
  std::shared_ptr<const SceneLibrary> requested_library_;  // the newest request's, while the loader is busy
  std::size_t requested_start_ = 0;
  struct Screenshot {
    std::string png;
    std::uint64_t frame = 0;
    int width = 0, height = 0;
    std::int64_t made_ns = 0;
  } screenshot_;        // the last one encoded, served again for a second
  Timer reload_timer_;  // SIGHUPs are coalesced: at most one reload a second
  bool reload_pending_ = false;
  int sighups_pending_ = 0;
  std::int64_t last_reload_ns_ = 0;
  Follower follower_;
  Alignment alignment_;

  // tracking
  vision::Rig rig_;
  vision::TrackerConfig tracker_config_;  // the rig file's; the skin box is active_skin()
  std::unique_ptr<vision::StereoTracker> tracker_;
  std::optional<vision::Vec3> tip_rig_mm_, tip_display_mm_, truth_display_mm_;
  std::string track_status_ = "none";
  /// Pairs whose tip moved nothing, by reason: the tracker's status, or the
  /// follower's (outside_display_volume, entering).
  std::map<std::string, std::uint64_t> rejected_;

  // calibration
  formats::Calibration calibration_;
  std::string calibration_warning_, calibration_message_;
  std::unique_ptr<calibration::CalibrationSession> session_;

  DaemonState logged_state_ = DaemonState::starting;
  bool ready_sent_ = false, stop_ = false;
  int stall_ms_ = 0;  // test hook (control.test_commands)
  std::int64_t start_ns_ = 0, last_present_ns_ = 0, last_status_ns_ = 0, last_tick_ns_ = 0;
  std::uint64_t frames_presented_ = 0, pairs_ = 0, superseded_ = 0;
  FrameStats stats_;
};

}  // namespace lippmann::daemon

#pragma once
// lippmannd's core: one epoll loop over the stereo source, the output, the
// buttons, signals (signalfd), timers (timerfd) and the control socket, and
// the state machine around it (starting, tracking, idle, calibrating,
// degraded). Per stereo pair: track, map rig -> display with the persisted
// calibration, move the interactive layer, render, present. docs/daemon.md.

#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "drivers/unique_fd.h"
#include "render/cpu_renderer.h"
#include "formats/calibration_file.h"
#include "service/daemon/config.h"
#include "service/daemon/latency_stats.h"
#include "service/daemon/sd_notify.h"
#include "formats/scene_file.h"
#include "vision/one_euro.h"
#include "vision/skin_fit.h"
#include "vision/tracker.h"

namespace lippmann::calibration {
class CalibrationProcedure;
}
namespace lippmann::drivers {
class DeviceMonitor;
class GpioButtons;
}
namespace lippmann::service {
class ThreadPool;
}

namespace lippmann::daemon {


class ControlServer;
class FrameSink;
class SceneLibrary;
class SimulatedStereo;
class StereoSource;
struct ControlReply;
struct SourceEvent;

enum class DaemonState { starting, tracking, idle, calibrating, degraded };
std::string to_string(DaemonState s);

struct DaemonOptions {
  std::optional<std::filesystem::path> config_file;  ///< none: /etc/lippmann/lippmann.toml if present
  bool simulate = false;                             ///< simulated cameras + headless output
  std::optional<std::filesystem::path> output_dir;   ///< headless output directory
  std::uint64_t max_frames = 0;                      ///< stop after this many presented frames (0 = never)
};

/// What the buttons and the control socket can ask for: one code path for both.
enum class Command { next_scene, recalibrate };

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

  nlohmann::json status() const;
  DaemonState state() const { return state_; }
  std::uint64_t frames_presented() const { return frames_presented_; }
  const DaemonConfig& config() const { return config_; }

 private:
  void load_scene_at(std::size_t start);
  void open_source();
  void close_source(const std::string& reason);
  void source_lost(const std::string& why);
  void open_buttons();
  void open_output(bool retrying);
  void set_sink(std::unique_ptr<FrameSink> sink);
  void output_failed(const std::string& what);
  std::string degraded_reason() const;
  void reload_config();
  void apply_config(DaemonConfig next, bool first);

  void on_source_ready();
  void on_pair(SourceEvent& ev, double poll_us);
  void follow(std::optional<vision::Vec3> tip_rig_mm, std::int64_t capture_ns, std::int64_t now_ns);
  void calibrate_step(std::optional<vision::Vec3> tip_rig_mm, std::int64_t now_ns);
  void start_calibration();
  void end_calibration(const std::string& message, bool ok);
  void move_layer_to(vision::Vec3 target);
  vision::SkinParams active_skin() const;
  bool skin_renewed() const;
  void rebuild_tracker();
  void skin_sampled();
  void present(std::int64_t capture_ns, std::int64_t frame_start_ns, double track_us, double render_us);
  void on_tick();
  void on_signal();
  void on_buttons();
  void on_devices();
  ControlReply on_control(const std::string& request);
  void set_state(DaemonState s);
  void write_status_file();
  void watch(int fd, std::uint64_t tag);
  void unwatch(int fd);
  double fps() const;
  const render::ImageRGBA8& current_frame() const;

  DaemonOptions options_;
  std::filesystem::path config_file_;
  bool config_required_ = false;
  DaemonConfig config_;
  int config_generation_ = 0;
  std::string reload_error_;
  Notifier notifier_;
  std::unique_ptr<service::ThreadPool> pool_;

  // scene and renderer
  std::unique_ptr<SceneLibrary> scenes_;
  std::size_t scene_index_ = 0;
  formats::LoadedScene scene_;
  std::unique_ptr<render::CpuRenderer> renderer_;
  int interactive_ = -1;
  vision::Vec3 home_mm_, layer_mm_;
  std::vector<std::string> scene_errors_;

  // tracking
  vision::Rig rig_;
  vision::TrackerConfig tracker_config_;  // the rig file's; the skin box is active_skin()
  std::unique_ptr<vision::StereoTracker> tracker_;
  vision::OneEuroFilter3 filter_;
  std::optional<vision::Vec3> tip_rig_mm_, tip_display_mm_, truth_display_mm_;
  std::string track_status_ = "none";
  std::int64_t last_hand_ns_ = 0;
  std::int64_t last_pair_ns_ = 0;  // or when the cameras opened
  std::int64_t last_tick_ns_ = 0;

  // calibration
  formats::Calibration calibration_;
  std::string calibration_warning_, calibration_message_;
  std::unique_ptr<calibration::CalibrationProcedure> procedure_;
  std::unique_ptr<render::CpuRenderer> marker_renderer_;
  std::unique_ptr<vision::SkinSampler> skin_sampler_;  // during a calibration's skin phase
  std::optional<vision::SkinFit> skin_fit_;            // its result, until the calibration ends

  // I/O
  std::unique_ptr<StereoSource> source_;
  SimulatedStereo* sim_ = nullptr;  // source_ when simulated
  std::string source_error_;
  double retry_delay_s_ = 0;
  std::unique_ptr<FrameSink> sink_;
  std::string output_error_;   // the panel is missing: frames go to memory meanwhile
  double output_retry_s_ = 0;
  std::unique_ptr<ControlServer> control_;
  std::unique_ptr<drivers::GpioButtons> buttons_;
  std::unique_ptr<drivers::DeviceMonitor> devices_;  // uevents: a device came back
  std::FILE* frames_log_ = nullptr;

  drivers::UniqueFd epoll_, signal_, tick_, retry_, output_retry_;
  DaemonState state_ = DaemonState::starting;
  bool ready_sent_ = false, stop_ = false;
  int exit_status_ = 0;
  int stall_ms_ = 0;  // test hook (control.test_commands)
  std::int64_t start_ns_ = 0, last_present_ns_ = 0, last_status_ns_ = 0;
  std::uint64_t frames_presented_ = 0, pairs_ = 0, superseded_ = 0;

  LatencyWindow lat_capture_to_present_, lat_track_, lat_render_, lat_present_, lat_source_, lat_synthesis_;
  std::deque<std::int64_t> present_times_ns_;
};

}  // namespace lippmann::daemon

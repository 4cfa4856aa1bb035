#pragma once
// The daemon's configuration: /etc/lippmann/lippmann.toml, then every *.toml
// of the drop-in directory lippmann.toml.d/ beside it in name order, each
// overriding the keys it sets. Every value is checked with the file, the key
// and the value in the error (formats::InputError). The keys are declared
// once, in config_schema.cpp: it reads them, prints them (lippmannd
// --print-config) and writes docs/daemon.md's table of them.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "calibration/procedure.h"
#include "calibration/rig_to_display.h"
#include "drivers/frame.h"
#include "drivers/gbm_scanout.h"
#include "drivers/gpio_buttons.h"
#include "formats/limits.h"
#include "render/display.h"
#include "synth/hand.h"
#include "vision/skin_fit.h"
#include "vision/tip_estimator.h"
#include "vision/view_motion.h"

namespace lippmann::daemon {

inline constexpr const char* kDefaultConfigFile = "/etc/lippmann/lippmann.toml";

struct CameraConfig {
  enum class Kind { simulated, v4l2, libcamera };
  Kind kind = Kind::simulated;
  std::string left = "/dev/video0";  ///< device path/stable name (v4l2) or camera id (libcamera)
  std::string right = "/dev/video2";
  int width_px = 640, height_px = 480, fps = 30;
  double max_skew_ms = 20;
  std::optional<bool> auto_white_balance;  ///< false locks it (skin colour stays put)
  /// No pair for this long means the cameras are lost (a driver that stops
  /// without an error: a stuck USB camera, a writer gone): degraded, reopened
  /// with backoff. 0: never.
  double stall_s = 2;
  /// The control policy (docs/daemon.md, "Camera controls"): exposure and
  /// white balance locked once the room is learned, relocked after a real
  /// change; false leaves them to the cameras.
  bool lock_controls = true;
  double settle_s = 2;    ///< in auto at least this long before a lock
  int power_line_hz = 0;  ///< 50 or 60: the cameras' anti-flicker; 0: the camera's own setting

  bool operator==(const CameraConfig&) const = default;
};
std::string to_string(CameraConfig::Kind k);

struct ButtonsConfig {
  std::string chip;  ///< empty: no buttons
  std::string next_scene_line, recalibrate_line;
  bool active_low = true;
  double debounce_ms = 30, long_press_ms = 1500;
};

struct FollowConfig {
  double idle_hold_s = 2.0;                    ///< no hand: the image holds this long, then returns home
  bool follow_depth = true;                    ///< the layer's depth follows the fingertip's z
  double depth_min_mm = 6, depth_max_mm = 40;  ///< the real-field range the layer may take
  /// [filter]: the tip's estimator and its prediction to photon time.
  vision::TipEstimatorParams estimator;
  /// [filter] skew_model: how each view's tip is brought to the pair's
  /// instant before triangulation (the tracker's, vision/view_motion.h).
  vision::ViewMotionParams::Model skew_model = vision::ViewMotionParams::Model::acceleration;
  /// Where a fingertip is accepted, display frame (mm). Nothing: the array
  /// plus volume_margin_mm sideways, from volume_margin_mm behind the panel to
  /// reach_mm in front of it.
  std::optional<std::pair<vision::Vec3, vision::Vec3>> volume_mm;
  double reach_mm = 200, volume_margin_mm = 30;
  /// The layer moves only after the tip has been inside the volume for this
  /// many consecutive pairs (a stray detection moves nothing).
  int enter_frames = 3;
};

struct OutputConfig {
  /// auto: the panel when a connected display can be opened at start, else
  /// headless; kms: the panel (missing: degraded, retried); headless: memory + PNG.
  enum class Kind { automatic, kms, headless };
  Kind kind = Kind::automatic;
  std::string device = "auto";  ///< kms: /dev/dri/cardN or "auto"
  std::string connector;        ///< kms: "HDMI-A-1"…; empty: the first connected
  /// The GPU's scanout: automatic (atomic where the driver offers it, else
  /// legacy), atomic (or a failure), legacy.
  enum class Modeset { automatic, atomic, legacy };
  Modeset modeset = Modeset::automatic;
  int mode_width_px = 0, mode_height_px = 0;  ///< kms: 0 = the preferred mode
  std::filesystem::path dir;                  ///< where status (and, headless, frames) go; empty = memory only
  int every = 10;                             ///< write every k-th presented frame as PNG (0 = none)
  int threads = 2;                            ///< renderer threads
  double degraded_fps = 5;                    ///< presentation rate while no camera delivers

  bool operator==(const OutputConfig&) const = default;
};
std::string to_string(OutputConfig::Kind k);
std::string to_string(OutputConfig::Modeset m);

/// [render]: which renderer draws the elemental images (docs/gpu.md, "The
/// daemon's renderer").
struct RenderConfig {
  /// auto: the GPU when an EGL context on the panel's DRM device works, else
  /// the CPU (headless output: the CPU); gpu: the GPU (headless: offscreen,
  /// read back), the CPU with the reason in status when it cannot; cpu.
  enum class Backend { automatic, cpu, gpu };
  Backend backend = Backend::automatic;

  bool operator==(const RenderConfig&) const = default;
};
std::string to_string(RenderConfig::Backend b);

struct SimulationConfig {
  /// The fingertip's path (simulated_path.h): a circle, still, reaches from
  /// point to point, or a still finger's tremor.
  enum class Path { circle, still, reach, tremor };
  Path path = Path::circle;
  double radius_mm = 25, period_s = 8;  ///< the circle in the display's x-y plane
  vision::Vec3 center_mm{0, 0, 18};     ///< display frame
  double depth_amplitude_mm = 6;        ///< z goes +- this over a period
  std::uint32_t seed = 1;               ///< the reaches, the tremor and the timestamps' jitter
  /// The two cameras, each on its own clock as two USB webcams are: the
  /// left exposes frame k at t0 + k / fps, the right at t0 + skew_ms + m /
  /// fps_right; a frame arrives transfer_ms after its exposure ends.
  double fps = 30;       ///< the left camera's rate; 0 = both as fast as the camera thread renders
  double fps_right = 0;  ///< 0: fps
  double skew_ms = 0;    ///< how long after the left camera the right one exposes
  double exposure_ms = 10, transfer_ms = 15;
  /// What the simulated drivers' timestamps mark (drivers/frame.h).
  drivers::TimestampSource timestamps = drivers::TimestampSource::start_of_exposure;
  enum class Jitter { gaussian, uniform };
  double jitter_ms = 0.5;  ///< the timestamps' noise: gaussian sigma, or uniform +-jitter_ms
  Jitter jitter_distribution = Jitter::gaussian;
  double present_s = 0, absent_s = 0;  ///< hand present/absent cycle (absent_s 0: always there)
  /// The simulated user comes after this long: until then the cameras see
  /// the room alone (what the background model learns first). The
  /// present/absent cycle starts when the user arrives.
  double arrive_s = 1;
  /// The wall behind the hand: a photograph (any image file OpenCV reads),
  /// spanning background_width_mm; empty: the plain synthetic wall.
  std::filesystem::path background;
  double background_width_mm = 2000;
  /// How far the simulated rig is mounted off the default calibration: the
  /// truth the calibration must recover.
  vision::Vec3 mount_error_deg{0, 0, 0};
  vision::Vec3 mount_error_mm{0, 0, 0};
  double noise_sigma = 2;
  /// The simulated user's skin and the room's light (synth::SynthEffects):
  /// a warm light pushes the hand's chroma out of the default skin box, which
  /// is what a calibration's skin renewal is for.
  std::array<std::uint8_t, 3> skin_rgb = synth::SynthEffects{}.skin_rgb;
  std::array<double, 3> light_rgb{1, 1, 1};
  /// The simulated cameras: "clean" (ideal) or a webcam model
  /// (synth::parse_camera_model: auto-exposure, white balance, flicker,
  /// vignetting, blur, YUYV or MJPEG), seeded by seed.
  std::string camera = "clean";

  bool operator==(const SimulationConfig&) const = default;
};
std::string to_string(SimulationConfig::Path p);
std::string to_string(SimulationConfig::Jitter j);

/// [test]: what only the tests use. A build with LIPPMANN_TEST_HOOKS=OFF (the
/// Debian package) refuses every value but the defaults (test_hooks_built).
struct TestConfig {
  bool hooks = false;  ///< the control verbs test-stall, test-button, test-camera-loss
  /// Fault injection in the GPU renderer: every GPU context fails (context),
  /// the GPU fails on its 10th frame (draw), or the process dies of SIGSEGV
  /// while the GPU renderer is made (crash). Needs hooks.
  enum class GpuFault { none, context, draw, crash } gpu_fail = GpuFault::none;
  bool operator==(const TestConfig&) const = default;
};
std::string to_string(TestConfig::GpuFault f);

struct DaemonConfig {
  std::vector<std::filesystem::path> files;  ///< what was read, in order
  CameraConfig cameras;
  std::filesystem::path rig_file;                ///< empty: the seed's rig (rigs/default.toml)
  std::optional<render::DisplayParams> display;  ///< replaces each scene's [display] when set
  std::filesystem::path scenes_dir = "/usr/share/lippmann/scenes";
  std::string initial_scene;          ///< a scene's name (its directory); empty: the first
  formats::SceneLimits scene_limits;  ///< [limits]: what a scene file may make the daemon load
  ButtonsConfig buttons;
  FollowConfig follow;
  calibration::ProcedureConfig calibration;
  OutputConfig output;
  RenderConfig render;
  SimulationConfig simulation;
  std::filesystem::path state_dir = "/var/lib/lippmann";
  std::filesystem::path runtime_dir = "/run/lippmann";
  /// The board image's report of its root slots (packaging/slots/lippmann-slot):
  /// status.slots; none there, null (an image without slots).
  std::filesystem::path slots_report = "/run/lippmann-slots/status.json";
  TestConfig test;
  double retry_initial_s = 0.5, retry_max_s = 10;
};

/// Whether this build has the test hooks (the CMake option LIPPMANN_TEST_HOOKS).
bool test_hooks_built();

/// What a reload from `old` to `next` must redo. A section compares as a
/// whole (defaulted operator==): any change in [cameras] (or, when simulated,
/// [simulation]) or the rig file reopens the cameras; any change in [output]
/// reopens the output; a new thread count makes a new pool. `first`: all.
struct ReloadPlan {
  bool reopen_cameras = false, reopen_output = false, new_thread_pool = false;
  bool new_renderer = false;  ///< [render] changed (or the output): choose the backend again
};
ReloadPlan plan_reload(const DaemonConfig& old, const DaemonConfig& next, bool first);

/// The GPIO driver's settings for the [buttons] keys.
drivers::GpioButtonsConfig buttons_config(const ButtonsConfig& b);

/// The GBM scanout's modeset for output.modeset.
drivers::Modeset scanout_modeset(OutputConfig::Modeset m);

/// Built-in defaults; STATE_DIRECTORY / RUNTIME_DIRECTORY (set by systemd)
/// replace the state and runtime directories.
DaemonConfig default_config();

/// `file` then FILE.d/*.toml. A missing `file` is an error when `required`,
/// else only the defaults (and drop-ins, if any) apply. Throws InputError.
DaemonConfig load_config(const std::filesystem::path& file, bool required);

/// The control socket's directory the configuration `file` and its drop-ins
/// name (`[control] dir`), read leniently: whatever else in them is wrong or
/// missing (a reload is asked for because a file changed, maybe for the
/// worse), else $RUNTIME_DIRECTORY, else /run/lippmann. For `lippmannd --reload`.
std::filesystem::path control_dir_of(const std::filesystem::path& file);

/// Reads one file's keys over `config` (keys left out keep their value).
void read_config_file(const std::filesystem::path& file, DaemonConfig& config);

}  // namespace lippmann::daemon

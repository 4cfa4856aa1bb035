#include "service/daemon/config_schema.h"

#include <functional>
#include <limits>
#include <type_traits>

#include "formats/errors.h"
#include "formats/scene_file.h"
#include "render/display.h"
#include "service/daemon/config_values.h"

namespace lippmann::daemon {

namespace {

using formats::TomlReader;
using namespace values;  // the kinds of value: the table's vocabulary

/// A key that is no one field: read through `set`, printed through `get`
/// (both over the section's struct).
template <class Get, class Set>
struct Via {
  Get get;
  Set set;
};
template <class Get, class Set>
Via(Get, Set) -> Via<Get, Set>;  // clang 14 deduces no aggregate's arguments itself
template <class T>
constexpr bool is_via = false;
template <class Get, class Set>
constexpr bool is_via<Via<Get, Set>> = true;

// A field is a pointer to a member of the section's struct or a function of
// the struct giving a reference (a nested field) or a std::tie of the fields
// a pair fills.
template <class Field, class Section, class Value>
void store(const Field& field, Section& section, Value&& value) {
  if constexpr (is_via<Field>) {
    field.set(section, std::forward<Value>(value));
  } else {
    auto&& target = std::invoke(field, section);
    using Target = std::remove_cvref_t<decltype(target)>;
    if constexpr (std::is_arithmetic_v<Target>)
      target = static_cast<Target>(value);  // the kinds read integers as long long
    else
      target = std::forward<Value>(value);
  }
}

template <class Field, class Section>
decltype(auto) load(const Field& field, const Section& section) {
  if constexpr (is_via<Field>)
    return field.get(section);
  else
    return std::invoke(field, section);
}

/// The rows of one section; `of` picks the section's struct out of a DaemonConfig.
template <class Of>
struct Rows {
  Of of;

  template <class Field, class Kind>
  ConfigKey operator()(const std::string& name, Field field, Kind kind, std::string doc) const {
    ConfigKey k{name, kind.accepts(), std::move(doc), {}, {}};
    k.read = [of = of, field, kind, name](TomlReader& t, DaemonConfig& c) {
      if (auto v = kind.read(t, name)) store(field, of(c), std::move(*v));
    };
    k.print = [of = of, field, kind](const DaemonConfig& c) -> std::optional<std::string> {
      return kind.print(load(field, of(c)));
    };
    return k;
  }
};
template <class Of>
Rows<Of> rows_of(Of of) {
  return Rows<Of>{of};
}

// follow.volume_min_mm and volume_max_mm fill one optional box. A corner read
// alone gets a NaN partner, which the check across keys refuses (config.cpp):
// the two go together, in one file or over several.
constexpr vision::Vec3 kNoCorner{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::quiet_NaN()};

template <bool Max>
auto volume_corner() {
  return Via{[](const FollowConfig& f) -> std::optional<vision::Vec3> {
               if (!f.volume_mm) return std::nullopt;
               return Max ? f.volume_mm->second : f.volume_mm->first;
             },
             [](FollowConfig& f, const vision::Vec3& v) {
               if (!f.volume_mm) f.volume_mm = std::pair{kNoCorner, kNoCorner};
               (Max ? f.volume_mm->second : f.volume_mm->first) = v;
             }};
}

/// The keys that are DaemonConfig's own fields: their section's struct is the whole.
struct Whole {
  template <class C>
  C& operator()(C& c) const {
    return c;
  }
};
const Rows<Whole> own{};

ConfigSection cameras() {
  const auto in = rows_of([](auto& c) -> auto& { return c.cameras; });
  using C = CameraConfig;
  return {
      .name = "cameras",
      .keys = {
          in("source", &C::kind, Choice<C::Kind>{},
             "where the pairs come from: two V4L2 devices, two libcamera cameras or the synthetic hand"),
          in("left", &C::left, Text{},
             "the left camera: a device path or a stable name from /dev/v4l/by-id or by-path (v4l2), a camera "
             "id or part of one (libcamera)"),
          in("right", &C::right, Text{}, "the right camera, as left"),
          in(
              "size_px", [](auto& s) { return std::tie(s.width_px, s.height_px); }, CameraSize{}, "the capture size"),
          in("fps", &C::fps, IntIn{0, 240}, "the capture rate; 0 leaves the driver's alone"),
          in("max_skew_ms", &C::max_skew_ms, Positive{}, "left and right frames further apart are not a pair"),
          in("stall_s", &C::stall_s, Positive{.zero_ok = true},
             "no pair for this long: the cameras count as lost (degraded, reopened with backoff); 0: never. "
             "Must exceed the frame period"),
          in("auto_white_balance", &C::auto_white_balance, OrUnset<Flag>{},
             "false locks the white balance (skin colour stays put); unset: the camera's own setting. Set, the "
             "control policy leaves white balance alone"),
          in("lock_controls", &C::lock_controls, Flag{},
             "lock exposure and white balance once the room is learned, relock after a real change, the two "
             "cameras matched (docs/daemon.md, \"Camera controls\"); false: the cameras' own auto"),
          in("settle_s", &C::settle_s, NumberIn{0, 60},
             "the cameras stay in auto at least this long (after opening, after a real change) before a lock"),
          in("power_line_hz", &C::power_line_hz, IntOneOf{{0, 50, 60}},
             "the mains frequency, for the cameras' anti-flicker (power_line_frequency); 0: the camera's own "
             "setting"),
      }};
}

ConfigSection rig() {
  return {.name = "rig",
          .keys = {own("file", &DaemonConfig::rig_file, FilePath{},
                       "a rig file (docs/vision.md); \"\": the seed's rig (rigs/default.toml)")}};
}

ConfigSection display() {
  DelegatedSection d;
  d.accepts = "the keys of a scene's [display] (docs/scenes.md)";
  d.doc = "replaces every scene's [display] (the panel is what it is)";
  d.unset = "each scene's own";
  d.read = [](TomlReader& t, DaemonConfig& c) {
    render::DisplayParams p = c.display.value_or(render::DisplayParams{});
    formats::read_display(t, p);
    for (const auto& issue : render::validate(p)) formats::throw_input(t.file(), issue.key, issue.value, issue.message);
    c.display = p;
  };
  // formats has no writer of a [display]: these are read_display's keys,
  // which the round trip of print_config checks (config_schema_test).
  d.print = [](const DaemonConfig& c) -> std::optional<PrintedKeys> {
    if (!c.display) return std::nullopt;
    const render::DisplayParams& p = *c.display;
    const auto pair = [](double a, double b) { return toml_numbers(std::array<double, 2>{a, b}); };
    return PrintedKeys{
        {"panel_px", toml_integers(p.panel_w_px, p.panel_h_px)},
        {"lens_count", toml_integers(p.lens_nx, p.lens_ny)},
        {"pixel_pitch_mm", toml_number(p.pixel_pitch_mm)},
        {"lens_pitch_mm", toml_number(p.lens_pitch_mm)},
        {"focal_mm", toml_number(p.focal_mm)},
        {"gap_mm", toml_number(p.gap_mm)},
        {"panel_offset_mm", pair(p.panel_offset_x_mm, p.panel_offset_y_mm)},
        {"viewer_distance_mm", p.viewer_distance_mm ? std::optional(toml_number(*p.viewer_distance_mm)) : std::nullopt},
        {"rotation_deg", toml_number(p.rotation_deg)},
        {"lens_pitch_px",
         p.lens_pitch_px ? std::optional(pair((*p.lens_pitch_px)[0], (*p.lens_pitch_px)[1])) : std::nullopt},
    };
  };
  return {.name = "display", .delegated = std::move(d)};
}

ConfigSection scenes() {
  return {
      .name = "scenes",
      .keys = {
          own("dir", &DaemonConfig::scenes_dir, FilePath{}, "the scenes: DIR/NAME/scene.toml or DIR/NAME.toml"),
          own("initial", &DaemonConfig::initial_scene, Text{}, "the scene shown first, by its name; \"\": the first"),
      }};
}

ConfigSection limits() {
  DelegatedSection d;
  d.accepts =
      "image_file_mib, image_px, layers, scene_px, frame_samples, scene_mib: integers >= 1 (docs/scenes.md, "
      "\"Limits\")";
  d.doc = "what a scene file may make the daemon load, checked before decoding; raise them for a larger scene";
  d.read = [](TomlReader& t, DaemonConfig& c) { formats::read_scene_limits(t, c.scene_limits); };
  // read_scene_limits' keys (no writer in formats), checked by the round trip.
  d.print = [](const DaemonConfig& c) -> std::optional<PrintedKeys> {
    const formats::SceneLimits& l = c.scene_limits;
    return PrintedKeys{
        {"image_file_mib", std::to_string(l.image.max_file_bytes >> 20)},
        {"image_px", std::to_string(l.image.max_pixels)},
        {"layers", std::to_string(l.max_layers)},
        {"scene_px", std::to_string(l.max_total_pixels)},
        {"frame_samples", std::to_string(l.max_frame_samples)},
        {"scene_mib", std::to_string(l.max_scene_bytes >> 20)},
    };
  };
  return {.name = "limits", .delegated = std::move(d)};
}

ConfigSection buttons() {
  const auto in = rows_of([](auto& c) -> auto& { return c.buttons; });
  using B = ButtonsConfig;
  return {.name = "buttons",
          .keys = {
              in("chip", &B::chip, Text{},
                 R"(the GPIO chip of the buttons ("gpiochip0"; drivers/gpio_buttons.h); "": no buttons. A chip or )"
                 "line that is missing is logged, and there are no buttons"),
              in("next_scene_line", &B::next_scene_line, Text{},
                 R"(the next-scene button's line, an offset ("3") or a name; "": none. A long press: align mode)"),
              in("recalibrate_line", &B::recalibrate_line, Text{}, "the recalibrate button's line; \"\": none"),
              in("active_low", &B::active_low, Flag{}, "a pressed button shorts the line to ground"),
              in("debounce_ms", &B::debounce_ms, Positive{.zero_ok = true}, "a level must hold this long to count"),
              in("long_press_ms", &B::long_press_ms, Positive{}, "a press held this long is a long press"),
          }};
}

ConfigSection follow() {
  const auto in = rows_of([](auto& c) -> auto& { return c.follow; });
  using F = FollowConfig;
  return {.name = "follow",
          .keys = {
              in("idle_hold_s", &F::idle_hold_s, Positive{.zero_ok = true},
                 "no fingertip: the layer holds for this long, then returns home"),
              in("follow_depth", &F::follow_depth, Flag{}, "the layer's depth follows the fingertip's z"),
              in(
                  "depth_range_mm", [](auto& f) { return std::tie(f.depth_min_mm, f.depth_max_mm); }, DepthRange{},
                  "the real-field range the layer's depth may take (the finger may go further, the image stops at "
                  "the edge)"),
              in("volume_min_mm", volume_corner<false>(), OrUnset<Point3>{},
                 "the near lower left corner of where a fingertip is accepted (display frame; with volume_max_mm); "
                 "unset: the array plus volume_margin_mm sideways, from -volume_margin_mm to reach_mm in z. A tip "
                 "outside moves nothing (status.fingertip.rejected.outside_display_volume)"),
              in("volume_max_mm", volume_corner<true>(), OrUnset<Point3>{},
                 "the far upper right corner, above volume_min_mm in x, y and z"),
              in("reach_mm", &F::reach_mm, Positive{}, "the default volume's depth in front of the panel"),
              in("volume_margin_mm", &F::volume_margin_mm, Positive{.zero_ok = true},
                 "the default volume's margin around the array and behind the panel"),
              in("enter_frames", &F::enter_frames, IntIn{1, 1000},
                 "consecutive pairs inside the volume before the layer moves (a stray detection moves nothing; "
                 "status.fingertip.rejected.entering)"),
          }};
}

ConfigSection filter() {
  const auto in = rows_of([](auto& c) -> auto& { return c.follow.estimator; });
  const auto euro = rows_of([](auto& c) -> auto& { return c.follow.estimator.one_euro; });
  const auto follow = rows_of([](auto& c) -> auto& { return c.follow; });
  using E = vision::TipEstimatorParams;
  using P = vision::OneEuroParams;
  return {.name = "filter",
          .keys = {
              in("estimator", &E::kind, Choice<E::Kind>{},
                 "the fingertip's estimator (vision/tip_estimator.h, docs/latency.md \"Prediction\"): gated (the "
                 "Kalman prediction to the frame's photon time while the finger moves, One Euro smoothing while it "
                 "is still), kalman, one_euro_predict, one_euro (no prediction)"),
              euro("min_cutoff_hz", &P::min_cutoff_hz, Positive{},
                   "the One Euro filter's cutoff at rest (gated: the still finger's smoothing)"),
              euro("beta_per_mm", &P::beta_per_mm, Positive{.zero_ok = true}, "cutoff increase per mm/s of speed"),
              euro("derivative_cutoff_hz", &P::derivative_cutoff_hz, Positive{}, "the speed estimate's cutoff"),
              euro("reset_after_s", &P::reset_after_s, Positive{},
                   "a gap longer than this (hand lost, camera stalled) restarts the estimate at the new sample"),
              in("noise_lateral_mm", &E::noise_lateral_mm, Positive{},
                 "the measured tip's noise across the views (1 sigma; kalman, gated)"),
              in("noise_depth_mm", &E::noise_depth_mm, Positive{}, "the measured tip's noise in depth (1 sigma)"),
              in("process_noise", &E::process_noise, Positive{},
                 "the Kalman filter's white jerk at rest across the views (x, y; mm^2/s^5): larger follows a "
                 "start sooner, jitters more"),
              in("process_noise_depth", &E::process_noise_depth, Positive{},
                 "in depth (z), where the measurement is noisier, a constant-velocity model's white "
                 "acceleration at rest (mm^2/s^3)"),
              in("gate_low_mm_s", &E::gate_low_mm_s, Positive{.zero_ok = true},
                 "gated: below this speed the still smoothing alone"),
              in("gate_high_mm_s", &E::gate_high_mm_s, Positive{},
                 "gated: above this speed the Kalman prediction alone (a blend between)"),
              in("max_horizon_s", &E::max_horizon_s, Positive{}, "no prediction reaches further ahead than this"),
              follow("skew_model", &FollowConfig::skew_model, Choice<vision::ViewMotionParams::Model>{},
                     "how each view's tip is brought to the pair's middle instant before the triangulation (two "
                     "webcams are never synchronised; vision/view_motion.h): acceleration (a parabola through its tip "
                     "and the two before), velocity (a line through its tip and the one before), off"),
          }};
}

ConfigSection calibration() {
  const auto in = rows_of([](auto& c) -> auto& { return c.calibration; });
  using P = calibration::ProcedureConfig;
  return {
      .name = "calibration",
      .keys = {
          in("targets_mm", &P::targets_mm, Targets{}, "the markers' positions, display frame, shown in this order"),
          in("dwell_s", &P::dwell_s, Positive{}, "a fingertip held still this long is a touch"),
          in("still_mm", &P::still_mm, Positive{}, "still: within this of the dwell's mean"),
          in("still_px", &P::still_px, Positive{},
             "the skin hold's still: each view's tip within this of its mean (px)"),
          in("settle_s", &P::settle_s, Positive{.zero_ok = true}, "ignored after a marker appears (the user reacts)"),
          in("timeout_s", &P::timeout_s, Positive{}, "the whole procedure's time"),
          in(
              "max_rms_mm", [](auto& p) -> auto& { return p.limits.max_rms_mm; }, Positive{},
              "fit acceptance: the rigid fit's residual (rms) at most"),
          in(
              "scale_tolerance", [](auto& p) -> auto& { return p.limits.scale_tolerance; }, Positive{},
              "fit acceptance: a similarity scale off 1 by more than this means a wrong rig file"),
          in(
              "min_spread_mm", [](auto& p) -> auto& { return p.limits.min_spread_mm; }, Positive{.zero_ok = true},
              "fit acceptance: the touches' smallest spread along any axis (coplanar touches: refused)"),
          in("renew_skin", &P::renew_skin, Flag{}, "a first hold on marker 1 renews the skin box from the user's hand"),
          in(
              "skin_min_samples", [](auto& p) -> auto& { return p.skin_fit.min_samples; }, IntIn{1, 10000000},
              "the skin renewal's fit needs this many sampled pixels"),
      }};
}

ConfigSection output() {
  const auto in = rows_of([](auto& c) -> auto& { return c.output; });
  using O = OutputConfig;
  return {.name = "output",
          .keys = {
              in("kind", &O::kind, Choice<O::Kind>{},
                 "kms: the panel (missing: degraded, retried with the camera backoff); headless: memory and PNG; "
                 "auto: the panel when one can be opened at start, else headless"),
              in("device", &O::device, Text{R"(must be a DRM card (/dev/dri/cardN) or "auto")"},
                 "the panel's DRM card (/dev/dri/cardN) or \"auto\" (docs/drivers.md)"),
              in("connector", &O::connector, Text{},
                 R"(the panel's connector ("HDMI-A-1", "DSI-1"...); "": the first connected)"),
              in("modeset", &O::modeset, Choice<O::Modeset>{},
                 "the GPU's scanout: auto (atomic where the driver offers it, else legacy), atomic (or a failure), "
                 "legacy"),
              in(
                  "mode", [](auto& o) { return std::tie(o.mode_width_px, o.mode_height_px); }, PanelMode{},
                  "the panel's mode; unset: its preferred mode (it must match [display])"),
              in("dir", &O::dir, FilePath{}, "where status.json (and, headless, the frames) go; \"\": memory only"),
              in("every", &O::every, IntIn{0, 1000000}, "headless: every k-th presented frame as PNG (0: none)"),
              in("threads", &O::threads, IntIn{1, 64}, "renderer threads"),
              in("degraded_fps", &O::degraded_fps, Positive{}, "the presentation rate while degraded"),
          }};
}

ConfigSection render() {
  const auto in = rows_of([](auto& c) -> auto& { return c.render; });
  return {
      .name = "render",
      .keys = {in("backend", &RenderConfig::backend, Choice<RenderConfig::Backend>{},
                  "who draws the elemental images: auto (the GPU when the panel's DRM device has an EGL context, else "
                  "the CPU; headless output: the CPU), gpu (with headless output on a headless EGL context, its "
                  "frames read back), cpu. A GPU that cannot be used or fails while drawing leaves the CPU drawing, "
                  "the reason in the log and in status.render (\"The renderer\" below)")}};
}

ConfigSection simulation() {
  const auto in = rows_of([](auto& c) -> auto& { return c.simulation; });
  using S = SimulationConfig;
  return {.name = "simulation",
          .keys = {
              in("path", &S::path, Choice<S::Path>{},
                 "the simulated fingertip's path: a circle in the display's x-y plane; still at center_mm; reach: "
                 "minimum-jerk moves of 50-150 mm in 0.3-0.8 s between random points within (60, 45, 12) mm of "
                 "center_mm, each followed by a hold of 0.5-2 s; tremor: still at center_mm with a physiological "
                 "tremor (8-12 Hz, 0.1-0.3 mm)"),
              in("radius_mm", &S::radius_mm, Positive{.zero_ok = true}, "the circle's radius"),
              in("period_s", &S::period_s, Positive{}, "the circle's period"),
              in("center_mm", &S::center_mm, Point3{}, "the circle's centre, display frame"),
              in("depth_amplitude_mm", &S::depth_amplitude_mm, Positive{.zero_ok = true},
                 "z goes up and down by this over a period"),
              in("seed", &S::seed, IntIn{0, 4294967295},
                 "the reaches' points and times, the tremor and the timestamps' jitter: a run repeats with its seed"),
              in("fps", &S::fps, Positive{.zero_ok = true},
                 "the left simulated camera's rate (0: both cameras as fast as the camera thread renders, a frame at "
                 "most every exposure_ms, for "
                 "benchmarks)"),
              in("fps_right", &S::fps_right, Positive{.zero_ok = true},
                 "the right camera's rate, on its own clock (29.97 beside 30, 15 beside 30); 0: fps"),
              in("skew_ms", &S::skew_ms, NumberIn{-1000, 1000},
                 "how long after the left camera the right one exposes (its first frame; negative: before)"),
              in("exposure_ms", &S::exposure_ms, Positive{},
                 "each frame's exposure; the image shows the hand at its midpoint. At most a frame period"),
              in("transfer_ms", &S::transfer_ms, NumberIn{0, 1000},
                 "from the end of a frame's exposure to its arrival (USB transfer, decoding); an end_of_frame stamp "
                 "is never after the arrival"),
              in("timestamps", &S::timestamps, Choice<drivers::TimestampSource>{},
                 "what the simulated drivers' timestamps mark: the start of the exposure (UVC, libcamera) or the "
                 "end of the frame (the last row read out: the middle row's exposure end + half a frame period)"),
              in("jitter_ms", &S::jitter_ms, NumberIn{0, 100},
                 "noise on each timestamp (not on the instant the image shows): gaussian sigma or uniform half-width"),
              in("jitter_distribution", &S::jitter_distribution, Choice<S::Jitter>{},
                 "the timestamps' noise: gaussian or uniform"),
              in("present_s", &S::present_s, Positive{.zero_ok = true},
                 "the hand leaves for absent_s after present_s (> 0 when absent_s is)"),
              in("absent_s", &S::absent_s, Positive{.zero_ok = true}, "how long the hand is away; 0: always there"),
              in("arrive_s", &S::arrive_s, Positive{.zero_ok = true},
                 "the simulated user comes after this long: until then the cameras see the room alone (the tracker's "
                 "background model learns it, status learning); the present/absent cycle starts then"),
              in("background", &S::background, ImageFile{},
                 "a photograph on the wall behind the hand (read with the configuration, so a bad file is refused "
                 "with it); \"\": the plain synthetic wall"),
              in("background_width_mm", &S::background_width_mm, Positive{}, "the width the photograph spans"),
              in("mount_error_deg", &S::mount_error_deg, Point3{},
                 "the simulated rig's true mounting off the default calibration: rotation"),
              in("mount_error_mm", &S::mount_error_mm, Point3{}, "and translation"),
              in("noise_sigma", &S::noise_sigma, Positive{.zero_ok = true}, "sensor noise (8-bit levels)"),
              in("skin_rgb", &S::skin_rgb, Rgb8{}, "the simulated user's skin"),
              in("light_rgb", &S::light_rgb, RgbGains{},
                 "the room light's gains (a warm light moves the hand's chroma out of the default skin box)"),
              in("camera", &S::camera, CameraModelName{},
                 "the simulated cameras: clean (ideal), webcam (two cheap USB webcams: auto-exposure and white "
                 "balance wandering, 100 Hz flicker, vignetting, motion blur, YUYV or MJPEG; docs/vision.md, \"The "
                 "webcam model\"), webcam-jumping (a gain drawn anew every frame), or one effect alone: "
                 "webcam-light, webcam-blur, webcam-yuyv, webcam-mjpeg"),
          }};
}

ConfigSection state() {
  return {
      .name = "state",
      .keys = {own("dir", &DaemonConfig::state_dir, FilePath{},
                   "calibration.toml, display_registration.toml; $STATE_DIRECTORY (the unit's) replaces the default. "
                   "Changes on restart only"),
               own("slots_report", &DaemonConfig::slots_report, FilePath{},
                   "the board image's report of its root slots (lippmann-slot, docs/image.md \"Updates\"), shown "
                   "as status.slots; absent: null")}};
}

ConfigSection control() {
  return {.name = "control",
          .keys = {own("dir", &DaemonConfig::runtime_dir, FilePath{},
                       "control.sock; $RUNTIME_DIRECTORY (the unit's) replaces the default. Changes on restart only")}};
}

ConfigSection test() {
  const auto in = rows_of([](auto& c) -> auto& { return c.test; });
  return {
      .name = "test",
      .keys =
          {
              in("hooks", &TestConfig::hooks, Flag{},
                 "tests only: the control verbs test-stall MS (the loop sleeps: the watchdog stops), test-button "
                 "NAME short|long (a button's press) and test-camera-loss (the cameras fail as an unplugged cable "
                 "makes them). A build without test hooks (LIPPMANN_TEST_HOOKS=OFF: the Debian package) refuses any "
                 "[test] value but the default"),
              in("gpu_fail", &TestConfig::gpu_fail, Choice<TestConfig::GpuFault>{},
                 "tests only, with hooks: context makes every GPU context fail, draw makes the GPU fail on its 10th "
                 "frame (the CPU takes over), crash kills the process with SIGSEGV while the GPU renderer is made "
                 "(the next start draws on the CPU)"),
          },
      .test_only = true};
}

ConfigSection retry() {
  return {.name = "retry",
          .keys = {
              own("initial_s", &DaemonConfig::retry_initial_s, Positive{},
                  "reopening the cameras or the panel: the first delay, doubling after each failure"),
              own("max_s", &DaemonConfig::retry_max_s, Positive{}, "the longest delay, not below initial_s"),
          }};
}

/// A section's keys and values; nothing for a delegated section that is unset.
std::optional<PrintedKeys> printed_keys(const ConfigSection& s, const DaemonConfig& c) {
  if (s.delegated) return s.delegated->print(c);
  PrintedKeys out;
  for (const ConfigKey& k : s.keys) out.emplace_back(k.name, k.print(c));
  return out;
}

/// What a markdown table cell may not hold as it is.
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

const std::vector<ConfigSection>& config_schema() {
  static const std::vector<ConfigSection> schema{
      cameras(),     rig(),    display(), scenes(),     limits(), buttons(), follow(), filter(),
      calibration(), output(), render(),  simulation(), state(),  control(), test(),   retry(),
  };
  return schema;
}

void read_config_sections(TomlReader& top, DaemonConfig& config, bool test_hooks) {
  const DaemonConfig defaults{};
  for (const ConfigSection& s : config_schema()) {
    auto t = top.table(s.name);
    if (!t) continue;
    if (s.delegated) s.delegated->read(*t, config);
    for (const ConfigKey& k : s.keys) {
      k.read(*t, config);
      if (s.test_only && !test_hooks && k.print(config) != k.print(defaults))
        t->fail(k.name, "this build has no test hooks (built with LIPPMANN_TEST_HOOKS=OFF)");
    }
    t->reject_unknown();
  }
  top.reject_unknown();
}

std::string printed_value(const DaemonConfig& config, std::string_view section, std::string_view key) {
  for (const ConfigSection& s : config_schema())
    if (s.name == section)
      for (const ConfigKey& k : s.keys)
        if (k.name == key) return k.print(config).value_or("");
  return "";
}

std::string print_config(const DaemonConfig& config) {
  std::string out = "# lippmannd's configuration in effect: the defaults";
  out += config.files.empty() ? " (no file read).\n" : ", then these files:\n";
  for (const auto& f : config.files) out.append("#   ").append(toml_string(f.string())).append("\n");
  for (const ConfigSection& s : config_schema()) {
    const auto keys = printed_keys(s, config);
    if (!keys) {
      out.append("\n# [").append(s.name).append("]: unset, ").append(s.delegated->unset).append("\n");
      continue;
    }
    out.append("\n[").append(s.name).append("]\n");
    for (const auto& [k, v] : *keys) {
      if (v)
        out.append(k).append(" = ").append(*v).append("\n");
      else
        out.append("# ").append(k).append(": unset\n");
    }
  }
  return out;
}

std::string config_keys_markdown() {
  const DaemonConfig defaults{};
  std::string out = "| key | values | default | meaning |\n| --- | --- | --- | --- |\n";
  const auto row = [&out](const std::string& key, const std::string& accepts, const std::string& value,
                          const std::string& doc) {
    out.append("| ").append(cell(key)).append(" | ").append(cell(accepts)).append(" | ").append(cell(value));
    out.append(" | ").append(cell(doc)).append(" |\n");
  };
  const auto code = [](const std::string& text) { return "`" + text + "`"; };
  for (const ConfigSection& s : config_schema()) {
    if (s.delegated) {
      std::string value;
      if (const auto keys = s.delegated->print(defaults)) {
        for (const auto& [k, v] : *keys)
          if (v) value.append(value.empty() ? "" : ", ").append(code(k + " = " + *v));
      } else {
        value = "unset: " + s.delegated->unset;
      }
      row(code(s.name + ".*"), s.delegated->accepts, value, s.delegated->doc);
      continue;
    }
    for (const ConfigKey& k : s.keys) {
      const auto v = k.print(defaults);
      row(code(s.name + "." + k.name), k.accepts, v ? code(*v) : "unset", k.doc);
    }
  }
  return out;
}

}  // namespace lippmann::daemon

#include "service/daemon/config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "formats/toml_reader.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;
using formats::TomlReader;

std::string to_string(RenderConfig::Backend b) {
  switch (b) {
    case RenderConfig::Backend::automatic:
      return "auto";
    case RenderConfig::Backend::cpu:
      return "cpu";
    case RenderConfig::Backend::gpu:
      return "gpu";
  }
  return "?";
}

std::string to_string(CameraConfig::Kind k) {
  switch (k) {
    case CameraConfig::Kind::simulated:
      return "simulated";
    case CameraConfig::Kind::v4l2:
      return "v4l2";
    case CameraConfig::Kind::libcamera:
      return "libcamera";
  }
  return "unknown";
}

DaemonConfig default_config() {
  DaemonConfig c;
  if (const char* s = std::getenv("STATE_DIRECTORY"); s && *s) c.state_dir = s;
  if (const char* r = std::getenv("RUNTIME_DIRECTORY"); r && *r) c.runtime_dir = r;
  return c;
}

namespace {

double positive(TomlReader& t, const std::string& key, double current, bool allow_zero = false) {
  const auto v = t.number(key);
  if (!v) return current;
  if (!std::isfinite(*v) || *v < 0 || (!allow_zero && *v == 0))
    t.fail(key, allow_zero ? "must be zero or positive" : "must be positive");
  return *v;
}

int int_in(TomlReader& t, const std::string& key, int current, long long lo, long long hi) {
  const auto v = t.integer(key);
  if (!v) return current;
  if (*v < lo || *v > hi) t.fail(key, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
  return int(*v);
}

std::optional<vision::Vec3> vec3(TomlReader& t, const std::string& key) {
  const auto v = t.numbers(key, 3, 3);
  if (!v) return std::nullopt;
  for (double x : *v)
    if (!std::isfinite(x)) t.fail(key, "must be finite");
  return vision::Vec3{(*v)[0], (*v)[1], (*v)[2]};
}

fs::path path_key(TomlReader& t, const std::string& key, const fs::path& current, const fs::path& base) {
  const auto v = t.string(key);
  if (!v) return current;
  if (v->empty()) return {};
  const fs::path p(*v);
  return p.is_absolute() ? p : base / p;  // relative paths are relative to the config file
}

void read_cameras(TomlReader& t, CameraConfig& c) {
  if (auto s = t.string("source")) {
    if (*s == "simulated")
      c.kind = CameraConfig::Kind::simulated;
    else if (*s == "v4l2")
      c.kind = CameraConfig::Kind::v4l2;
    else if (*s == "libcamera")
      c.kind = CameraConfig::Kind::libcamera;
    else
      t.fail("source", R"(must be "simulated", "v4l2" or "libcamera")");
  }
  if (auto s = t.string("left")) c.left = *s;
  if (auto s = t.string("right")) c.right = *s;
  if (auto v = t.integer_pair("size_px")) {
    if ((*v)[0] < 16 || (*v)[1] < 16 || (*v)[0] > 8192 || (*v)[1] > 8192 || (*v)[0] % 2)
      t.fail("size_px", "must be [w, h] with 16..8192 pixels and an even width");
    c.width_px = int((*v)[0]);
    c.height_px = int((*v)[1]);
  }
  c.fps = int_in(t, "fps", c.fps, 0, 240);
  c.max_skew_ms = positive(t, "max_skew_ms", c.max_skew_ms);
  c.stall_s = positive(t, "stall_s", c.stall_s, true);
  if (auto b = t.boolean("auto_white_balance")) c.auto_white_balance = *b;
  t.reject_unknown();
}

void read_buttons(TomlReader& t, ButtonsConfig& b) {
  if (auto s = t.string("chip")) b.chip = *s;
  if (auto s = t.string("next_scene_line")) b.next_scene_line = *s;
  if (auto s = t.string("recalibrate_line")) b.recalibrate_line = *s;
  if (auto v = t.boolean("active_low")) b.active_low = *v;
  b.debounce_ms = positive(t, "debounce_ms", b.debounce_ms, true);
  b.long_press_ms = positive(t, "long_press_ms", b.long_press_ms);
  t.reject_unknown();
}

void read_follow(TomlReader& t, FollowConfig& f) {
  f.idle_hold_s = positive(t, "idle_hold_s", f.idle_hold_s, true);
  if (auto v = t.boolean("follow_depth")) f.follow_depth = *v;
  if (auto v = t.numbers("depth_range_mm", 2, 2)) {
    if (!std::isfinite((*v)[0]) || !std::isfinite((*v)[1]) || (*v)[0] >= (*v)[1] || std::abs((*v)[0]) > 1000 ||
        std::abs((*v)[1]) > 1000)
      t.fail("depth_range_mm", "must be [near, far] with near < far, within +-1000 mm");
    f.depth_min_mm = (*v)[0];
    f.depth_max_mm = (*v)[1];
  }
  const auto lo = vec3(t, "volume_min_mm"), hi = vec3(t, "volume_max_mm");
  if (lo.has_value() != hi.has_value())
    t.fail(lo ? "volume_max_mm" : "volume_min_mm", "volume_min_mm and volume_max_mm go together");
  if (lo && hi) {
    if (lo->x >= hi->x || lo->y >= hi->y || lo->z >= hi->z)
      t.fail("volume_max_mm", "must exceed volume_min_mm in x, y and z");
    f.volume_mm = std::pair{*lo, *hi};
  }
  f.reach_mm = positive(t, "reach_mm", f.reach_mm);
  f.volume_margin_mm = positive(t, "volume_margin_mm", f.volume_margin_mm, true);
  f.enter_frames = int_in(t, "enter_frames", f.enter_frames, 1, 1000);
  t.reject_unknown();
}

void read_filter(TomlReader& t, vision::OneEuroParams& p) {
  p.min_cutoff_hz = positive(t, "min_cutoff_hz", p.min_cutoff_hz);
  p.beta_per_mm = positive(t, "beta_per_mm", p.beta_per_mm, true);
  p.derivative_cutoff_hz = positive(t, "derivative_cutoff_hz", p.derivative_cutoff_hz);
  p.reset_after_s = positive(t, "reset_after_s", p.reset_after_s);
  t.reject_unknown();
}

void read_calibration_keys(TomlReader& t, calibration::ProcedureConfig& c) {
  if (auto v = t.numbers("targets_mm", 12, 3 * std::size_t{64})) {
    if (v->size() % 3 != 0) t.fail("targets_mm", "must be a flat list of x, y, z triples");
    c.targets_mm.clear();
    for (std::size_t i = 0; i < v->size(); i += 3) {
      const vision::Vec3 p{(*v)[i], (*v)[i + 1], (*v)[i + 2]};
      if (!vision::finite(p) || p.z <= 0)
        t.fail("targets_mm", "every target must be finite and in front of the array (z > 0)");
      c.targets_mm.push_back(p);
    }
  }
  c.dwell_s = positive(t, "dwell_s", c.dwell_s);
  c.still_mm = positive(t, "still_mm", c.still_mm);
  c.still_px = positive(t, "still_px", c.still_px);
  c.settle_s = positive(t, "settle_s", c.settle_s, true);
  c.timeout_s = positive(t, "timeout_s", c.timeout_s);
  c.limits.max_rms_mm = positive(t, "max_rms_mm", c.limits.max_rms_mm);
  c.limits.scale_tolerance = positive(t, "scale_tolerance", c.limits.scale_tolerance);
  c.limits.min_spread_mm = positive(t, "min_spread_mm", c.limits.min_spread_mm, true);
  if (auto v = t.boolean("renew_skin")) c.renew_skin = *v;
  c.skin_fit.min_samples = int_in(t, "skin_min_samples", int(c.skin_fit.min_samples), 1, 10000000);
  t.reject_unknown();
}

void read_render(TomlReader& t, RenderConfig& r) {
  if (auto s = t.string("backend")) {
    if (*s == "auto")
      r.backend = RenderConfig::Backend::automatic;
    else if (*s == "cpu")
      r.backend = RenderConfig::Backend::cpu;
    else if (*s == "gpu")
      r.backend = RenderConfig::Backend::gpu;
    else
      t.fail("backend", R"(must be "auto", "cpu" or "gpu")");
  }
  t.reject_unknown();
}

void read_output(TomlReader& t, OutputConfig& o, const fs::path& base) {
  if (auto s = t.string("kind")) {
    if (*s == "auto")
      o.kind = OutputConfig::Kind::automatic;
    else if (*s == "kms")
      o.kind = OutputConfig::Kind::kms;
    else if (*s == "headless")
      o.kind = OutputConfig::Kind::headless;
    else
      t.fail("kind", R"(must be "auto", "kms" or "headless")");
  }
  if (auto s = t.string("device")) {
    if (s->empty()) t.fail("device", "must be a DRM card (/dev/dri/cardN) or \"auto\"");
    o.device = *s;
  }
  if (auto s = t.string("connector")) o.connector = *s;
  if (auto m = t.numbers("mode", 2, 2)) {
    const double w = (*m)[0], h = (*m)[1];
    if (w != std::floor(w) || h != std::floor(h) || w < 1 || h < 1 || w > 8192 || h > 8192)
      t.fail("mode",
             "must be [width, height] in pixels, 1..8192 (the largest panel a display may have, docs/scenes.md "
             "\"Limits\")");
    o.mode_width_px = int(w);
    o.mode_height_px = int(h);
  }
  if (auto m = t.string("modeset")) {
    if (*m != "automatic" && *m != "atomic" && *m != "legacy")
      t.fail("modeset", R"(must be "automatic", "atomic" or "legacy")");
    o.modeset = *m;
  }
  o.dir = path_key(t, "dir", o.dir, base);
  o.every = int_in(t, "every", o.every, 0, 1000000);
  o.threads = int_in(t, "threads", o.threads, 1, 64);
  o.degraded_fps = positive(t, "degraded_fps", o.degraded_fps);
  t.reject_unknown();
}

void read_simulation(TomlReader& t, SimulationConfig& s, const fs::path& base) {
  if (auto p = t.string("path")) {
    if (*p == "circle")
      s.path = SimulationConfig::Path::circle;
    else if (*p == "still")
      s.path = SimulationConfig::Path::still;
    else
      t.fail("path", R"(must be "circle" or "still")");
  }
  s.radius_mm = positive(t, "radius_mm", s.radius_mm, true);
  s.period_s = positive(t, "period_s", s.period_s);
  if (auto v = vec3(t, "center_mm")) s.center_mm = *v;
  s.depth_amplitude_mm = positive(t, "depth_amplitude_mm", s.depth_amplitude_mm, true);
  s.fps = positive(t, "fps", s.fps, true);
  s.present_s = positive(t, "present_s", s.present_s, true);
  s.absent_s = positive(t, "absent_s", s.absent_s, true);
  s.arrive_s = positive(t, "arrive_s", s.arrive_s, true);
  s.background = path_key(t, "background", s.background, base);
  if (!s.background.empty()) {
    try {  // read now, so that a bad photo is refused with the config and the last good state kept
      (void)formats::load_bgr_image(s.background);
    } catch (const std::exception& e) {
      t.fail("background", e.what());
    }
  }
  s.background_width_mm = positive(t, "background_width_mm", s.background_width_mm);
  if (auto v = vec3(t, "mount_error_deg")) s.mount_error_deg = *v;
  if (auto v = vec3(t, "mount_error_mm")) s.mount_error_mm = *v;
  s.noise_sigma = positive(t, "noise_sigma", s.noise_sigma, true);
  if (auto v = t.numbers("skin_rgb", 3, 3)) {
    for (std::size_t i = 0; i < 3; ++i) {
      const double x = (*v)[i];
      if (x != std::floor(x) || x < 0 || x > 255) t.fail("skin_rgb", "must be [r, g, b], integers 0..255");
      s.skin_rgb[i] = std::uint8_t(x);
    }
  }
  if (auto v = t.numbers("light_rgb", 3, 3)) {
    for (std::size_t i = 0; i < 3; ++i) {
      const double x = (*v)[i];
      if (!(x > 0 && x <= 4)) t.fail("light_rgb", "must be [r, g, b] gains, each in (0, 4]");
      s.light_rgb[i] = x;
    }
  }
  if (s.absent_s > 0 && s.present_s <= 0) t.fail("present_s", "must be positive when absent_s is set");
  t.reject_unknown();
}

}  // namespace

void read_config_file(const fs::path& file, DaemonConfig& c) {
  const toml::table table = formats::parse_toml_file(file);
  TomlReader top(table, file);
  const fs::path base = file.parent_path();
  if (auto t = top.table("cameras")) read_cameras(*t, c.cameras);
  if (auto t = top.table("rig")) {
    c.rig_file = path_key(*t, "file", c.rig_file, base);
    t->reject_unknown();
  }
  if (auto t = top.table("display")) {
    render::DisplayParams d = c.display.value_or(render::DisplayParams{});
    formats::read_display(*t, d);
    for (const auto& issue : render::validate(d)) formats::throw_input(file, issue.key, issue.value, issue.message);
    c.display = d;
  }
  if (auto t = top.table("scenes")) {
    c.scenes_dir = path_key(*t, "dir", c.scenes_dir, base);
    if (auto s = t->string("initial")) c.initial_scene = *s;
    t->reject_unknown();
  }
  if (auto t = top.table("limits")) {
    formats::read_scene_limits(*t, c.scene_limits);
    t->reject_unknown();
  }
  if (auto t = top.table("buttons")) read_buttons(*t, c.buttons);
  if (auto t = top.table("follow")) read_follow(*t, c.follow);
  if (auto t = top.table("filter")) read_filter(*t, c.follow.filter);
  if (auto t = top.table("calibration")) read_calibration_keys(*t, c.calibration);
  if (auto t = top.table("output")) read_output(*t, c.output, base);
  if (auto t = top.table("render")) read_render(*t, c.render);
  if (auto t = top.table("simulation")) read_simulation(*t, c.simulation, base);
  if (auto t = top.table("state")) {
    c.state_dir = path_key(*t, "dir", c.state_dir, base);
    t->reject_unknown();
  }
  if (auto t = top.table("control")) {
    c.runtime_dir = path_key(*t, "dir", c.runtime_dir, base);
    if (auto v = t->boolean("test_commands")) c.control_test_commands = *v;
    t->reject_unknown();
  }
  if (auto t = top.table("retry")) {
    c.retry_initial_s = positive(*t, "initial_s", c.retry_initial_s);
    c.retry_max_s = positive(*t, "max_s", c.retry_max_s);
    if (c.retry_max_s < c.retry_initial_s) t->fail("max_s", "must not be below initial_s");
    t->reject_unknown();
  }
  top.reject_unknown();
  if (!c.buttons.chip.empty() && c.buttons.next_scene_line.empty() && c.buttons.recalibrate_line.empty())
    formats::throw_input(file, "buttons.chip", c.buttons.chip,
                         "a chip is set but no line (set next_scene_line and/or recalibrate_line)");
  c.files.push_back(file);
}

namespace {

// The drop-ins of a configuration file: FILE.d/*.toml in name order.
std::vector<fs::path> dropin_files(const fs::path& file) {
  std::vector<fs::path> files;
  std::error_code ec;
  const fs::path dropins = file.string() + ".d";
  if (fs::is_directory(dropins, ec))
    for (const auto& e : fs::directory_iterator(dropins, ec))
      if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

DaemonConfig load_config(const fs::path& file, bool required) {
  DaemonConfig c = default_config();
  std::error_code ec;
  if (fs::exists(file, ec))
    read_config_file(file, c);
  else if (required)
    throw formats::InputError(file.string() + ": configuration file not found");
  for (const fs::path& f : dropin_files(file)) read_config_file(f, c);
  return c;
}

fs::path control_dir_of(const fs::path& file) {
  fs::path dir = default_config().runtime_dir;
  std::vector<fs::path> files{file};
  for (fs::path& f : dropin_files(file)) files.push_back(std::move(f));
  for (const fs::path& f : files) {
    try {
      const toml::table table = formats::parse_toml_file(f);
      if (const auto d = table["control"]["dir"].value<std::string>()) {
        const fs::path p = *d;
        dir = p.is_absolute() ? p : f.parent_path() / p;
      }
    } catch (const std::exception&) {
      // A file that does not parse names no directory: the others still count.
    }
  }
  return dir;
}

ReloadPlan plan_reload(const DaemonConfig& old, const DaemonConfig& next, bool first) {
  if (first) return {true, true, true, true};
  const bool simulated = next.cameras.kind == CameraConfig::Kind::simulated;
  ReloadPlan p;
  p.reopen_cameras =
      next.cameras != old.cameras || next.rig_file != old.rig_file || (simulated && next.simulation != old.simulation);
  // The panel is opened for the GPU (GBM scanout) or the CPU (dumb buffers):
  // a new backend on a panel reopens it.
  p.reopen_output =
      next.output != old.output || (next.render != old.render && next.output.kind != OutputConfig::Kind::headless);
  p.new_thread_pool = next.output.threads != old.output.threads;
  p.new_renderer = p.reopen_output || next.render != old.render;
  return p;
}

drivers::GpioButtonsConfig buttons_config(const ButtonsConfig& b) {
  drivers::GpioButtonsConfig bc;
  bc.chip = b.chip;
  bc.active_low = b.active_low;
  bc.debounce_ns = std::int64_t(b.debounce_ms * 1e6);
  bc.long_press_ns = std::int64_t(b.long_press_ms * 1e6);
  if (!b.next_scene_line.empty()) bc.buttons.push_back({"next_scene", b.next_scene_line});
  if (!b.recalibrate_line.empty()) bc.buttons.push_back({"recalibrate", b.recalibrate_line});
  return bc;
}

}  // namespace lippmann::daemon

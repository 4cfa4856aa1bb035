#include "service/daemon/config.h"

#include <algorithm>
#include <cstdlib>
#include <string_view>

#include "common/format.h"
#include "formats/errors.h"
#include "formats/toml_reader.h"
#include "service/daemon/config_schema.h"

namespace lippmann::daemon {

namespace fs = std::filesystem;
using formats::TomlReader;

DaemonConfig default_config() {
  DaemonConfig c;
  if (const char* s = std::getenv("STATE_DIRECTORY"); s && *s) c.state_dir = s;
  if (const char* r = std::getenv("RUNTIME_DIRECTORY"); r && *r) c.runtime_dir = r;
  return c;
}

bool test_hooks_built() {
#if !defined(LIPPMANN_TEST_HOOKS)
#error "LIPPMANN_TEST_HOOKS (1 or 0) comes from the CMake option of that name"
#endif
  return LIPPMANN_TEST_HOOKS != 0;
}

namespace {

// The checks that involve more than one key, on the configuration so far (the
// file just read over those before it), so a drop-in may change one key of a
// pair the main file set. The error names that file and the key's value in
// effect.
void check_across_keys(const fs::path& file, const DaemonConfig& c) {
  const auto fail = [&](std::string_view section, std::string_view key, const std::string& message) {
    formats::throw_input(file, std::string(section) + "." + std::string(key), printed_value(c, section, key), message);
  };
  if (!c.buttons.chip.empty() && c.buttons.next_scene_line.empty() && c.buttons.recalibrate_line.empty())
    fail("buttons", "chip", "a chip is set but no line (set next_scene_line and/or recalibrate_line)");
  if (const auto& v = c.follow.volume_mm) {
    // A corner read without its partner has a NaN one (config_schema.cpp).
    if (!vision::finite(v->first) || !vision::finite(v->second))
      formats::throw_input(file, vision::finite(v->first) ? "follow.volume_max_mm" : "follow.volume_min_mm", "",
                           "volume_min_mm and volume_max_mm go together");
    if (v->first.x >= v->second.x || v->first.y >= v->second.y || v->first.z >= v->second.z)
      fail("follow", "volume_max_mm", "must exceed volume_min_mm in x, y and z");
  }
  if (c.simulation.absent_s > 0 && c.simulation.present_s <= 0)
    fail("simulation", "present_s", "must be positive when absent_s is set");
  if (c.simulation.fps <= 0 && c.simulation.fps_right > 0)
    fail("simulation", "fps_right", "needs fps > 0 (fps = 0 runs both cameras as fast as they render)");
  const double fastest_fps = std::max(c.simulation.fps, c.simulation.fps_right);
  if (fastest_fps > 0 && c.simulation.exposure_ms > 1000 / fastest_fps)
    fail("simulation", "exposure_ms",
         "must not exceed the frame period of the faster camera (" + common::format_number(1000 / fastest_fps, 4) +
             " ms)");
  if (c.simulation.exposure_ms > 1000) fail("simulation", "exposure_ms", "must not exceed 1000 ms");
  if (c.retry_max_s < c.retry_initial_s) fail("retry", "max_s", "must not be below initial_s");
  if (c.test.gpu_fail != TestConfig::GpuFault::none && !c.test.hooks)
    fail("test", "gpu_fail", "needs test.hooks = true (fault injection is a test hook)");
}

}  // namespace

void read_config_file(const fs::path& file, DaemonConfig& c) {
  const toml::table table = formats::parse_toml_file(file);
  TomlReader top(table, file);
  read_config_sections(top, c, test_hooks_built());
  check_across_keys(file, c);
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

drivers::Modeset scanout_modeset(OutputConfig::Modeset m) {
  switch (m) {
    case OutputConfig::Modeset::automatic:
      return drivers::Modeset::Automatic;
    case OutputConfig::Modeset::atomic:
      return drivers::Modeset::Atomic;
    case OutputConfig::Modeset::legacy:
      return drivers::Modeset::Legacy;
  }
  return drivers::Modeset::Automatic;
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

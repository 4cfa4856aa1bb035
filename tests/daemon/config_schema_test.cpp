// The configuration's schema (service/daemon/config_schema.h): the enums'
// spellings both ways, the modeset alias, every key refusing a wrong value
// with file, key and value, unknown keys, the checks across keys, [test]
// without hooks, and print_config read back giving the same configuration.
// That docs/daemon.md's table is the schema's is the ctest daemon_config_docs.

#include "service/daemon/config_schema.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "formats/errors.h"
#include "formats/toml_reader.h"
#include "service/daemon/config.h"
#include "service/daemon/config_enums.h"
#include "tests/common/test_files.h"

namespace lippmann::daemon {
namespace {

namespace fs = std::filesystem;
using lippmann::test::temp_dir;
using lippmann::test::write;

/// The error load_config gives for a file of `text` ("" when it loads).
std::string error_of(const fs::path& file, const std::string& text) {
  write(file, text);
  try {
    load_config(file, true);
  } catch (const formats::InputError& e) {
    return e.what();
  }
  return "";
}

DaemonConfig loaded(const fs::path& file, const std::string& text) {
  write(file, text);
  return load_config(file, true);
}

// ------------------------------------------------------------------ enums

/// Every value's printed spelling reads back as the value, in the table and
/// through a file (`section`.`key`, filled into `field`; `also`: other keys
/// of the section it needs).
template <class E, class Field>
void spellings_read_back(const std::string& section, const std::string& key, Field field,
                         const std::string& also = "") {
  const fs::path file = temp_dir("config_enums") / "lippmann.toml";
  for (const Spelling<E>& s : spellings(E{})) {
    const auto back = spelling_to<E>(to_string(s.value));
    ASSERT_TRUE(back.has_value()) << section << "." << key << ": " << s.text;
    EXPECT_EQ(back->value, s.value) << s.text;
    EXPECT_FALSE(back->deprecated) << "printed as a deprecated spelling: " << s.text;
    std::string text = "[" + section + "]\n";
    text.append(also).append(key).append(" = \"").append(s.text).append("\"\n");
    const DaemonConfig c = loaded(file, text);
    EXPECT_EQ(field(c), s.value) << s.text;
    EXPECT_NE(print_config(c).find(key + " = \"" + to_string(s.value) + "\"\n"), std::string::npos) << s.text;
  }
  EXPECT_NE(error_of(file, "[" + section + "]\n" + key + " = \"bogus\"\n")
                .find(file.string() + ": " + section + "." + key + " = 'bogus': must be " + offered_spellings<E>()),
            std::string::npos);
}

TEST(ConfigEnums, EverySpellingReadsBackAsItsValueAndPrintsAsItsOne) {
  spellings_read_back<CameraConfig::Kind>("cameras", "source", [](const DaemonConfig& c) { return c.cameras.kind; });
  spellings_read_back<OutputConfig::Kind>("output", "kind", [](const DaemonConfig& c) { return c.output.kind; });
  spellings_read_back<OutputConfig::Modeset>("output", "modeset",
                                             [](const DaemonConfig& c) { return c.output.modeset; });
  spellings_read_back<RenderConfig::Backend>("render", "backend",
                                             [](const DaemonConfig& c) { return c.render.backend; });
  spellings_read_back<SimulationConfig::Path>("simulation", "path",
                                              [](const DaemonConfig& c) { return c.simulation.path; });
  spellings_read_back<SimulationConfig::Jitter>("simulation", "jitter_distribution",
                                                [](const DaemonConfig& c) { return c.simulation.jitter_distribution; });
  spellings_read_back<drivers::TimestampSource>("simulation", "timestamps",
                                                [](const DaemonConfig& c) { return c.simulation.timestamps; });
  if (test_hooks_built())
    spellings_read_back<TestConfig::GpuFault>(
        "test", "gpu_fail", [](const DaemonConfig& c) { return c.test.gpu_fail; }, "hooks = true\n");
  // "auto" is the one spelling of the daemon's own choice.
  EXPECT_EQ(to_string(OutputConfig::Kind::automatic), "auto");
  EXPECT_EQ(to_string(OutputConfig::Modeset::automatic), "auto");
  EXPECT_EQ(to_string(RenderConfig::Backend::automatic), "auto");
  EXPECT_EQ(offered_spellings<CameraConfig::Kind>(), R"("simulated", "v4l2" or "libcamera")");
}

TEST(ConfigEnums, ModesetAutomaticIsADeprecatedAliasOfAuto) {
  const fs::path file = temp_dir("config_modeset") / "lippmann.toml";
  const DaemonConfig c = loaded(file, "[output]\nmodeset = \"automatic\"\n");
  EXPECT_EQ(c.output.modeset, OutputConfig::Modeset::automatic);
  EXPECT_NE(print_config(c).find("modeset = \"auto\"\n"), std::string::npos);
  EXPECT_EQ(print_config(c).find("automatic"), std::string::npos);
  // Offered without the alias; the documentation names it.
  EXPECT_EQ(offered_spellings<OutputConfig::Modeset>(), R"("auto", "atomic" or "legacy")");
  EXPECT_NE(config_keys_markdown().find(R"(("automatic": deprecated, read as "auto"))"), std::string::npos);
  // The driver's enum, one for one.
  EXPECT_EQ(scanout_modeset(OutputConfig::Modeset::automatic), drivers::Modeset::Automatic);
  EXPECT_EQ(scanout_modeset(OutputConfig::Modeset::atomic), drivers::Modeset::Atomic);
  EXPECT_EQ(scanout_modeset(OutputConfig::Modeset::legacy), drivers::Modeset::Legacy);
}

// ------------------------------------------------------------------ refusals

TEST(ConfigSchema, UnknownKeysAndTablesAreRefusedNamingTheFileAndTheKey) {
  const fs::path file = temp_dir("config_unknown") / "lippmann.toml";
  const std::string f = file.string() + ": ";
  EXPECT_EQ(error_of(file, "[output]\nmodeset = \"atomic\"\nmodeset_s = 1\n"), f + "output.modeset_s = 1: unknown key");
  EXPECT_EQ(error_of(file, "[camera]\nsource = \"v4l2\"\n"), f + "camera = { 'source' = 'v4l2' }: unknown key");
  EXPECT_EQ(error_of(file, "[limits]\nlayer = 3\n"), f + "limits.layer = 3: unknown key");
  EXPECT_EQ(error_of(file, "[display]\nlens = 3\n"), f + "display.lens = 3: unknown key");
  // control.test_commands is [test] hooks now.
  EXPECT_EQ(error_of(file, "[control]\ntest_commands = true\n"), f + "control.test_commands = true: unknown key");
  EXPECT_EQ(error_of(file, "cameras = 3\n"), f + "cameras = 3: must be a table");
}

TEST(ConfigSchema, EveryKeyRefusesAValueOfTheWrongTypeNamingTheFileTheKeyAndTheValue) {
  const fs::path file = temp_dir("config_types") / "lippmann.toml";
  std::size_t keys = 0;
  for (const ConfigSection& s : config_schema()) {
    for (const ConfigKey& k : s.keys) {
      const std::string m = error_of(file, "[" + s.name + "]\n" + k.name + " = { x = 1 }\n");
      EXPECT_EQ(m.rfind(file.string() + ": " + s.name + "." + k.name + " = { 'x' = 1 }: must be ", 0), 0u) << m;
      ++keys;
    }
  }
  EXPECT_GE(keys, 70u);
}

TEST(ConfigSchema, EveryKindRefusesAValueOutOfItsRangeNamingTheFileTheKeyAndTheValue) {
  const fs::path file = temp_dir("config_ranges") / "lippmann.toml";
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"[follow]\nreach_mm = 0", "follow.reach_mm = 0: must be positive"},
           {"[follow]\nidle_hold_s = -0.5", "follow.idle_hold_s = -0.5: must be zero or positive"},
           {"[cameras]\nmax_skew_ms = nan", "cameras.max_skew_ms = nan: must be positive"},
           {"[cameras]\nstall_s = inf", "cameras.stall_s = inf: must be zero or positive"},
           {"[output]\nthreads = 65", "output.threads = 65: must be between 1 and 64"},
           {"[output]\nthreads = 2.0", "output.threads = 2.0: must be an integer"},
           {"[output]\ndevice = \"\"", R"(output.device = '': must be a DRM card (/dev/dri/cardN) or "auto")"},
           {"[output]\nmodeset = \"fast\"", R"(output.modeset = 'fast': must be "auto", "atomic" or "legacy")"},
           {"[output]\nmode = [1024, 0]", "output.mode = [ 1024, 0 ]: must be [width, height] in pixels, 1..8192"},
           {"[cameras]\nsize_px = [641, 480]",
            "cameras.size_px = [ 641, 480 ]: must be [w, h] with 16..8192 pixels and an even width"},
           {"[cameras]\nauto_white_balance = 1", "cameras.auto_white_balance = 1: must be true or false"},
           {"[cameras]\nleft = 0", "cameras.left = 0: must be a string"},
           {"[cameras]\npower_line_hz = 55", "cameras.power_line_hz = 55: must be 0, 50 or 60"},
           {"[cameras]\npower_line_hz = \"50\"", "cameras.power_line_hz = '50': must be an integer"},
           {"[cameras]\nlock_controls = 1", "cameras.lock_controls = 1: must be true or false"},
           {"[cameras]\nsettle_s = 61", "cameras.settle_s = 61: must be between 0 and 60"},
           {"[follow]\ndepth_range_mm = [40, 6]",
            "follow.depth_range_mm = [ 40, 6 ]: must be [near, far] with near < far, within +-1000 mm"},
           {"[simulation]\ncenter_mm = [0, 0]", "simulation.center_mm = [ 0, 0 ]: must be an array of 3 numbers"},
           {"[simulation]\ncenter_mm = [0, 0, inf]", "simulation.center_mm = [ 0, 0, inf ]: must be finite"},
           {"[simulation]\nbackground = \"no-such-wall.jpg\"", "simulation.background = 'no-such-wall.jpg': "},
           {"[simulation]\nskin_rgb = [1, 2, 3.5]", "simulation.skin_rgb = [ 1, 2, 3.5 ]: must be [r, g, b], integers"},
           {"[simulation]\nlight_rgb = [1, 5, 1]", "simulation.light_rgb = [ 1, 5, 1 ]: must be [r, g, b] gains"},
           {"[simulation]\ncamera = \"fisheye\"", "simulation.camera = 'fisheye': must be clean, webcam"},
           {"[simulation]\nskew_ms = -1500", "simulation.skew_ms = -1500: must be between -1000 and 1000"},
           {"[simulation]\ntransfer_ms = -1", "simulation.transfer_ms = -1: must be between 0 and 1000"},
           {"[simulation]\njitter_ms = 101", "simulation.jitter_ms = 101: must be between 0 and 100"},
           {"[simulation]\nexposure_ms = 0", "simulation.exposure_ms = 0: must be positive"},
           {"[simulation]\nfps_right = -30", "simulation.fps_right = -30: must be zero or positive"},
           {"[simulation]\nseed = -1", "simulation.seed = -1: must be between 0 and 4294967295"},
           {"[simulation]\ntimestamps = \"unknown\"",
            R"(simulation.timestamps = 'unknown': must be "start_of_exposure" or "end_of_frame")"},
           {"[calibration]\ntargets_mm = [0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, -1]",
            "calibration.targets_mm = [ 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, -1 ]: every target must be finite and in "
            "front of the array (z > 0)"},
           {"[calibration]\ntargets_mm = [0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0]",
            "calibration.targets_mm = [ 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0 ]: must be a flat list of x, y, z "
            "triples"},
           {"[rig]\nfile = 3", "rig.file = 3: must be a string"},
           {"[test]\ngpu_fail = \"smoke\"", R"(test.gpu_fail = 'smoke': must be "none", "context", "draw" or "crash")"},
           {"[limits]\nlayers = 0", "limits.layers = 0: must be an integer between 1 and 256"},
           {"[display]\nfocal_mm = -1", "display.focal_mm = -1"},
       }) {
    const std::string m = error_of(file, text + "\n");
    EXPECT_EQ(m.rfind(file.string() + ": " + message, 0), 0u) << text << "\n -> " << m;
  }
}

TEST(ConfigSchema, ChecksAcrossKeysComeAfterTheFileOnTheConfigurationSoFar) {
  const fs::path d = temp_dir("config_across");
  const fs::path file = d / "lippmann.toml", dropin = d / "lippmann.toml.d/50-more.toml";
  const std::string f = file.string() + ": ";
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"[buttons]\nchip = \"gpiochip0\"\n",
            R"(buttons.chip = "gpiochip0": a chip is set but no line (set next_scene_line and/or recalibrate_line))"},
           {"[follow]\nvolume_min_mm = [-1, -1, -1]\n",
            "follow.volume_max_mm: volume_min_mm and volume_max_mm go together"},
           {"[follow]\nvolume_max_mm = [1, 1, 1]\n",
            "follow.volume_min_mm: volume_min_mm and volume_max_mm go together"},
           {"[follow]\nvolume_min_mm = [-1, -1, -1]\nvolume_max_mm = [1, 1, -1]\n",
            "follow.volume_max_mm = [1, 1, -1]: must exceed volume_min_mm in x, y and z"},
           {"[simulation]\nabsent_s = 2\n", "simulation.present_s = 0: must be positive when absent_s is set"},
           {"[retry]\ninitial_s = 4\nmax_s = 2\n", "retry.max_s = 2: must not be below initial_s"},
           {"[simulation]\nfps = 0\nfps_right = 15\n",
            "simulation.fps_right = 15: needs fps > 0 (fps = 0 runs both cameras as fast as they render)"},
           {"[simulation]\nfps_right = 60\nexposure_ms = 20\n",
            "simulation.exposure_ms = 20: must not exceed the frame period of the faster camera (16.67 ms)"},
           {"[simulation]\nfps = 0\nexposure_ms = 1001\n", "simulation.exposure_ms = 1001: must not exceed 1000 ms"},
       })
    EXPECT_EQ(error_of(file, text), f + message) << text;

  // A drop-in changes one key of a pair the file set, and is named when the pair is wrong.
  write(file, "[follow]\nvolume_min_mm = [-1, -1, -1]\nvolume_max_mm = [1, 1, 1]\n[retry]\ninitial_s = 1\nmax_s = 8\n");
  write(dropin, "[follow]\nvolume_max_mm = [2, 2, 2]\n");
  const DaemonConfig c = load_config(file, true);
  ASSERT_TRUE(c.follow.volume_mm.has_value());
  EXPECT_EQ(c.follow.volume_mm->first.x, -1);
  EXPECT_EQ(c.follow.volume_mm->second.x, 2);
  write(dropin, "[retry]\nmax_s = 0.5\n");
  try {
    load_config(file, true);
    ADD_FAILURE() << "accepted retry.max_s below initial_s";
  } catch (const formats::InputError& e) {
    EXPECT_EQ(std::string(e.what()), dropin.string() + ": retry.max_s = 0.5: must not be below initial_s");
  }
}

TEST(ConfigSchema, TheTestSectionIsRefusedWithoutHooksAndGpuFailNeedsThem) {
  const fs::path file = temp_dir("config_test") / "lippmann.toml";
  const std::string f = file.string() + ": ";
  const std::string no_hooks = "this build has no test hooks (built with LIPPMANN_TEST_HOOKS=OFF)";
  // A build without hooks, whichever this one is: only the defaults pass.
  const auto read_without_hooks = [&](const std::string& text) {
    const toml::table table = formats::parse_toml(text, file);
    formats::TomlReader top(table, file);
    DaemonConfig c;
    read_config_sections(top, c, false);
    return c;
  };
  EXPECT_EQ(read_without_hooks("[test]\nhooks = false\ngpu_fail = \"none\"\n").test, TestConfig{});
  const auto refused = [&](const std::string& value) { return f + value + ": " + no_hooks; };
  for (const auto& [text, value] :
       std::vector<std::pair<std::string, std::string>>{{"[test]\nhooks = true\n", "test.hooks = true"},
                                                        {"[test]\ngpu_fail = \"draw\"\n", "test.gpu_fail = 'draw'"}}) {
    try {
      read_without_hooks(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const formats::InputError& e) {
      EXPECT_EQ(std::string(e.what()), refused(value)) << text;
    }
  }

  if (test_hooks_built()) {
    EXPECT_EQ(error_of(file, "[test]\ngpu_fail = \"context\"\n"),
              f + R"(test.gpu_fail = "context": needs test.hooks = true (fault injection is a test hook))");
    const DaemonConfig c = loaded(file, "[test]\nhooks = true\ngpu_fail = \"draw\"\n");
    EXPECT_EQ(c.test, (TestConfig{true, TestConfig::GpuFault::draw}));
  } else {
    EXPECT_EQ(error_of(file, "[test]\nhooks = true\n"), refused("test.hooks = true"));
  }
}

// ------------------------------------------------------------------ printing

// Every key away from its default (the test checks that it is): a key added
// to the schema and not here fails below, naming it.
std::string every_key_changed() {
  const std::string image = std::string(LIPPMANN_SOURCE_DIR) + "/scenes/default/boat.png";
  std::string text = R"([cameras]
source = "v4l2"
left = "/dev/v4l/by-id/left"
right = "cam \"right\"\tone"
size_px = [1280, 720]
fps = 60
max_skew_ms = 12.5
stall_s = 0
auto_white_balance = false
lock_controls = false
settle_s = 4.5
power_line_hz = 50
[rig]
file = "/etc/lippmann/rig.toml"
[display]
panel_px = [800, 600]
lens_count = [100, 80]
pixel_pitch_mm = 0.2
lens_pitch_mm = 1.25
focal_mm = 3.25
gap_mm = 3.5
panel_offset_mm = [0.5, -0.25]
viewer_distance_mm = 600
rotation_deg = 1.5
lens_pitch_px = [6.25, 6.5]
[scenes]
dir = "/srv/scenes"
initial = "fields"
[limits]
image_file_mib = 32
image_px = 1000000
layers = 9
scene_px = 5000000
[buttons]
chip = "gpiochip1"
next_scene_line = "3"
recalibrate_line = "BUTTON_B"
active_low = false
debounce_ms = 0
long_press_ms = 900
[follow]
idle_hold_s = 0.25
follow_depth = false
depth_range_mm = [-5, 55.5]
volume_min_mm = [-100, -80, -20]
volume_max_mm = [100, 80, 150]
reach_mm = 180
volume_margin_mm = 0
enter_frames = 7
[filter]
estimator = "kalman"
min_cutoff_hz = 1.5
beta_per_mm = 0
derivative_cutoff_hz = 2
reset_after_s = 0.75
noise_lateral_mm = 0.25
noise_depth_mm = 2.5
process_noise = 5000
process_noise_depth = 2e6
gate_low_mm_s = 10
gate_high_mm_s = 120
max_horizon_s = 0.08
skew_model = "velocity"
[calibration]
targets_mm = [-10, -10, 10, 10, -10, 20, 10, 10, 10, -10, 10, 20]
dwell_s = 0.75
still_mm = 2
still_px = 3
settle_s = 0
timeout_s = 30
max_rms_mm = 3
scale_tolerance = 0.1
min_spread_mm = 0
renew_skin = false
skin_min_samples = 500
[output]
kind = "kms"
device = "/dev/dri/card1"
connector = "HDMI-A-1"
modeset = "legacy"
mode = [1920, 1080]
dir = "/tmp/out"
every = 0
threads = 4
degraded_fps = 2.5
[render]
backend = "gpu"
[simulation]
path = "still"
radius_mm = 0
period_s = 4
center_mm = [1, -2, 30]
depth_amplitude_mm = 0
seed = 7
fps = 25
fps_right = 12.5
skew_ms = -4
exposure_ms = 20
transfer_ms = 30
timestamps = "end_of_frame"
jitter_ms = 1
jitter_distribution = "uniform"
present_s = 3
absent_s = 1.5
arrive_s = 0
background = ")" + image +
                     R"("
background_width_mm = 1500
mount_error_deg = [1, -2, 0.5]
mount_error_mm = [5, 0, -3]
noise_sigma = 0
skin_rgb = [200, 150, 120]
light_rgb = [1.25, 1, 0.7]
camera = "webcam-jumping"
[state]
dir = "/var/lib/other"
slots_report = "/run/other-slots/status.json"
[control]
dir = "/run/other"
[retry]
initial_s = 0.25
max_s = 4
)";
  if (test_hooks_built()) text += "[test]\nhooks = true\ngpu_fail = \"context\"\n";
  return text;
}

TEST(ConfigSchema, PrintConfigReadsBackTheSame) {
  const fs::path d = temp_dir("config_print");
  const DaemonConfig defaults{};
  for (const DaemonConfig& original : {defaults, loaded(d / "every.toml", every_key_changed())}) {
    const std::string printed = print_config(original);
    DaemonConfig back = loaded(d / "printed.toml", printed);
    EXPECT_EQ(back.files, std::vector<fs::path>{d / "printed.toml"});
    back.files = original.files;
    EXPECT_EQ(print_config(back), printed);
    EXPECT_EQ(back.cameras, original.cameras);
    EXPECT_EQ(back.display, original.display);
    EXPECT_EQ(back.output, original.output);
    EXPECT_EQ(back.render, original.render);
    EXPECT_EQ(back.simulation, original.simulation);
    EXPECT_EQ(back.test, original.test);
  }

  // The sample moves every key, so the round trip above covers each one.
  const DaemonConfig changed = loaded(d / "every.toml", every_key_changed());
  for (const ConfigSection& s : config_schema()) {
    if (s.delegated) {
      EXPECT_NE(s.delegated->print(changed), s.delegated->print(defaults)) << s.name;
      continue;
    }
    if (s.test_only && !test_hooks_built()) continue;
    for (const ConfigKey& k : s.keys)
      EXPECT_NE(k.print(changed), k.print(defaults)) << s.name << "." << k.name << " is not in every_key_changed()";
  }
}

TEST(ConfigSchema, PrintConfigListsEveryKeyAndTheFilesRead) {
  const fs::path file = temp_dir("config_list") / "lippmann.toml";
  const std::string printed = print_config(loaded(file, "[cameras]\nfps = 15\n"));
  EXPECT_EQ(
      printed.rfind(
          "# lippmannd's configuration in effect: the defaults, then these files:\n#   \"" + file.string() + "\"\n", 0),
      0u)
      << printed;
  EXPECT_NE(printed.find("\n[cameras]\nsource = \"simulated\"\n"), std::string::npos) << printed;
  EXPECT_NE(printed.find("\nfps = 15\n"), std::string::npos) << printed;
  EXPECT_NE(printed.find("\n# auto_white_balance: unset\n"), std::string::npos) << printed;
  EXPECT_NE(printed.find("\n# [display]: unset, each scene's own\n"), std::string::npos) << printed;
  for (const ConfigSection& s : config_schema())
    for (const ConfigKey& k : s.keys)
      EXPECT_TRUE(printed.find("\n" + k.name + " = ") != std::string::npos ||
                  printed.find("\n# " + k.name + ": unset\n") != std::string::npos)
          << s.name << "." << k.name;
}

}  // namespace
}  // namespace lippmann::daemon

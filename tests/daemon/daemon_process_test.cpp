// lippmannd as a process: the simulated closed loop (the boat follows the
// synthetic fingertip, measured on the presented frames by reconstruction),
// the control socket (status, next-scene past a broken scene, screenshot,
// recalibrate), sd_notify against a socket the test binds (READY after the
// first frame, WATCHDOG while frames flow, none while the loop is stalled),
// SIGHUP with a broken config, degraded mode, idle -> home, bad config exit 2.

#include "tests/daemon/daemon_process.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "formats/calibration_file.h"
#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "render/reconstruct.h"
#include "service/daemon/simulated_stereo.h"
#include "synth/scene_art.h"
#include "tests/daemon/notify_sink.h"

namespace lippmann::daemon::test {
namespace {

using nlohmann::json;

vision::Vec3 vec(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// ------------------------------------------------------------------ measuring the boat on a frame

/// Lens cells of the view from direction (ax, 0) (a far viewer sees, through
/// each lens, the front-most layer along the ray through the lens centre)
/// where the frame differs from the beach alone: the boat's silhouette; its
/// centroid in mm on the lens grid.
struct BoatMeasure {
  int cells = 0;
  double x_mm = 0, y_mm = 0;
};

BoatMeasure boat_in_view(const render::ImageRGBA8& eia, const render::ImageRGBA8& beach_view,
                         const render::DisplayParams& d, double ax_rad) {
  const render::ImageRGBA8 view = render::reconstruct_view(eia, d, ax_rad, 0, 1);
  BoatMeasure m;
  for (int j = 0; j < view.height; ++j)
    for (int i = 0; i < view.width; ++i) {
      const std::uint8_t *a = view.at(i, j), *b = beach_view.at(i, j);
      if (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) < 40) continue;
      ++m.cells;
      m.x_mm += render::lens_center_x_mm(d, i);
      m.y_mm += render::lens_center_y_mm(d, j);
    }
  if (m.cells) {
    m.x_mm /= m.cells;
    m.y_mm /= m.cells;
  }
  return m;
}

TEST(Lippmannd, SimulatedLoopTheBoatFollowsTheSyntheticFingertip) {
  DaemonProcess d("follow");
  // The user comes after 2 s: the cameras see the room first, which the
  // tracker's background model learns (6 frames; 60 frames at 30 fps, and
  // at least 8 in the sanitizer build, whose loop runs at about 6 frames a
  // second: an arrival after 0.5 s came before the room was learned there).
  d.write_config(d.config_text("[output]\nevery = 6\n[simulation]\nperiod_s = 6\narrive_s = 2\n"));
  d.start({"--simulate", "--output-dir", (d.dir() / "out").string(), "--max-frames", "120"});
  ASSERT_EQ(d.wait(120), 0) << d.log();

  // The status summary.
  std::ifstream sin(d.dir() / "out" / "status.json");
  const json status = json::parse(sin);
  EXPECT_EQ(status["frames"], 120);
  EXPECT_EQ(status["scene"], "default");
  EXPECT_GT(status["fps"].get<double>(), 0.5);
  for (const char* k : {"capture_to_present", "track", "render", "present"}) {
    EXPECT_GT(status["latency_ms"][k]["p50"].get<double>(), 0.0) << k;
    EXPECT_GE(status["latency_ms"][k]["p99"].get<double>(), status["latency_ms"][k]["p50"].get<double>()) << k;
  }

  // Per-frame ground truth.
  std::map<int, json> frames;
  std::ifstream fin(d.dir() / "out" / "frames.jsonl");
  for (std::string line; std::getline(fin, line);) {
    const json j = json::parse(line);
    frames[j["frame"].get<int>()] = j;
  }
  ASSERT_EQ(frames.size(), 120u);
  // Before the user comes: no hand, the boat at home.
  EXPECT_TRUE(frames.at(6)["truth_display_mm"].is_null()) << frames.at(6);

  // The boat's displayed position, from two views of each presented frame:
  // from direction a a layer at (x, z) appears at x - z tan(a), so the mean of
  // the views at -a and +a gives x (and y) and their difference gives z.
  // Offsets are taken against the boat rendered at its home (0, 0, 18), which
  // removes the silhouette's own offset from its centre.
  formats::LoadedScene scene = formats::finish_scene(synth::default_scene(), "default");
  const render::DisplayParams& disp = scene.scene.display;
  formats::LoadedScene beach = scene;
  beach.scene.layers.erase(beach.scene.layers.begin());  // the boat is layer 0
  render::CpuRenderer beach_r(beach.scene, beach.effects);
  beach_r.render();
  render::CpuRenderer home_r(scene.scene, scene.effects);
  home_r.render();
  const double a = 8.0 * vision::kPi / 180.0;
  std::array<render::ImageRGBA8, 2> beach_view;
  std::array<BoatMeasure, 2> home;
  for (int k = 0; k < 2; ++k) {
    beach_view[std::size_t(k)] = render::reconstruct_view(beach_r.frame(), disp, k ? a : -a, 0, 1);
    home[std::size_t(k)] = boat_in_view(home_r.frame(), beach_view[std::size_t(k)], disp, k ? a : -a);
    ASSERT_GT(home[std::size_t(k)].cells, 100);
  }

  // The pipeline and the One Euro filter lag the fingertip by about a frame,
  // so the bounds allow for the distance it moves in one frame at the loop's
  // measured rate: 0.9 and 0.4 mm at 30 fps, 4.4 and 2.1 mm in the sanitizer
  // build's ~6 fps (where a fixed 6 mm in z failed once by 0.28 mm). The
  // simulated path: a 25 mm circle in 6 s, z +- 6 mm twice per turn.
  const double frame_s = 1.0 / std::max(status["fps"].get<double>(), 0.5);
  const double lag_xy = 2 * vision::kPi * 25 / 6 * frame_s, lag_z = 6 * 2 * (2 * vision::kPi / 6) * frame_s;
  int measured = 0;
  double worst_xy = 0, worst_z = 0;
  for (int f = 84; f <= 120; f += 6) {
    char name[32];
    static_cast<void>(std::snprintf(name, sizeof name, "frame_%06d.png", f));  // any int fits
    const fs::path png = d.dir() / "out" / "frames" / name;
    if (!fs::exists(png)) continue;  // the writer was busy: that frame was skipped
    const json& j = frames.at(f);
    ASSERT_FALSE(j["truth_display_mm"].is_null());
    const vision::Vec3 truth = vec(j["truth_display_mm"]);
    const render::ImageRGBA8 eia = formats::load_image(png);
    std::array<double, 2> dx{}, dy{};
    for (int k = 0; k < 2; ++k) {
      const BoatMeasure b = boat_in_view(eia, beach_view[std::size_t(k)], disp, k ? a : -a);
      ASSERT_GT(b.cells, home[std::size_t(k)].cells / 2) << "frame " << f << ": no boat on the panel";
      dx[std::size_t(k)] = b.x_mm - home[std::size_t(k)].x_mm;
      dy[std::size_t(k)] = b.y_mm - home[std::size_t(k)].y_mm;
    }
    const double bx = (dx[0] + dx[1]) / 2, by = (dy[0] + dy[1]) / 2;
    const double bz = 18.0 + (dx[0] - dx[1]) / (2 * std::tan(a));
    const double exy = std::hypot(bx - truth.x, by - truth.y), ez = std::abs(bz - truth.z);
    worst_xy = std::max(worst_xy, exy);
    worst_z = std::max(worst_z, ez);
    ++measured;
    // Tolerances: tracking (1-2 mm across at 450 mm from the cameras), the One
    // Euro filter's lag at up to 30 mm/s, one lens pitch (1.08 mm) of view
    // sampling; depth from stereo is coarser (dZ = Z^2 / (f b) = 3.7 mm per
    // pixel of disparity at 450 mm) and from the views' parallax too.
    EXPECT_LT(exy, 5.0 + lag_xy) << "frame " << f << ": boat at (" << bx << ", " << by << "), fingertip at (" << truth.x
                                 << ", " << truth.y << ")";
    EXPECT_LT(ez, 6.0 + lag_z) << "frame " << f << ": boat at z " << bz << ", fingertip at z " << truth.z;
  }
  EXPECT_GE(measured, 3);
  std::cout << "[ measured ] " << measured << " frames: worst xy error " << worst_xy << " mm, worst z error " << worst_z
            << " mm (bounds " << 5.0 + lag_xy << " and " << 6.0 + lag_z << " mm at " << 1 / frame_s << " fps)\n";
}

// ------------------------------------------------------------------ control socket

TEST(Lippmannd, ControlSocketStatusNextSceneSkipsABrokenSceneScreenshot) {
  DaemonProcess d("control");
  const fs::path scenes = d.dir() / "scenes";
  fs::create_directories(scenes / "broken");
  std::ofstream(scenes / "broken" / "scene.toml")
      << "[[layer]]\nname = \"ghost\"\nimage = \"missing.png\"\ndepth_mm = 5\nsize_mm = [10]\n";
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "default", scenes / "default");
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "fields", scenes / "fields");
  d.write_config(d.config_text("", scenes.string()));
  d.start({"--simulate"});
  json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 2; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["scene"], "default");
  EXPECT_EQ(s["scenes"], json::array({"default", "broken", "fields"}));
  for (const char* k : {"state", "fingertip", "fps", "latency_ms", "layer_mm", "calibration"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_TRUE(s["state"] == "tracking" || s["state"] == "idle") << s["state"];

  // The socket is for the service's user and group only.
  EXPECT_EQ(fs::status(d.socket()).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::group_write);

  // Scenes load off the loop: the reply says it is loading, status shows it when it is on.
  json r = d.request("next-scene");
  EXPECT_EQ(r["ok"], true) << r;
  s = d.wait_for([](const json& j) { return j["scene"] == "fields"; }, 20);  // broken was skipped
  ASSERT_FALSE(s.is_null()) << d.log();
  ASSERT_EQ(s["scene_errors"].size(), 1u);
  EXPECT_NE(s["scene_errors"][0].get<std::string>().find("missing.png"), std::string::npos);
  r = d.request("next-scene");
  EXPECT_FALSE(d.wait_for([](const json& j) { return j["scene"] == "default"; }, 20).is_null());  // wrapped around

  // The lippmann ctl client writes the panel's current frame.
  const fs::path shot = d.dir() / "shot.png";
  const std::string cmd = std::string(LIPPMANN_BIN) + " ctl --socket " + d.socket().string() + " screenshot " +
                          shot.string() + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const render::ImageRGBA8 img = formats::load_image(shot);
  EXPECT_EQ(img.width, 1024);
  EXPECT_EQ(img.height, 768);
  EXPECT_EQ(d.request("bogus")["ok"], false);
  EXPECT_EQ(d.request("next-scene")["ok"], true);  // still alive

  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

namespace {

/// Runs `lippmannd ctl ARGS` (stdout and stderr to files in `dir`): its exit
/// status, stdout and stderr.
std::tuple<int, std::string, std::string> daemon_ctl(const fs::path& dir, const std::string& args) {
  const fs::path out = dir / "ctl.out", err = dir / "ctl.err";
  const std::string cmd =
      std::string(LIPPMANND_BIN) + " ctl " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read_text(out), read_text(err)};
}

}  // namespace

// The board image without lippmann-tools (arm64: the tool is not cross-built,
// docs/arm64.md) queries, switches and reads back the daemon with the
// daemon's own binary: `lippmannd ctl` is `lippmann ctl`.
TEST(Lippmannd, TheDaemonsOwnCtlQueriesSwitchesAndReadsBackWithoutTheTool) {
  DaemonProcess d("daemon_ctl");
  d.write_config(d.config_text(""));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 2; }, 30).is_null()) << d.log();
  const std::string sock = "--socket '" + d.socket().string() + "'";

  auto [rc, out, err] = daemon_ctl(d.dir(), sock + " status");
  ASSERT_EQ(rc, 0) << err;
  const json s = json::parse(out, nullptr, false);
  ASSERT_FALSE(s.is_discarded()) << out;
  EXPECT_GE(s["frames"].get<int>(), 2) << out;
  EXPECT_EQ(s["scene"], "default") << out;

  std::tie(rc, out, err) = daemon_ctl(d.dir(), sock + " align on");
  EXPECT_EQ(rc, 0) << err;
  EXPECT_FALSE(d.wait_for([](const json& j) { return j["registration"]["align"] == "on"; }, 10).is_null()) << d.log();
  std::tie(rc, out, err) = daemon_ctl(d.dir(), sock + " align off");
  EXPECT_EQ(rc, 0) << err;

  const fs::path shot = d.dir() / "shot.png";
  std::tie(rc, out, err) = daemon_ctl(d.dir(), sock + " screenshot '" + shot.string() + "'");
  ASSERT_EQ(rc, 0) << err;
  EXPECT_NE(out.find("wrote " + shot.string()), std::string::npos) << out;
  EXPECT_EQ(formats::load_image(shot).width, 1024);

  // A refusal and a missing daemon: exit 1 with the reason, a usage error 2;
  // none of them starts a daemon.
  std::tie(rc, out, err) = daemon_ctl(d.dir(), sock + " align pitch-x = nonsense");
  EXPECT_EQ(rc, 1) << out << err;
  EXPECT_NE(err.find("ctl: "), std::string::npos) << err;
  std::tie(rc, out, err) = daemon_ctl(d.dir(), "--socket '" + (d.dir() / "none.sock").string() + "' status");
  EXPECT_EQ(rc, 1) << out << err;
  EXPECT_NE(err.find((d.dir() / "none.sock").string()), std::string::npos) << err;
  std::tie(rc, out, err) = daemon_ctl(d.dir(), sock + " no-such-verb");
  EXPECT_EQ(rc, 2) << out << err;
  std::tie(rc, out, err) = daemon_ctl(d.dir(), sock);
  EXPECT_EQ(rc, 2) << out << err;

  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

// status.slots (docs/image.md, "Updates"): the board image's slot report,
// read at each status; none there, null; a broken one, an error naming the
// file, and the daemon goes on.
TEST(Lippmannd, StatusShowsTheSlotReportReadAtEachRequest) {
  DaemonProcess d("slots");
  const fs::path report = d.dir() / "slots.json";
  std::string cfg = d.config_text("");
  const std::string state = "[state]\n";
  cfg.insert(cfg.find(state) + state.size(), "slots_report = \"" + report.string() + "\"\n");
  d.write_config(cfg);
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 1; }, 30).is_null()) << d.log();
  EXPECT_TRUE(d.status()["slots"].is_null()) << d.status().dump();

  std::ofstream(report)
      << R"({"booted": "B", "grubenv": {"ORDER": "B A", "A_OK": "1", "A_TRY": "0", "B_OK": "1", "B_TRY": "1"},
    "failures": [], "rauc": {"slots": [{"rootfs.1": {"bootname": "B", "boot_status": "good",
      "slot_status": {"bundle": {"version": "9.9.9"}}}}]}})";
  const json s = d.status()["slots"];
  EXPECT_EQ(s["booted"], "B") << s.dump();
  EXPECT_EQ(s["version"], "9.9.9") << s.dump();
  EXPECT_EQ(s["other"]["slot"], "A") << s.dump();
  EXPECT_EQ(s["next_boot"], "B") << s.dump();

  std::ofstream(report) << "{\"booted\": ";
  const json broken = d.status();
  ASSERT_TRUE(broken["slots"].contains("error")) << broken.dump();
  EXPECT_NE(broken["slots"]["error"].get<std::string>().find(report.string()), std::string::npos);
  EXPECT_GE(broken["frames"].get<int>(), 1);

  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(Lippmannd, RecalibrateFitsTheSimulatedMountSavesItAndRefusesADegenerateProcedure) {
  DaemonProcess d("calib");
  const std::string sim = "[simulation]\nmount_error_deg = [0, 0, 2]\nmount_error_mm = [6, -4, 5]\n";
  const std::string fast = "[calibration]\ndwell_s = 0.3\nsettle_s = 0.2\ntimeout_s = 50\n";
  // First a procedure whose markers all lie in one plane: refused, the default stays.
  d.write_config(d.config_text(sim + fast + "targets_mm = [-30, -20, 15, 30, -20, 15, 30, 20, 15, -30, 20, 15]\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for_room(30).is_null()) << d.log();
  EXPECT_EQ(d.request("recalibrate")["ok"], true);
  EXPECT_EQ(d.status()["state"], "calibrating");
  EXPECT_EQ(d.request("recalibrate")["ok"], false);  // already running
  json s = d.wait_for([](const json& j) { return j["state"] != "calibrating"; }, 60);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_NE(s["calibration"]["message"].get<std::string>().find("refused (degenerate)"), std::string::npos)
      << s["calibration"];
  EXPECT_EQ(s["calibration"]["source"], "default");
  EXPECT_FALSE(fs::exists(formats::calibration_path(d.dir() / "state")));
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait(20), 0);

  // Then the real procedure.
  d.write_config(d.config_text(sim + fast));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for_room(30).is_null()) << d.log();
  EXPECT_EQ(d.request("recalibrate")["ok"], true);
  s = d.wait_for([](const json& j) { return j["state"] != "calibrating"; }, 80);
  ASSERT_FALSE(s.is_null()) << d.log();
  const std::string msg = s["calibration"]["message"];
  ASSERT_NE(msg.find("fitted from 6 points"), std::string::npos) << msg << "\n" << d.log();
  const fs::path file = formats::calibration_path(d.dir() / "state");
  ASSERT_TRUE(fs::exists(file));
  const formats::Calibration saved = formats::read_calibration(file);
  SimulationConfig sc;
  sc.mount_error_deg = {0, 0, 2};
  sc.mount_error_mm = {6, -4, 5};
  const calibration::RigToDisplay truth = simulated_mount(sc);
  // Over the markers' volume the fitted mapping must beat the default (which
  // is off by the mount error) and land within a few mm of the truth; what
  // remains is the tracker's own position-dependent bias, which no rigid
  // transform absorbs (so the rotation itself is only loosely pinned down by
  // touches 60 mm apart).
  double worst_fit = 0, worst_default = 0;
  for (const vision::Vec3& p : calibration::ProcedureConfig{}.targets_mm) {
    worst_fit = std::max(worst_fit, vision::norm(saved.transform.apply(truth.inverse(p)) - p));
    worst_default =
        std::max(worst_default, vision::norm(calibration::default_rig_to_display().apply(truth.inverse(p)) - p));
  }
  const double angle = calibration::rotation_angle_deg(saved.transform.rotation, truth.rotation);
  std::cout << "[ measured ] calibration: worst error over the markers " << worst_fit << " mm (default "
            << worst_default << " mm), rotation off by " << angle << " deg, residual " << saved.rms_mm << " mm rms\n";
  EXPECT_LT(worst_fit, 3.5);
  EXPECT_LT(worst_fit, worst_default / 2);
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait(20), 0);

  // Loaded at the next start.
  d.start({"--simulate"});
  s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 1; }, 30);
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["calibration"]["source"], file.string());
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

/// Median distance between the tracked and the true fingertip (display frame)
/// over `polls` status requests while the hand follows its path.
double median_tip_error_mm(const DaemonProcess& d, int polls) {
  std::vector<double> e;
  for (int i = 0; i < polls * 4 && int(e.size()) < polls; ++i) {
    const json s = d.status();
    if (!s.is_null() && !s["fingertip"]["display_mm"].is_null() && !s["simulated"]["truth_display_mm"].is_null())
      e.push_back(vision::norm(vec(s["fingertip"]["display_mm"]) - vec(s["simulated"]["truth_display_mm"])));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (e.empty()) return std::numeric_limits<double>::infinity();
  std::nth_element(e.begin(), e.begin() + std::ptrdiff_t(e.size() / 2), e.end());
  return e[e.size() / 2];
}

TEST(Lippmannd, RecalibrateUnderAWarmLightRenewsTheSkinModelFromTheHandAndKeepsIt) {
  // A warm room light pushes the hand's chroma out of the default box: the
  // tracker sees a fraction of the hand and places the tip far off.
  DaemonProcess d("skin");
  d.write_config(
      d.config_text("[simulation]\nlight_rgb = [1.25, 1.0, 0.7]\n"
                    "[calibration]\ndwell_s = 0.3\nsettle_s = 0.2\ntimeout_s = 60\n"));
  d.start({"--simulate"});
  json s = d.wait_for_room(30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["skin"]["source"], "default");
  EXPECT_EQ(s["skin"]["cr"], json::array({133, 173}));
  const double before = median_tip_error_mm(d, 10);

  EXPECT_EQ(d.request("recalibrate")["ok"], true);
  s = d.status();
  EXPECT_NE(s["calibration"]["message"].get<std::string>().find("learning the hand's colour"), std::string::npos)
      << s["calibration"];
  s = d.wait_for([](const json& j) { return j["state"] != "calibrating"; }, 90);
  ASSERT_FALSE(s.is_null()) << d.log();
  const std::string msg = s["calibration"]["message"];
  ASSERT_NE(msg.find("skin model renewed"), std::string::npos) << msg << "\n" << d.log();
  EXPECT_NE(msg.find("saved to"), std::string::npos) << msg;
  EXPECT_EQ(s["skin"]["source"], "calibration");
  EXPECT_GT(s["skin"]["samples"].get<long>(), 2000);
  // Warm light: more red (Cr up), less blue (Cb down) than the default box allows.
  const int cb_min = s["skin"]["cb"][0], cr_max = s["skin"]["cr"][1];
  EXPECT_LT(cb_min, 77) << s["skin"];
  EXPECT_GT(cr_max, 173) << s["skin"];
  const double after = median_tip_error_mm(d, 10);
  std::cout << "[ measured ] warm light: median fingertip error " << before << " mm with the default skin box, "
            << after << " mm after the calibration (" << s["skin"] << ")\n";
  EXPECT_GT(before, 20.0);
  EXPECT_LT(after, 6.0);

  const fs::path file = formats::calibration_path(d.dir() / "state");
  const formats::Calibration saved = formats::read_calibration(file);
  ASSERT_TRUE(saved.skin.has_value());
  EXPECT_EQ(saved.skin->cb_min, cb_min);
  EXPECT_EQ(saved.skin->cr_max, cr_max);
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait(20), 0);

  // Loaded at the next start: the tracker sees this hand from the first frame.
  d.start({"--simulate"});
  s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 5; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["skin"]["source"], "calibration");
  EXPECT_EQ(s["skin"]["cb"][0], cb_min);
  EXPECT_EQ(s["skin"]["cr"][1], cr_max);
  EXPECT_LT(median_tip_error_mm(d, 5), 6.0);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

TEST(Lippmannd, ARefusedCalibrationKeepsTheOldSkinModelToo) {
  // The markers lie in one plane: the transform fit is refused after the skin
  // hold has renewed the box for the touches; both go back to what they were.
  DaemonProcess d("skinrefused");
  d.write_config(
      d.config_text("[simulation]\nlight_rgb = [1.25, 1.0, 0.7]\n"
                    "[calibration]\ndwell_s = 0.3\nsettle_s = 0.2\ntimeout_s = 60\n"
                    "targets_mm = [-30, -20, 15, 30, -20, 15, 30, 20, 15, -30, 20, 15]\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for_room(30).is_null()) << d.log();
  EXPECT_EQ(d.request("recalibrate")["ok"], true);
  json s = d.wait_for([](const json& j) { return j["skin"]["source"] == "calibrating"; }, 60);
  ASSERT_FALSE(s.is_null()) << d.log();  // the renewed box is in use for the touches
  s = d.wait_for([](const json& j) { return j["state"] != "calibrating"; }, 90);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_NE(s["calibration"]["message"].get<std::string>().find("refused (degenerate)"), std::string::npos)
      << s["calibration"];
  EXPECT_EQ(s["skin"]["source"], "default");
  EXPECT_EQ(s["skin"]["cb"], json::array({77, 127}));
  EXPECT_EQ(s["skin"]["cr"], json::array({133, 173}));
  EXPECT_FALSE(fs::exists(formats::calibration_path(d.dir() / "state")));
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

// ------------------------------------------------------------------ systemd notification

// Issue 26, defect 1: 6 KB of scene within every other limit (64 layers of
// a 1 x 1 PNG, supersample 16, the default panel: 12.9 G samples a frame)
// took 21 s a frame; as the initial scene the watchdog killed the daemon at
// every start. Now the scene check refuses it by its frame cost, naming
// the figure, the next scene is shown, and the watchdog is kicked
// throughout (a 1 s watchdog here: kicks at most 250 ms apart).
TEST(Lippmannd, AScenePastTheFrameBudgetIsRefusedAndTheWatchdogNeverStarves) {
  DaemonProcess d("frame_budget");
  NotifySink sink(d.dir() / "notify.sock");
  const fs::path scenes = d.dir() / "scenes";
  fs::create_directories(scenes / "a_heavy");
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "default", scenes / "b_default");
  render::ImageRGBA8 dot(1, 1);
  dot.at(0, 0)[0] = 200;
  dot.at(0, 0)[3] = 8;  // nearly transparent: every layer is sampled
  formats::save_image(scenes / "a_heavy" / "dot.png", dot);
  std::ofstream toml(scenes / "a_heavy" / "scene.toml");
  toml << "[effects]\nsupersample = 16\n";
  for (int i = 0; i < 64; ++i)
    toml << "[[layer]]\nname = \"l" << i << "\"\nimage = \"dot.png\"\ndepth_mm = " << (i - 32) * 0.5
         << "\nsize_mm = [150.0]\n";
  toml.close();
  d.write_config(d.config_text("[output]\nevery = 0\n", scenes.string()));  // a_heavy: the first
  d.start({"--simulate"}, {"NOTIFY_SOCKET=" + (d.dir() / "notify.sock").string(), "WATCHDOG_USEC=1000000"});
  const std::vector<std::pair<double, std::string>> m = sink.collect(5.0);
  EXPECT_GE(count(m, "WATCHDOG=1"), 10) << d.log();
  EXPECT_LT(longest_kick_gap(m), 0.9) << "the longest gap between watchdog kicks";
  const json s = d.status();
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["scene"], "b_default") << s;
  ASSERT_FALSE(s["scene_errors"].empty()) << s;
  const std::string e = s["scene_errors"][0].get<std::string>();
  EXPECT_NE(e.find("64 layers x 16^2 rays x 1024 x 768 pixels"), std::string::npos) << e;
  EXPECT_NE(e.find("a frame of 12884901888 samples, more than the limit of 536870912 ([limits] frame_samples"),
            std::string::npos)
      << e;
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(Lippmannd, SdNotifyReadyAfterTheFirstFrameWatchdogWhileFramesFlowNoneWhenStalled) {
  DaemonProcess d("notify");
  NotifySink sink(d.dir() / "notify.sock");
  d.write_config(d.config_text("[output]\nevery = 0\n"));
  // A 400 ms watchdog: kicks at most every 100 ms.
  d.start({"--simulate", "--output-dir", (d.dir() / "out").string()},
          {"NOTIFY_SOCKET=" + (d.dir() / "notify.sock").string(), "WATCHDOG_USEC=400000"});
  std::vector<std::pair<double, std::string>> m = sink.collect(4.0);
  // READY=1 comes before any WATCHDOG=1 (both follow the first presented frame).
  int ready_at = -1, first_wd = -1;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m[i].second == "READY=1" && ready_at < 0) ready_at = int(i);
    if (m[i].second == "WATCHDOG=1" && first_wd < 0) first_wd = int(i);
  }
  ASSERT_GE(ready_at, 0) << d.log();
  ASSERT_GE(first_wd, 0) << d.log();
  EXPECT_LT(ready_at, first_wd);
  const json s0 = d.status();
  ASSERT_FALSE(s0.is_null());
  EXPECT_GE(s0["frames"].get<int>(), 1);
  EXPECT_GE(count(m, "WATCHDOG=1"), 3) << "frames flowed for 4 s";
  bool status_seen = false;
  for (const auto& x : m) status_seen = status_seen || x.second.rfind("STATUS=", 0) == 0;
  EXPECT_TRUE(status_seen);

  // The loop stalls for 2.5 s: no WATCHDOG=1 in that time (after the frame
  // that was in flight), then they come back.
  ASSERT_EQ(d.request("test-stall 2500")["ok"], true);
  std::vector<std::pair<double, std::string>> stalled = sink.collect(2.2);
  int late = 0;
  for (const auto& x : stalled) late += x.second == "WATCHDOG=1" && x.first > 0.4;
  EXPECT_EQ(late, 0) << "WATCHDOG=1 sent while the loop was stalled";
  std::vector<std::pair<double, std::string>> after = sink.collect(2.5);
  EXPECT_GE(count(after, "WATCHDOG=1"), 1) << "no WATCHDOG=1 after the stall ended";

  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
  EXPECT_GE(count(sink.collect(0.5), "STOPPING=1"), 1);
  // Log lines carry sd-daemon priority prefixes.
  EXPECT_NE(d.log().find("<6>lippmannd: first frame presented"), std::string::npos) << d.log();
}

// ------------------------------------------------------------------ configuration reload, degraded, idle

TEST(Lippmannd, SighupWithABrokenConfigKeepsTheOldOneAndAGoodOneIsApplied) {
  DaemonProcess d("sighup");
  d.write_config(d.config_text("[follow]\nidle_hold_s = 1.5\n"));
  d.start({"--simulate"});
  json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 1; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["config"]["generation"], 1);

  d.write_config(d.config_text("[follow]\nidle_hold_s = -4\n"));
  d.signal(SIGHUP);
  s = d.wait_for([](const json& j) { return !j["config"]["reload_error"].get<std::string>().empty(); }, 20);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_NE(s["config"]["reload_error"].get<std::string>().find("follow.idle_hold_s = -4"), std::string::npos);
  EXPECT_EQ(s["config"]["generation"], 1);
  EXPECT_EQ(s["config"]["idle_hold_s"], 1.5);
  const int frames = s["frames"];
  EXPECT_FALSE(d.wait_for([&](const json& j) { return j["frames"].get<int>() > frames; }, 20).is_null())
      << "frames stopped after the failed reload";
  EXPECT_NE(d.log().find("<3>lippmannd: reload failed"), std::string::npos);

  d.write_config(d.config_text("[follow]\nidle_hold_s = 0.7\n"));
  d.signal(SIGHUP);
  s = d.wait_for([](const json& j) { return j["config"]["generation"] == 2; }, 20);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["config"]["idle_hold_s"], 0.7);
  EXPECT_EQ(s["config"]["reload_error"], "");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

// `lippmannd --reload` (the unit's ExecReload, which replaced a kill from
// procps) finds the socket through the configuration, waits for the reload
// and fails, with the reason, when the configuration is refused.
std::pair<int, std::string> run_reload(const fs::path& config) {
  const std::string cmd = std::string(LIPPMANND_BIN) + " --config " + config.string() + " --reload 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? ::pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(Lippmannd, ReloadOverTheControlSocketAnswersWhenDoneAndFailsOnABrokenConfig) {
  DaemonProcess d("reload");
  d.write_config(d.config_text("[follow]\nidle_hold_s = 1.5\n"));
  d.start({"--simulate"});
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["frames"].get<int>() >= 1; }, 30).is_null()) << d.log();

  d.write_config(d.config_text("[follow]\nidle_hold_s = -4\n"));
  auto [code, out] = run_reload(d.config_file());
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("follow.idle_hold_s = -4"), std::string::npos) << out;
  json s = d.request("status");
  EXPECT_EQ(s["config"]["generation"], 1);
  EXPECT_EQ(s["config"]["idle_hold_s"], 1.5);

  d.write_config(d.config_text("[follow]\nidle_hold_s = 0.7\n"));
  std::tie(code, out) = run_reload(d.config_file());
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("generation 2"), std::string::npos) << out;
  // Done when it answered: no waiting for the status to catch up.
  s = d.request("status");
  EXPECT_EQ(s["config"]["generation"], 2);
  EXPECT_EQ(s["config"]["idle_hold_s"], 0.7);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);

  // No daemon: 1, saying so.
  std::tie(code, out) = run_reload(d.config_file());
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("control.sock"), std::string::npos) << out;
}

TEST(Lippmannd, MissingCamerasMeanDegradedTheSceneStaysOnAndRetriesBackOffMissingButtonsAreAWarning) {
  DaemonProcess d("degraded");
  d.write_config(d.config_text(
      "[cameras]\nsource = \"v4l2\"\nleft = \"/dev/lippmann-no-such-camera\"\n[retry]\ninitial_s = 0.2\nmax_s = 0.8\n"
      "[buttons]\nchip = \"lippmann-no-such-chip\"\nnext_scene_line = \"0\"\n"));
  d.start({"--output-dir", (d.dir() / "out").string()});
  json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 3; }, 20);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["state"], "degraded");
  EXPECT_NE(s["degraded"].get<std::string>().find("lippmann-no-such-camera"), std::string::npos) << s["degraded"];
  EXPECT_TRUE(s["cameras"].is_null());
  EXPECT_EQ(d.request("recalibrate")["ok"], false);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::string log = d.log();
  std::size_t retries = 0;
  for (std::size_t p = 0; (p = log.find("cameras unavailable", p)) != std::string::npos; ++p) ++retries;
  EXPECT_GE(retries, 3u) << log;  // 0.2, 0.4, 0.8, 0.8 s
  EXPECT_LE(retries, 8u) << log;
  // No GPIO chip: a warning, and the daemon runs without buttons.
  EXPECT_NE(log.find("<4>lippmannd: running without buttons"), std::string::npos) << log;
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

TEST(Lippmannd, AMissingPanelMeansDegradedTheLoopGoesOnInMemoryAndRetries) {
  // output.kind = "kms" on a machine without that card: the frames still flow
  // (to memory: screenshots work), the state says why, the panel is retried.
  DaemonProcess d("nopanel");
  d.write_config(
      d.config_text("[cameras]\nsource = \"simulated\"\n[output]\nkind = \"kms\"\n"
                    "device = \"/dev/dri/lippmann-no-such-card\"\n[retry]\ninitial_s = 0.2\nmax_s = 0.8\n"));
  d.start({});
  json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 3 && j["fingertip"]["track"] == "ok"; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["state"], "degraded");
  EXPECT_NE(s["degraded"].get<std::string>().find("/dev/dri/lippmann-no-such-card"), std::string::npos)
      << s["degraded"];
  EXPECT_NE(s["output"].get<std::string>().find("headless"), std::string::npos) << s["output"];
  EXPECT_FALSE(s["cameras"].is_null());  // the cameras are fine
  // Simulated cameras are paired as real ones are (drivers::StereoPairer).
  ASSERT_FALSE(s["pairing"].is_null());
  EXPECT_GT(s["pairing"]["pairs"].get<int>(), 0);
  EXPECT_EQ(s["frames_rejected"], 0);  // no camera frame refused (docs/drivers.md)
  std::string png;
  EXPECT_EQ(d.request("screenshot", &png)["ok"], true);
  EXPECT_GT(png.size(), 1000u);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::string log = d.log();
  std::size_t retries = 0;
  for (std::size_t p = 0; (p = log.find("display unavailable", p)) != std::string::npos; ++p) ++retries;
  EXPECT_GE(retries, 3u) << log;
  EXPECT_LE(retries, 8u) << log;
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);

  // "auto" (the default) with no card: headless, not degraded.
  d.write_config(
      d.config_text("[cameras]\nsource = \"simulated\"\n[output]\nkind = \"auto\"\n"
                    "device = \"/dev/dri/lippmann-no-such-card\"\n"));
  d.start({});
  s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 3; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_NE(s["state"], "degraded") << s["degraded"];
  EXPECT_NE(d.log().find("no panel"), std::string::npos) << d.log();
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

TEST(Lippmannd, NoHandTheImageHoldsThenReturnsHome) {
  DaemonProcess d("idle");
  d.write_config(
      d.config_text("[follow]\nidle_hold_s = 1.0\n[simulation]\npresent_s = 1.5\nabsent_s = 100\nradius_mm = 30\n"));
  d.start({"--simulate"});
  json s = d.wait_for([](const json& j) { return j["state"] == "tracking"; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  s = d.wait_for([](const json& j) { return j["state"] == "idle"; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  s = d.wait_for([](const json& j) { return j["layer_mm"] == j["home_mm"]; }, 10);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["state"], "idle");
  EXPECT_EQ(vec(s["home_mm"]).z, 18.0);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

// Issue 10: nobody there, a skin-coloured photo on the wall (fruit), a minute
// of simulated camera frames: the boat never leaves home.
TEST(Lippmannd, AMinuteWithNoHandOverAClutteredWallTheBoatStaysHome) {
  const fs::path photo = "/usr/share/doc/opencv-doc/examples/data/fruits.jpg";
  if (!fs::exists(photo)) GTEST_SKIP() << "needs " << photo << " (Debian package opencv-doc)";
  DaemonProcess d("nohandwall");
  d.write_config(d.config_text("[simulation]\narrive_s = 100000\nbackground = \"" + photo.string() + "\"\n"));
  d.start({"--simulate"});
  json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 1; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int polls = 0, moved = 0, tips = 0;
  json last;
  while (std::chrono::steady_clock::now() < end) {
    s = d.status();
    if (!s.is_null()) {
      ++polls;
      moved += s["layer_mm"] != s["home_mm"];
      tips += s["fingertip"]["track"] == "ok";
      last = s;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ASSERT_GT(polls, 100);
  ASSERT_FALSE(last.is_null());
  std::cout << "[ measured ] 60 s, " << last["frames"] << " frames, no hand over fruits.jpg: statuses "
            << last["fingertip"]["rejected"] << "\n";
  EXPECT_EQ(moved, 0) << last;
  EXPECT_EQ(tips, 0) << last;
  EXPECT_GT(last["frames"].get<int>(), 300);
  EXPECT_EQ(last["fingertip"]["rejected"].value("ok", 0), 0);
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0);
}

TEST(Lippmannd, ABadConfigurationExitsTwoNamingFileKeyAndValue) {
  DaemonProcess d("badconfig");
  d.write_config(d.config_text("[output]\nevery = \"often\"\n"));
  d.start({"--simulate"});
  EXPECT_EQ(d.wait(20), 2);
  EXPECT_NE(d.log().find("lippmann.toml: output.every = 'often': must be an integer"), std::string::npos) << d.log();
}

}  // namespace
}  // namespace lippmann::daemon::test

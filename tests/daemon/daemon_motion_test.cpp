// lippmannd as a process with a moving finger (issue 21): frames.jsonl's
// truth at photon time is the simulated path evaluated at photon_t_s; at 313
// mm/s with the right camera 15 ms late the prediction to photon time closes
// the filter's lag; a camera at 15 fps beside one at 30 still tracks; a finger
// that leaves the volume at speed never puts the boat outside the array or its
// depth range. Each run is the daemon itself with its simulated cameras.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "formats/scene_file.h"
#include "synth/scene_art.h"
#include "tests/daemon/daemon_process.h"
#include "vision/geometry.h"

namespace lippmann::daemon::test {
namespace {

using nlohmann::json;

constexpr double kArriveS = 1.0;

// A run's frames.jsonl lines and status.json. (clang-tidy reads nlohmann::json's
// move, which asserts its invariant, as one that may throw.)
struct DaemonRun {  // NOLINT(bugprone-exception-escape)
  std::vector<json> frames;
  json status;
};

DaemonRun run_daemon(const std::string& name, const std::string& extra, int frames) {
  DaemonProcess d(name);
  d.write_config(d.config_text("[simulation]\narrive_s = " + std::to_string(kArriveS) + "\n" + extra));
  d.start({"--simulate", "--output-dir", (d.dir() / "out").string(), "--max-frames", std::to_string(frames)});
  DaemonRun r;
  const int rc = d.wait(240);
  EXPECT_EQ(rc, 0) << d.log();
  if (rc != 0) return r;
  std::ifstream fin(d.dir() / "out" / "frames.jsonl");
  for (std::string line; std::getline(fin, line);) r.frames.push_back(json::parse(line));
  std::ifstream sin(d.dir() / "out" / "status.json");
  r.status = json::parse(sin);
  return r;
}

vision::Vec3 vec(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

bool all_finite(const vision::Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// The boat against the truth at photon time, over the tracked frames from a
/// second after the user arrives.
std::vector<double> photon_errors(const DaemonRun& r) {
  std::vector<double> e;
  for (const json& f : r.frames) {
    if (f["t_s"].get<double>() < kArriveS + 1 || f["track"] != "ok" || f["layer_mm"].is_null() ||
        f["truth_photon_mm"].is_null())
      continue;
    e.push_back(vision::norm(vec(f["layer_mm"]) - vec(f["truth_photon_mm"])));
  }
  return e;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// The prediction is judged against a finger sampled at the camera rate: a
/// loop far slower (the sanitizer build draws about 6 frames a second) sees
/// 313 mm/s as 50 mm jumps, which no estimator is for.
bool at_camera_rate(const DaemonRun& r) {
  return r.status.value("fps", 0.0) >= 20;
}

TEST(LippmanndMotion, TheTruthAtPhotonTimeIsThePathEvaluatedAtPhotonTime) {
  // The circle as docs/daemon.md writes it (simulation.path), from its keys,
  // not from the daemon's code: at 313 mm/s a millisecond is 0.3 mm.
  const double period = 0.5, radius = 25, cz = 18, depth = 6;
  const DaemonRun r = run_daemon("truth", "period_s = 0.5\nskew_ms = 15\n", 75);
  ASSERT_EQ(r.frames.size(), 75u);
  int checked = 0, before = 0;
  for (const json& f : r.frames) {
    const double t = f["photon_t_s"].get<double>();
    ASSERT_TRUE(std::isfinite(t)) << f;
    if (!f["tip_measured_mm"].is_null()) {
      EXPECT_GT(t, f["tip_t_s"].get<double>()) << "the light leaves after the finger was seen: " << f;
    }
    if (t < kArriveS) {
      EXPECT_TRUE(f["truth_photon_mm"].is_null()) << "no finger before the user arrives: " << f;
      ++before;
      continue;
    }
    const double a = 2 * vision::kPi * (t - kArriveS) / period;
    const vision::Vec3 path{radius * std::cos(a), radius * std::sin(a), cz + depth * std::sin(2 * a)};
    ASSERT_FALSE(f["truth_photon_mm"].is_null()) << f;
    EXPECT_LT(vision::norm(vec(f["truth_photon_mm"]) - path), 1e-3) << f;
    ++checked;
  }
  EXPECT_GT(before, 0);
  EXPECT_GT(checked, 20);
}

TEST(LippmanndMotion, AtSpeedThePredictionToPhotonTimeClosesTheFiltersLag) {
  const std::string fast = "period_s = 0.5\n";
  const DaemonRun filter = run_daemon("lag", fast + "[filter]\nestimator = \"one_euro\"\n", 150);
  const DaemonRun gated = run_daemon("predict", fast + "[filter]\nestimator = \"gated\"\n", 150);
  if (!at_camera_rate(filter) || !at_camera_rate(gated))
    GTEST_SKIP() << "needs the loop at the cameras' 30 fps (here " << filter.status.value("fps", 0.0) << " and "
                 << gated.status.value("fps", 0.0) << " fps): a sanitizer build or a loaded machine";
  const double lag = median(photon_errors(filter)), predicted = median(photon_errors(gated));
  std::cout << "[ measured ] 313 mm/s: the boat " << lag << " mm from the finger at photon time with the filter alone, "
            << predicted << " mm predicted\n";
  ASSERT_GT(photon_errors(gated).size(), 40u);
  EXPECT_GT(lag, 8) << "the filter alone trails a fast finger by centimetres: this test would not see a change";
  // docs/bench/motion.md has the figures (2.2 to 2.6 mm here, 3 mm the
  // issue's target); a shared machine's loop delays
  // the frames unevenly, which the prediction cannot know.
  EXPECT_LT(predicted, 3.5);
  EXPECT_LT(predicted, 0.4 * lag);
  const json& lat = gated.status["latency_ms"];
  EXPECT_GT(lat["capture_to_photon"]["p50"].get<double>(), 0) << lat;
  EXPECT_GE(lat["capture_to_photon"]["p99"].get<double>(), lat["capture_to_photon"]["p50"].get<double>()) << lat;
  EXPECT_TRUE(lat["budget"].is_object() && !lat["budget"].empty()) << lat;
}

/// The triangulated tip (before the estimator) against the path at the
/// instant it is for (tip_t_s), in depth: where skew shows.
std::vector<double> measured_depth_errors(const DaemonRun& r, double period_s) {
  std::vector<double> e;
  for (const json& f : r.frames) {
    if (f["t_s"].get<double>() < kArriveS + 1 || f["tip_measured_mm"].is_null()) continue;
    const double a = 2 * vision::kPi * (f["tip_t_s"].get<double>() - kArriveS) / period_s;
    e.push_back(std::abs(vec(f["tip_measured_mm"]).z - (18 + 6 * std::sin(2 * a))));
  }
  return e;
}

TEST(LippmanndMotion, TheRightCamera15MsLateEachViewIsBroughtToTheMiddleInstantBeforeTheTriangulation) {
  const std::string skewed = "period_s = 1\nskew_ms = 15\n";
  const DaemonRun off = run_daemon("skew_off", skewed + "[filter]\nskew_model = \"off\"\n", 120);
  const DaemonRun on = run_daemon("skew_on", skewed, 120);
  if (!at_camera_rate(off) || !at_camera_rate(on))
    GTEST_SKIP() << "needs the loop at the cameras' 30 fps: each view's motion is fitted over its last frames";
  int compensated = 0, with_tip = 0;
  for (const json& f : on.frames) {
    if (f["tip_measured_mm"].is_null()) continue;
    ++with_tip;
    EXPECT_NEAR(f["skew_ms"].get<double>(), -15, 3) << "left minus right: the right camera exposes later; " << f;
    compensated += f["compensated"][1].get<bool>() ? 1 : 0;
  }
  EXPECT_GT(compensated, with_tip / 2) << "the views brought to the middle instant on most pairs";
  const double plain = median(measured_depth_errors(off, 1)), brought = median(measured_depth_errors(on, 1));
  std::cout << "[ measured ] 157 mm/s, skew 15 ms: the triangulated depth " << plain << " mm off as if simultaneous, "
            << brought << " mm with each view brought to the middle instant\n";
  // Measured about 0.55 mm against 7 to 7.7 mm (docs/latency.md, "Skew").
  EXPECT_LT(brought, 0.3 * plain);
}

TEST(LippmanndMotion, ARightCameraAt15FpsBesideALeftAt30StillTracksEveryPairItMakes) {
  const DaemonRun r = run_daemon("rates", "period_s = 1\nfps_right = 15\njitter_ms = 2\n", 90);
  ASSERT_EQ(r.frames.size(), 90u);
  int ok = 0;
  for (const json& f : r.frames) {
    if (f["track"] != "ok") continue;
    ++ok;
    ASSERT_FALSE(f["layer_mm"].is_null()) << f;
    EXPECT_TRUE(all_finite(vec(f["layer_mm"]))) << f;
  }
  EXPECT_GT(ok, 10) << "tracked frames";
  const double e = median(photon_errors(r));
  std::cout << "[ measured ] 157 mm/s, cameras at 30 and 15 fps: median " << e << " mm at photon time\n";
  if (at_camera_rate(r)) {
    EXPECT_LT(e, 8) << "a pair every 67 ms, the finger 10 mm further in that time";
  }
}

TEST(LippmanndMotion, AFingerLeavingTheVolumeAtSpeedNeverTakesTheBoatOffTheArray) {
  // A 150 mm circle in 2 s (470 mm/s): the finger goes beyond the array
  // (162 x 162 mm, its 30 mm margin) and comes back, twice a turn.
  const DaemonRun r = run_daemon("leave", "period_s = 2\nradius_mm = 150\ndepth_amplitude_mm = 40\n", 120);
  ASSERT_EQ(r.frames.size(), 120u);
  const formats::LoadedScene scene = formats::finish_scene(synth::default_scene(), "default");
  const render::DisplayParams& disp = scene.scene.display;
  const double half_w = disp.lens_nx * disp.lens_pitch_mm / 2, half_h = disp.lens_ny * disp.lens_pitch_mm / 2;
  int outside = 0;
  for (const json& f : r.frames) {
    if (!f["truth_photon_mm"].is_null()) {
      const vision::Vec3 t = vec(f["truth_photon_mm"]);
      if (std::abs(t.x) > half_w + 30 || std::abs(t.y) > half_h + 30) ++outside;
    }
    ASSERT_FALSE(f["layer_mm"].is_null()) << f;
    const vision::Vec3 l = vec(f["layer_mm"]);
    ASSERT_TRUE(all_finite(l)) << f;
    EXPECT_LE(std::abs(l.x), half_w + 1e-6) << f;
    EXPECT_LE(std::abs(l.y), half_h + 1e-6) << f;
    EXPECT_GE(l.z, 6 - 1e-6) << f;  // follow.depth_range_mm's defaults
    EXPECT_LE(l.z, 40 + 1e-6) << f;
  }
  EXPECT_GT(outside, 10) << "the finger did not leave the volume: the test would not see a prediction beyond it";
}

}  // namespace
}  // namespace lippmann::daemon::test

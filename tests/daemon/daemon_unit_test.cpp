// The daemon's parts in-process: the rig-to-display fit and its refusals, the
// calibration file (round trip, corrupt, torn-proof saves under kill -9), the
// configuration (drop-ins, errors naming file, key and value), sd_notify
// against a socket the test binds, latency percentiles, the calibration
// procedure's touch detection, scene skipping.

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "calibration/procedure.h"
#include "formats/calibration_file.h"
#include "service/daemon/config.h"
#include "service/daemon/latency_stats.h"
#include "calibration/rig_to_display.h"
#include "service/daemon/scene_library.h"
#include "service/daemon/sd_notify.h"
#include "service/daemon/simulated_stereo.h"
#include "formats/errors.h"
#include "tests/daemon/test_files.h"

namespace lippmann::daemon {
namespace {

namespace fs = std::filesystem;
using vision::Vec3;
using test::read_text;

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("lippmann_daemon_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::vector<Vec3> targets() { return calibration::ProcedureConfig{}.targets_mm; }

// ------------------------------------------------------------------ fit

TEST(RigToDisplayFit, RecoversRandomRigidTransforms) {
  rc::check([](void) {
    const double rx = *rc::gen::inRange(-30, 30), ry = *rc::gen::inRange(-30, 30), rz = *rc::gen::inRange(-180, 180);
    const Vec3 t{double(*rc::gen::inRange(-500, 500)), double(*rc::gen::inRange(-500, 500)),
                 double(*rc::gen::inRange(-500, 500))};
    calibration::RigToDisplay truth{calibration::rotation_from_degrees(rx, ry, rz), t};
    std::vector<Vec3> rig, disp = targets();
    for (const Vec3& d : disp) rig.push_back(truth.inverse(d));
    const calibration::FitResult f = calibration::fit_rig_to_display(rig, disp, calibration::FitLimits{});
    RC_ASSERT(f.status == calibration::FitStatus::ok);
    RC_ASSERT(calibration::rotation_angle_deg(f.transform.rotation, truth.rotation) < 1e-6);
    RC_ASSERT(vision::norm(f.transform.translation_mm - truth.translation_mm) < 1e-6);
    RC_ASSERT(f.rms_mm < 1e-6);
  });
}

TEST(RigToDisplayFit, ToleratesTouchNoiseWithinTheResidualLimit) {
  const calibration::RigToDisplay truth = calibration::default_rig_to_display();
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1.0);
  std::vector<Vec3> rig, disp = targets();
  for (const Vec3& d : disp) rig.push_back(truth.inverse(d) + Vec3{n(rng), n(rng), n(rng)});
  const calibration::FitResult f = calibration::fit_rig_to_display(rig, disp, calibration::FitLimits{});
  ASSERT_EQ(f.status, calibration::FitStatus::ok) << f.message;
  EXPECT_LT(calibration::rotation_angle_deg(f.transform.rotation, truth.rotation), 3.0);
  EXPECT_GT(f.rms_mm, 0.2);
  EXPECT_LT(f.rms_mm, 2.5);
}

TEST(RigToDisplayFit, RefusesTooFewCoplanarScaledAndPoorFits) {
  const calibration::RigToDisplay truth = calibration::default_rig_to_display();
  std::vector<Vec3> disp = targets(), rig;
  for (const Vec3& d : disp) rig.push_back(truth.inverse(d));

  EXPECT_EQ(calibration::fit_rig_to_display({rig.begin(), rig.begin() + 3}, {disp.begin(), disp.begin() + 3}, {}).status,
            calibration::FitStatus::too_few_points);

  std::vector<Vec3> flat_d, flat_r;  // all on z = 12: a plane
  for (const Vec3& d : disp) {
    flat_d.push_back({d.x, d.y, 12});
    flat_r.push_back(truth.inverse(flat_d.back()));
  }
  const calibration::FitResult planar = calibration::fit_rig_to_display(flat_r, flat_d, {});
  EXPECT_EQ(planar.status, calibration::FitStatus::degenerate) << planar.message;
  EXPECT_NE(planar.message.find("plane"), std::string::npos);

  std::vector<Vec3> scaled;  // the rig model is 20 % too large
  for (const Vec3& r : rig) scaled.push_back(rig[0] + 1.2 * (r - rig[0]));
  const calibration::FitResult s = calibration::fit_rig_to_display(scaled, disp, {});
  EXPECT_EQ(s.status, calibration::FitStatus::scale_mismatch) << s.message;
  EXPECT_NEAR(s.scale, 1 / 1.2, 0.01);

  std::vector<Vec3> bad = rig;  // one touch 30 mm off
  bad[2] = bad[2] + Vec3{30, 0, 0};
  const calibration::FitResult p = calibration::fit_rig_to_display(bad, disp, {});
  EXPECT_EQ(p.status, calibration::FitStatus::poor_fit) << p.message;
  EXPECT_FALSE(p.message.empty());

  std::vector<Vec3> nan = rig;
  nan[1].y = std::nan("");
  EXPECT_EQ(calibration::fit_rig_to_display(nan, disp, {}).status, calibration::FitStatus::not_finite);
}

// ------------------------------------------------------------------ calibration file

formats::Calibration sample_calibration(double angle_deg) {
  formats::Calibration c;
  c.transform.rotation = calibration::rotation_from_degrees(angle_deg, 2 * angle_deg, -angle_deg) * calibration::default_rig_to_display().rotation;
  c.transform.translation_mm = {angle_deg, -40, 468 + angle_deg};
  c.rms_mm = 0.5 + angle_deg;
  c.points = 6;
  c.fitted_at = "2026-12-13T00:00:00Z";
  return c;
}

TEST(CalibrationStore, RoundTripsExactly) {
  const fs::path d = temp_dir("roundtrip");
  const formats::Calibration c = sample_calibration(3);
  formats::save_calibration(formats::calibration_path(d), c);
  const formats::Calibration r = formats::read_calibration(formats::calibration_path(d));
  for (std::size_t i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(r.transform.rotation.m[i], c.transform.rotation.m[i]);
  EXPECT_DOUBLE_EQ(r.transform.translation_mm.z, c.transform.translation_mm.z);
  EXPECT_EQ(r.points, 6);
  EXPECT_EQ(r.source, formats::calibration_path(d).string());
  EXPECT_FALSE(r.skin.has_value());  // none fitted: none saved, the rig file's box applies
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);

  // With a renewed skin box: its chroma ranges come back; the rest of the
  // tracker's skin settings are not the calibration's and stay the base's.
  formats::Calibration k = c;
  k.skin = vision::SkinParams{71, 119, 133, 188, 99, 99};
  k.skin_samples = 41234;
  formats::save_calibration(formats::calibration_path(d), k);
  const formats::Calibration rk = formats::read_calibration(formats::calibration_path(d));
  ASSERT_TRUE(rk.skin.has_value());
  EXPECT_EQ(rk.skin_samples, 41234);
  vision::SkinParams base;
  base.median_px = 7;
  const vision::SkinParams applied = formats::skin_with_calibration(base, rk);
  EXPECT_EQ(applied.cb_min, 71);
  EXPECT_EQ(applied.cb_max, 119);
  EXPECT_EQ(applied.cr_min, 133);
  EXPECT_EQ(applied.cr_max, 188);
  EXPECT_EQ(applied.median_px, 7);
  EXPECT_EQ(formats::skin_with_calibration(base, c).cr_max, base.cr_max);
}

TEST(CalibrationStore, ABadSkinBoxNamesTheKeyAndTheValueAndMeansDefaults) {
  const fs::path d = temp_dir("badskin");
  const std::string head = formats::calibration_text(sample_calibration(1));
  struct Case {
    std::string skin, key, fragment;
  };
  for (const Case& k : {Case{"[skin]\ncb = [120, 80]\ncr = [133, 173]\n", "cb", "min <= max"},
                        Case{"[skin]\ncb = [77, 127]\ncr = [133, 300]\n", "cr", "0..255"},
                        Case{"[skin]\ncb = [77, 127]\n", "cr", "is required"},
                        Case{"[skin]\ncb = [77, 127]\ncr = [133, 173]\nhue = 3\n", "hue", "unknown"}}) {
    write(d / "calibration.toml", head + k.skin);
    std::string warning;
    const formats::Calibration c = formats::load_calibration_or_default(d / "calibration.toml", warning);
    EXPECT_EQ(c.source, "default") << k.skin;
    EXPECT_FALSE(c.skin.has_value());
    EXPECT_NE(warning.find("calibration.toml"), std::string::npos) << warning;
    EXPECT_NE(warning.find(k.key), std::string::npos) << warning;
    EXPECT_NE(warning.find(k.fragment), std::string::npos) << warning;
  }
}

TEST(CalibrationStore, MissingOrCorruptMeansDefaultsAndAWarning) {
  const fs::path d = temp_dir("corrupt");
  std::string warning;
  formats::Calibration c = formats::load_calibration_or_default(d / "calibration.toml", warning);
  EXPECT_EQ(c.source, "default");
  EXPECT_NE(warning.find("no calibration saved"), std::string::npos);

  write(d / "calibration.toml", "version = 1\nrotation = [1, 0, 0, 0, 1");  // torn
  c = formats::load_calibration_or_default(d / "calibration.toml", warning);
  EXPECT_EQ(c.source, "default");
  EXPECT_NE(warning.find("calibration.toml"), std::string::npos) << warning;

  write(d / "calibration.toml", "version = 1\nrotation = [2, 0, 0, 0, 1, 0, 0, 0, 1]\ntranslation_mm = [0, 0, 0]\n");
  c = formats::load_calibration_or_default(d / "calibration.toml", warning);
  EXPECT_EQ(c.source, "default");
  EXPECT_NE(warning.find("rotation = [ 2, 0, 0"), std::string::npos) << warning;
  EXPECT_NE(warning.find("not orthonormal"), std::string::npos) << warning;
}

TEST(CalibrationStore, KillNineDuringSavesLeavesTheOldOrTheNewFileNeverATornOne) {
  const fs::path d = temp_dir("kill9");
  const fs::path file = formats::calibration_path(d);
  const formats::Calibration a = sample_calibration(1), b = sample_calibration(2);
  formats::save_calibration(file, a);
  const std::string text_a = formats::calibration_text(a), text_b = formats::calibration_text(b);
  std::mt19937 rng(42);
  int saw_b = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // Saves alternately, as fast as it can, until killed.
      for (long i = 0;; ++i) formats::save_calibration(file, i % 2 ? a : b);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(200, 20000)(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const std::string now = read_text(file);
    ASSERT_TRUE(now == text_a || now == text_b) << "round " << round << ": torn file:\n" << now;
    saw_b += now == text_b;
    EXPECT_NO_THROW(formats::read_calibration(file));
    // The killed writer's temporary file may remain; it is never the file read.
    for (const auto& e : fs::directory_iterator(d))
      if (e.path() != file) fs::remove(e.path());
  }
  EXPECT_GT(saw_b, 0) << "the child never completed a save: the test did not exercise anything";
}

// ------------------------------------------------------------------ configuration

TEST(DaemonConfig, DefaultsThenFileThenDropInsInNameOrder) {
  const fs::path d = temp_dir("config");
  write(d / "lippmann.toml", "[follow]\nidle_hold_s = 3\n[cameras]\nsource = \"v4l2\"\nleft = \"/dev/video4\"\n");
  write(d / "lippmann.toml.d/20-late.toml", "[follow]\nidle_hold_s = 5\n");
  write(d / "lippmann.toml.d/10-early.toml", "[follow]\nidle_hold_s = 4\n[cameras]\nright = \"/dev/video6\"\n");
  write(d / "lippmann.toml.d/ignored.conf", "not toml at all [");
  const DaemonConfig c = load_config(d / "lippmann.toml", true);
  EXPECT_EQ(c.follow.idle_hold_s, 5);
  EXPECT_EQ(c.cameras.kind, CameraConfig::Kind::v4l2);
  EXPECT_EQ(c.cameras.left, "/dev/video4");
  EXPECT_EQ(c.cameras.right, "/dev/video6");
  ASSERT_EQ(c.files.size(), 3u);
  EXPECT_EQ(c.files[1].filename(), "10-early.toml");
  EXPECT_EQ(default_config().follow.idle_hold_s, FollowConfig{}.idle_hold_s);
}

TEST(DaemonConfig, ErrorsNameTheFileTheKeyAndTheValue) {
  const fs::path d = temp_dir("config_err");
  write(d / "lippmann.toml", "[follow]\nidle_hold_s = 1\n");
  write(d / "lippmann.toml.d/50-bad.toml", "[follow]\nidle_hold_s = -2\n");
  try {
    load_config(d / "lippmann.toml", true);
    FAIL() << "accepted a negative hold time";
  } catch (const formats::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("50-bad.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("follow.idle_hold_s = -2"), std::string::npos) << m;
  }
  write(d / "lippmann.toml.d/50-bad.toml", "[cameras]\nsorce = \"v4l2\"\n");
  try {
    load_config(d / "lippmann.toml", true);
    FAIL() << "accepted a misspelt key";
  } catch (const formats::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cameras.sorce"), std::string::npos) << e.what();
  }
  write(d / "lippmann.toml.d/50-bad.toml", "[cameras]\nsource = \"webcam\"\n");
  EXPECT_THROW(load_config(d / "lippmann.toml", true), formats::InputError);
  // The skin renewal and the simulated light.
  for (const auto& [text, fragment] : std::vector<std::pair<std::string, std::string>>{
           {"[calibration]\nskin_min_samples = 0\n", "calibration.skin_min_samples = 0"},
           {"[calibration]\nrenew_skin = \"yes\"\n", "calibration.renew_skin"},
           {"[simulation]\nlight_rgb = [1, 0, 1]\n", "simulation.light_rgb = [ 1, 0, 1 ]"},
           {"[simulation]\nskin_rgb = [224, 172, 300]\n", "simulation.skin_rgb"},
           {"[output]\nkind = \"hdmi\"\n", "output.kind = 'hdmi'"},
           {"[output]\nmode = [1024.5, 768]\n", "output.mode"}}) {
    write(d / "lippmann.toml.d/50-bad.toml", text);
    try {
      load_config(d / "lippmann.toml", true);
      ADD_FAILURE() << "accepted " << text;
    } catch (const formats::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("50-bad.toml"), std::string::npos) << e.what();
    }
  }
  write(d / "lippmann.toml.d/50-bad.toml",
        "[calibration]\nrenew_skin = false\nskin_min_samples = 500\n[simulation]\nlight_rgb = [1.25, 1, 0.7]\n");
  const DaemonConfig good = load_config(d / "lippmann.toml", true);
  EXPECT_FALSE(good.calibration.renew_skin);
  EXPECT_EQ(good.calibration.skin_fit.min_samples, 500);
  EXPECT_DOUBLE_EQ(good.simulation.light_rgb[0], 1.25);
  EXPECT_EQ(good.output.kind, OutputConfig::Kind::automatic);  // the default
  write(d / "lippmann.toml.d/50-bad.toml",
        "[output]\nkind = \"kms\"\ndevice = \"/dev/dri/card1\"\nconnector = \"HDMI-A-1\"\nmode = [1920, 1080]\n");
  const DaemonConfig kms = load_config(d / "lippmann.toml", true);
  EXPECT_EQ(kms.output.kind, OutputConfig::Kind::kms);
  EXPECT_EQ(kms.output.device, "/dev/dri/card1");
  EXPECT_EQ(kms.output.connector, "HDMI-A-1");
  EXPECT_EQ(kms.output.mode_width_px, 1920);
  EXPECT_EQ(kms.output.mode_height_px, 1080);
  EXPECT_THROW(load_config(d / "missing.toml", true), formats::InputError);
  EXPECT_NO_THROW(load_config(d / "missing.toml", false));
}

// ------------------------------------------------------------------ sd_notify

class NotifySocket {
 public:
  NotifySocket() {
    path_ = temp_dir("notify") / "notify.sock";
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path_.c_str());
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    timeval tv{0, 200000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~NotifySocket() { ::close(fd_); }
  std::string path() const { return path_.string(); }
  std::string receive() {
    char buf[512];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, std::size_t(n)) : std::string();
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

TEST(SdNotify, SendsToTheSocketAndRateLimitsTheWatchdog) {
  NotifySocket sock;
  ::setenv("NOTIFY_SOCKET", sock.path().c_str(), 1);
  ::setenv("WATCHDOG_USEC", "1000000", 1);
  ::unsetenv("WATCHDOG_PID");
  Notifier n;
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ASSERT_TRUE(n.enabled());
  EXPECT_EQ(n.watchdog_usec(), 1000000u);
  n.ready();
  EXPECT_EQ(sock.receive(), "READY=1");
  n.watchdog_kick(1'000'000'000);
  n.watchdog_kick(1'100'000'000);  // within a quarter period: not sent
  n.watchdog_kick(1'300'000'000);
  EXPECT_EQ(sock.receive(), "WATCHDOG=1");
  EXPECT_EQ(sock.receive(), "WATCHDOG=1");
  EXPECT_EQ(sock.receive(), "");
  n.status("tracking, 30.0 fps");
  EXPECT_EQ(sock.receive(), "STATUS=tracking, 30.0 fps");
}

TEST(SdNotify, WithoutTheVariableNothingIsSent) {
  ::unsetenv("NOTIFY_SOCKET");
  Notifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.send("READY=1"));
}

// ------------------------------------------------------------------ small parts

TEST(LatencyWindow, NearestRankPercentilesOverTheRecentWindow) {
  LatencyWindow w(100);
  EXPECT_EQ(w.percentile(0.5), 0);
  for (int i = 1; i <= 100; ++i) w.add(i);
  EXPECT_EQ(w.percentile(0.5), 50);
  EXPECT_EQ(w.percentile(0.99), 99);
  EXPECT_EQ(w.percentile(1.0), 100);
  for (int i = 0; i < 100; ++i) w.add(1000);  // the old values leave the window
  EXPECT_EQ(w.percentile(0.5), 1000);
  w.add(std::nan(""));
  EXPECT_EQ(w.count(), 100u);
}

TEST(CalibrationProcedure, ATouchIsAStillDwellAfterTheSettleTimeTheSkinHoldComesFirst) {
  for (const bool renew_skin : {true, false}) {
    SCOPED_TRACE(renew_skin ? "with the skin hold" : "without the skin hold");
    calibration::ProcedureConfig cfg;
    cfg.targets_mm = {{-30, -20, 10}, {30, -20, 25}, {-30, 20, 30}, {30, 20, 15}, {0, 0, 8}};
    cfg.dwell_s = 0.3;
    cfg.settle_s = 0.2;
    cfg.renew_skin = renew_skin;
    const calibration::RigToDisplay truth = calibration::default_rig_to_display();
    calibration::CalibrationProcedure p(cfg, 0);
    EXPECT_EQ(p.sampling_skin(), renew_skin);
    std::int64_t t = 0;
    const std::int64_t step = 33'000'000;
    std::mt19937 rng(3);
    std::normal_distribution<double> jitter(0, 0.3);
    calibration::CalibrationProcedure::Step s = calibration::CalibrationProcedure::Step::running;
    int frames = 0, skin_holds = 0;
    while ((s == calibration::CalibrationProcedure::Step::running || s == calibration::CalibrationProcedure::Step::skin_sampled) &&
           frames < 1000) {
      t += step;
      ++frames;
      // A wobbly approach for the first 0.3 s of every marker, then still.
      const Vec3 target = truth.inverse(p.target_mm());
      const bool moving = (frames % 30) < 9;
      const Vec3 tip = target + Vec3{moving ? 20.0 * std::sin(frames) : jitter(rng), jitter(rng), jitter(rng)};
      s = p.feed(frames % 17 == 0 ? std::nullopt : std::optional<Vec3>(tip), t);
      if (s == calibration::CalibrationProcedure::Step::skin_sampled) {
        ++skin_holds;
        // The hold taught the colour only: no touch yet, marker 1 again.
        EXPECT_TRUE(p.touches_rig_mm().empty());
        EXPECT_EQ(p.target_index(), 0u);
        EXPECT_FALSE(p.sampling_skin());
      }
    }
    ASSERT_EQ(s, calibration::CalibrationProcedure::Step::finished);
    EXPECT_EQ(skin_holds, renew_skin ? 1 : 0);
    EXPECT_EQ(p.touches_rig_mm().size(), cfg.targets_mm.size());
    const calibration::FitResult f = p.fit();
    ASSERT_EQ(f.status, calibration::FitStatus::ok) << f.message;
    EXPECT_LT(vision::norm(f.transform.translation_mm - truth.translation_mm), 3.0);

    calibration::CalibrationProcedure never(cfg, 0);
    EXPECT_EQ(never.feed(std::nullopt, std::int64_t(cfg.timeout_s * 1e9) + 1), calibration::CalibrationProcedure::Step::timed_out);
  }
}

TEST(SimulatedStereo, PathAndMountAreTheGroundTruth) {
  SimulationConfig sim;
  sim.mount_error_deg = {2, 0, 1};
  sim.mount_error_mm = {5, -3, 4};
  const calibration::RigToDisplay m = simulated_mount(sim);
  EXPECT_NEAR(calibration::rotation_angle_deg(m.rotation, calibration::default_rig_to_display().rotation), std::hypot(2.0, 1.0), 0.05);
  const Vec3 p{3, 4, 18};
  EXPECT_LT(vision::norm(m.apply(m.inverse(p)) - p), 1e-9);
  sim.present_s = 1;
  sim.absent_s = 1;
  EXPECT_TRUE(simulated_tip_display(sim, 0.5).has_value());
  EXPECT_FALSE(simulated_tip_display(sim, 1.5).has_value());
  const auto tip = simulated_tip_display(sim, 0);
  ASSERT_TRUE(tip);
  EXPECT_NEAR(tip->x, sim.center_mm.x + sim.radius_mm, 1e-9);
}

TEST(SceneLibrary, ABrokenSceneIsSkippedAndTheNextOneLoads) {
  const fs::path d = temp_dir("scenes");
  const fs::path src = fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "default";
  fs::create_directories(d / "a_broken");
  write(d / "a_broken" / "scene.toml",
        "[[layer]]\nname = \"ghost\"\nimage = \"missing.png\"\ndepth_mm = 5\nsize_mm = [10]\n");
  fs::copy(src, d / "b_default");
  SceneLibrary lib(d, std::nullopt);
  ASSERT_EQ(lib.entries().size(), 2u);
  std::size_t index = 99;
  std::vector<std::string> errors;
  const formats::LoadedScene s = lib.load_from(0, index, &errors);
  EXPECT_EQ(index, 1u);
  EXPECT_EQ(s.scene.layers.size(), 2u);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("missing.png"), std::string::npos) << errors[0];

  SceneLibrary empty(d / "nothing_here", std::nullopt);
  ASSERT_EQ(empty.entries().size(), 1u);
  EXPECT_TRUE(empty.entries()[0].file.empty());
  EXPECT_EQ(empty.load(0).scene.layers.size(), 2u);  // the built-in boat and beach
}

}  // namespace
}  // namespace lippmann::daemon

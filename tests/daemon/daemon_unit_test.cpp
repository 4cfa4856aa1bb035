// The daemon's configuration and small parts in-process: the configuration
// (drop-ins, errors naming file, key and value), sd_notify against a socket
// the test binds, latency percentiles, the simulated rig, scene skipping.

#include <gtest/gtest.h>
#include <poll.h>
#include <rapidcheck.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "calibration/procedure.h"
#include "calibration/rig_to_display.h"
#include "formats/calibration_file.h"
#include "formats/errors.h"
#include "service/daemon/config.h"
#include "service/daemon/latency_stats.h"
#include "service/daemon/presenter.h"
#include "service/daemon/scene_library.h"
#include "service/daemon/scene_loader.h"
#include "service/daemon/scene_player.h"
#include "service/daemon/sd_notify.h"
#include "service/daemon/simulated_stereo.h"
#include "tests/common/test_files.h"
#include "tests/daemon/headless_presenter.h"

namespace lippmann::daemon {
namespace {

namespace fs = std::filesystem;
using lippmann::test::temp_dir;
using lippmann::test::write;
using vision::Vec3;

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
           {"[output]\nmode = [1024.5, 768]\n", "output.mode"},
           {"[simulation]\nbackground = \"no-such-wall.jpg\"\n", "simulation.background = 'no-such-wall.jpg'"},
           {"[simulation]\nbackground_width_mm = 0\n", "simulation.background_width_mm = 0"},
           {"[simulation]\narrive_s = -1\n", "simulation.arrive_s = -1"}}) {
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
    EXPECT_LT(std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path_.c_str()), int(sizeof a.sun_path)) << path_;
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    timeval tv{0, 200000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~NotifySocket() { ::close(fd_); }
  std::string path() const { return path_.string(); }
  /// A Notifier told of this socket and of a watchdog period (microseconds).
  Notifier notifier(const char* watchdog_usec) const {
    // NOLINTBEGIN(concurrency-mt-unsafe): the environment the Notifier reads, set around it on the test's one thread
    ::setenv("NOTIFY_SOCKET", path().c_str(), 1);
    ::setenv("WATCHDOG_USEC", watchdog_usec, 1);
    ::unsetenv("WATCHDOG_PID");
    Notifier n;
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    // NOLINTEND(concurrency-mt-unsafe)
    return n;
  }
  std::string receive() const {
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
  Notifier n = sock.notifier("1000000");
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

TEST(SdNotify, ALeashWidensTheWatchdogOnlyAfterReadyOnlyWiderAndSetsItBack) {
  NotifySocket sock;
  Notifier n = sock.notifier("5000000");
  { const WatchdogLeash before_ready(&n, 60'000'000); }  // the watchdog does not run yet
  EXPECT_EQ(sock.receive(), "");
  n.ready();
  EXPECT_EQ(sock.receive(), "READY=1");
  { const WatchdogLeash narrower(&n, 1'000'000); }  // a leash never shortens the period
  EXPECT_EQ(sock.receive(), "");
  {
    const WatchdogLeash leash(&n, 60'000'000);
    EXPECT_EQ(sock.receive(), "WATCHDOG=1\nWATCHDOG_USEC=60000000");
    const WatchdogLeash nested(&n, 90'000'000);  // already widened: nothing more, and one restore
    EXPECT_EQ(sock.receive(), "");
  }
  EXPECT_EQ(sock.receive(), "WATCHDOG_USEC=5000000\nWATCHDOG=1");
  EXPECT_EQ(sock.receive(), "");
  { const WatchdogLeash none(nullptr, 60'000'000); }  // no notifier: nothing
}

TEST(SdNotify, WithoutTheVariableNothingIsSent) {
  ::unsetenv("NOTIFY_SOCKET");  // NOLINT(concurrency-mt-unsafe): one thread, as above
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

TEST(SimulatedStereo, PathAndMountAreTheGroundTruth) {
  SimulationConfig sim;
  sim.mount_error_deg = {2, 0, 1};
  sim.mount_error_mm = {5, -3, 4};
  const calibration::RigToDisplay m = simulated_mount(sim);
  EXPECT_NEAR(calibration::rotation_angle_deg(m.rotation, calibration::default_rig_to_display().rotation),
              std::hypot(2.0, 1.0), 0.05);
  const Vec3 p{3, 4, 18};
  EXPECT_LT(vision::norm(m.apply(m.inverse(p)) - p), 1e-9);
  // The user arrives after arrive_s (the room alone before), then the cycle.
  EXPECT_FALSE(simulated_tip_display(sim, 0.5 * sim.arrive_s).has_value());
  sim.arrive_s = 0;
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

TEST(SceneLoader, LoadsOffTheCallersThreadAndOnlyTheNewestRequestIsTaken) {
  const fs::path d = temp_dir("scenes_async");
  fs::create_directories(d / "b_broken");
  write(d / "b_broken" / "scene.toml",
        "[[layer]]\nname = \"ghost\"\nimage = \"missing.png\"\ndepth_mm = 5\nsize_mm = [10]\n");
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "default", d / "a_default");
  fs::copy(fs::path(LIPPMANN_SOURCE_DIR) / "scenes" / "fields", d / "c_fields");
  auto lib = std::make_shared<const SceneLibrary>(d, std::nullopt);
  SceneLoader loader;
  loader.request(lib, 0);
  const std::uint64_t newest = loader.request(lib, 1);  // replaces the first, or makes its result stale
  EXPECT_TRUE(loader.busy());
  EXPECT_EQ(loader.last_start(), 1U);
  std::optional<PreparedScene> p;
  for (int k = 0; k < 200 && !p; ++k) {
    pollfd pf{.fd = loader.poll_fd(), .events = POLLIN, .revents = 0};
    if (::poll(&pf, 1, 50) > 0) p = loader.take();
  }
  ASSERT_TRUE(p) << "no scene within 10 s";
  EXPECT_EQ(p->ticket, newest);
  EXPECT_EQ(p->index, 2U);  // broken skipped
  ASSERT_EQ(p->errors.size(), 1U);
  EXPECT_NE(p->errors[0].find("missing.png"), std::string::npos);
  ASSERT_TRUE(p->renderer);
  EXPECT_GT(p->renderer->frame().width, 0);
  EXPECT_FALSE(loader.busy());

  // Shown: the library comes with it, the presenter draws it; a result
  // without renderer keeps the scene on show.
  EventLoop loop;
  const TestHooks hooks;
  Presenter presenter(loop, nullptr, hooks, {});
  test::configure_headless(presenter, RenderConfig::Backend::cpu);
  int shown = 0;
  ScenePlayer player(loop, presenter, [&] { ++shown; });
  ASSERT_TRUE(player.show(std::move(*p)));
  EXPECT_EQ(shown, 1);
  EXPECT_STREQ(presenter.scene_backend(), "cpu");
  EXPECT_EQ(player.name(), "c_fields");
  EXPECT_EQ(presenter.present_scene(0), Presenter::Result::presented);
  EXPECT_EQ(presenter.output().sink().shown().width, presenter.scene_frame().width);
  PreparedScene failed;
  failed.library = lib;
  failed.errors = {"scene not loaded: std::bad_alloc"};
  EXPECT_FALSE(player.show(std::move(failed)));
  EXPECT_EQ(shown, 1);
  EXPECT_EQ(player.name(), "c_fields");
  EXPECT_TRUE(player.loaded());
}

}  // namespace
}  // namespace lippmann::daemon

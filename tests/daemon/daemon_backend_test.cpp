// The daemon's renderer backend (issue 11, docs/gpu.md "The daemon's
// renderer"): lippmannd with render.backend = gpu and headless output draws
// on the GPU offscreen and reads the frame back, and its frames are the CPU
// renderer's within a level, still and with the boat moved by the fingertip;
// a GPU that cannot be used, at start or while drawing, leaves the CPU
// drawing with the reason in status, and nothing stops showing.

#include <gtest/gtest.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/syscall.h>

#include <cstddef>
#include <fstream>
#include <string>

#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "synth/scene_art.h"
#include "tests/daemon/daemon_process.h"
#include "tests/daemon/notify_sink.h"

namespace lippmann::daemon::test {
namespace {

using nlohmann::json;

render::ImageRGBA8 decode(const DaemonProcess& d, const std::string& png) {
  const fs::path f = d.dir() / "shot.png";
  std::ofstream(f, std::ios::binary | std::ios::trunc) << png;
  return formats::load_image(f);
}

render::ImageRGBA8 cpu_frame(const render::Scene& s, const render::Effects& e) {
  render::CpuRenderer r(s, e);
  r.render();
  return r.frame();
}

json wait_frames(const DaemonProcess& d, int n) {
  return d.wait_for([n](const json& j) { return j["frames"].get<int>() >= n && !j["scene_loading"].get<bool>(); }, 60);
}

TEST(LippmanndGpu, HeadlessGpuFramesAreTheCpuRenderersWithinALevel) {
  DaemonProcess d("gpu_still");
  const fs::path scenes = still_scenes(d);
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n", scenes.string()));
  d.start({"--simulate"});
  const json s = wait_frames(d, 3);
  ASSERT_FALSE(s.is_null()) << d.log();
  ASSERT_EQ(s["render"]["backend"], "gpu") << s["render"] << "\n" << d.log();
  EXPECT_EQ(s["render"]["requested"], "gpu");
  EXPECT_NE(s["render"]["reason"].get<std::string>().find("headless"), std::string::npos) << s["render"];
  EXPECT_TRUE(s["latency_ms"]["by_backend"].contains("gpu")) << s["latency_ms"];

  const formats::LoadedScene scene = formats::load_scene(scenes / "still" / "scene.toml");
  const render::ImageRGBA8 cpu = cpu_frame(scene.scene, scene.effects);
  const render::ImageRGBA8 gpu = decode(d, shown_png(d));
  ASSERT_EQ(gpu.width, cpu.width);
  EXPECT_LE(render::max_abs_diff_rgb(gpu, cpu), 1);
  EXPECT_GE(render::psnr_rgb(gpu, cpu), 40.0);
}

TEST(LippmanndGpu, TheBoatMovedByTheFingertipIsDrawnWhereTheCpuDrawsIt) {
  // A still simulated hand without noise: the boat comes to rest where the
  // fingertip holds it; the panel then shows the default scene with the boat
  // at status.layer_mm.
  DaemonProcess d("gpu_moved");
  d.write_config(
      d.config_text("[render]\nbackend = \"gpu\"\n"
                    "[simulation]\npath = \"still\"\nnoise_sigma = 0\ncenter_mm = [9.0, -6.0, 22.0]\n"));
  d.start({"--simulate"});
  json s = d.wait_for(
      [](const json& j) {
        return j["frames"].get<int>() >= 30 && !j["scene_loading"].get<bool>() && j["layer_mm"].is_array() &&
               std::abs(j["layer_mm"][0].get<double>()) > 1.0;
      },
      90);
  ASSERT_FALSE(s.is_null()) << d.log();
  ASSERT_EQ(s["render"]["backend"], "gpu") << s["render"];
  // At rest: the same place twice, a second apart.
  json before = d.status();
  std::string png = shown_png(d);
  json after = d.status();
  for (int k = 0; k < 5 && before["layer_mm"] != after["layer_mm"]; ++k) {
    before = after;
    png = shown_png(d);
    after = d.status();
  }
  ASSERT_EQ(before["layer_mm"], after["layer_mm"]) << "the boat did not come to rest";
  const formats::LoadedScene def = formats::load_scene(fs::path(LIPPMANN_SOURCE_DIR) / "scenes/default/scene.toml");
  render::Scene scene = def.scene;
  const int boat = render::interactive_layer(scene);
  ASSERT_GE(boat, 0);
  scene.layers[std::size_t(boat)].center_x_mm = after["layer_mm"][0].get<double>();
  scene.layers[std::size_t(boat)].center_y_mm = after["layer_mm"][1].get<double>();
  scene.layers[std::size_t(boat)].depth_mm = after["layer_mm"][2].get<double>();
  const render::ImageRGBA8 cpu = cpu_frame(scene, def.effects);
  const render::ImageRGBA8 gpu = decode(d, png);
  EXPECT_LE(render::max_abs_diff_rgb(gpu, cpu), 1);
  EXPECT_GE(render::psnr_rgb(gpu, cpu), 40.0);
  // And not the boat at home: the comparison can tell.
  EXPECT_LT(render::psnr_rgb(gpu, cpu_frame(def.scene, def.effects)), 40.0);
}

TEST(LippmanndGpu, AGpuThatCannotBeUsedLeavesTheCpuDrawingWithTheReason) {
  DaemonProcess d("gpu_context_fails");
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n", "", "gpu_fail = \"context\"\n"));
  d.start({"--simulate"});
  const json s = wait_frames(d, 5);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["render"]["backend"], "cpu");
  EXPECT_EQ(s["render"]["requested"], "gpu");
  EXPECT_NE(s["render"]["reason"].get<std::string>().find("test.gpu_fail = \"context\""), std::string::npos)
      << s["render"];
  EXPECT_TRUE(s["degraded"].is_null()) << s;  // nothing degraded: the CPU draws
}

// What systemd's MemoryDenyWriteExecute=yes does to mmap, as a seccomp
// filter of the test's own: a mapping both writable and executable is
// refused with EPERM (systemd also filters mprotect; the daemon's probe
// tries mmap).
void deny_write_execute() {
  static sock_filter code[] = {
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, nr)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, __NR_mmap, 0, 3),
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, args) + 2 * sizeof(std::uint64_t)),
      BPF_JUMP(BPF_JMP | BPF_JSET | BPF_K, PROT_EXEC, 0, 1),
      BPF_JUMP(BPF_JMP | BPF_JSET | BPF_K, PROT_WRITE, 1, 0),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | (EPERM & SECCOMP_RET_DATA)),
  };
  static sock_fprog prog = {static_cast<unsigned short>(sizeof code / sizeof code[0]), code};
  if (::prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0 || ::prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &prog) != 0)
    ::_exit(126);
}

// Issue 26: the CPU backend's drop-in turns MemoryDenyWriteExecute= on; a
// daemon asked for the GPU under it (render.backend changed without a
// daemon-reload) finds out by trying and draws on the CPU with the reason,
// instead of failing in Mesa's shader compiler.
TEST(LippmanndGpu, UnderMemoryDenyWriteExecuteTheCpuDrawsAndSaysWhy) {
  DaemonProcess d("gpu_mdwe");
  d.write_config(d.config_text("[output]\nevery = 0\n[render]\nbackend = \"gpu\"\n"));
  d.start_with({"--simulate"}, {}, deny_write_execute);
  const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 3; }, 60.0);
  if (s.is_null() && d.wait(1) == 126) GTEST_SKIP() << "SKIPPED: needs seccomp filters (PR_SET_SECCOMP), refused here";
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["render"]["backend"], "cpu") << s["render"];
  const std::string reason = s["render"]["reason"].get<std::string>();
  EXPECT_NE(reason.find("memory that is written and executed is refused"), std::string::npos) << reason;
  EXPECT_NE(reason.find("MemoryDenyWriteExecute=yes"), std::string::npos) << reason;
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(20), 0) << d.log();
}

TEST(LippmanndGpu, AGpuLostWhileDrawingHandsOverToTheCpuAndFramesGoOn) {
  DaemonProcess d("gpu_lost");
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n", "", "gpu_fail = \"draw\"\n"));
  d.start({"--simulate"});
  const json s = wait_frames(d, 40);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["render"]["backend"], "cpu") << s["render"];
  EXPECT_NE(s["render"]["reason"].get<std::string>().find("the GPU failed"), std::string::npos) << s["render"];
  EXPECT_TRUE(s["latency_ms"]["by_backend"].contains("gpu"));
  EXPECT_TRUE(s["latency_ms"]["by_backend"].contains("cpu"));
  EXPECT_NE(d.log().find("GPU renderer failed, the CPU draws from now on"), std::string::npos);
}

TEST(LippmanndGpu, ADriverCrashIsRememberedAndTheNextStartDrawsOnTheCpu) {
  // A fault inside the GPU driver (test.gpu_fail = "crash": SIGSEGV while the
  // renderer is made) kills the process; the start after it, as systemd's
  // Restart= makes it, draws on the CPU with the reason instead of dying the
  // same way (docs/gpu.md, "A driver that crashes").
  DaemonProcess d("gpu_crash");
  const fs::path marker = d.dir() / "state" / "gpu_attempt";
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n", "", "gpu_fail = \"crash\"\n"));
  d.start({"--simulate"});
  ASSERT_EQ(d.wait(60), -SIGSEGV) << d.log();
  ASSERT_TRUE(fs::exists(marker)) << d.log();
  const std::string text = read_text(marker);
  EXPECT_NE(text.find("identity lippmannd "), std::string::npos) << text;
  EXPECT_NE(text.find("driver "), std::string::npos) << text;

  // The same configuration again: the crash is not met a second time.
  d.start({"--simulate"});
  json s = wait_frames(d, 5);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["render"]["backend"], "cpu") << s["render"];
  const std::string reason = s["render"]["reason"].get<std::string>();
  EXPECT_NE(reason.find("an earlier start died in the GPU driver"), std::string::npos) << reason;
  EXPECT_NE(reason.find(marker.string()), std::string::npos) << reason;
  EXPECT_TRUE(fs::exists(marker)) << "the verdict holds for the next start too";

  // A reload with another [render] tries the GPU again (without the hook).
  d.write_config(d.config_text("[render]\nbackend = \"cpu\"\n"));
  d.signal(SIGHUP);
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["render"]["requested"] == "cpu"; }, 30).is_null()) << d.log();
  EXPECT_FALSE(fs::exists(marker)) << "a reload with another [render] forgets the crash";
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n"));
  d.signal(SIGHUP);
  s = d.wait_for([](const json& j) { return j["render"]["backend"] == "gpu"; }, 60);
  ASSERT_FALSE(s.is_null()) << d.log();
  // Trusted after its first frames: the marker this process wrote goes.
  const int f0 = s["frames"].get<int>();
  s = d.wait_for([&](const json& j) { return j["frames"].get<int>() >= f0 + 40; }, 60);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_FALSE(fs::exists(marker)) << "the GPU drew its first frames: the marker should be gone";
}

TEST(LippmanndGpu, LeavingTheGpuOrStoppingCleanlyInItsFirstFramesIsNoCrash) {
  // Two frames a second: the 30 frames after which the GPU is trusted take
  // 15 s, so the marker is there while the checks run.
  DaemonProcess d("gpu_crash_clean");
  const fs::path marker = d.dir() / "state" / "gpu_attempt";
  const std::string slow = "[simulation]\nfps = 2\n";
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n" + slow));
  d.start({"--simulate"});
  json s = d.wait_for([](const json& j) { return j["render"]["backend"] == "gpu" && j["frames"].get<int>() >= 1; }, 60);
  ASSERT_FALSE(s.is_null()) << d.log();
  ASSERT_LT(s["frames"].get<int>(), 25) << "too fast for the check";
  EXPECT_TRUE(fs::exists(marker)) << "armed during the first frames";
  // A reload to the CPU leaves the GPU path: no crash on record.
  d.write_config(d.config_text("[render]\nbackend = \"cpu\"\n" + slow));
  d.signal(SIGHUP);
  ASSERT_FALSE(d.wait_for([](const json& j) { return j["render"]["backend"] == "cpu"; }, 30).is_null()) << d.log();
  EXPECT_FALSE(fs::exists(marker)) << "the CPU draws: the marker should be gone";
  // Back on the GPU, then a clean stop within its first frames.
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n" + slow));
  d.signal(SIGHUP);
  s = d.wait_for([](const json& j) { return j["render"]["backend"] == "gpu"; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_TRUE(fs::exists(marker));
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait(30), 0) << d.log();
  EXPECT_FALSE(fs::exists(marker)) << "a clean stop is no crash";
  // And the next start draws on the GPU.
  d.start({"--simulate"});
  s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 1; }, 60);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["render"]["backend"], "gpu") << s["render"];
}

TEST(LippmanndGpu, AMarkerOfAnotherDaemonVersionIsStaleAndTheGpuIsTried) {
  DaemonProcess d("gpu_crash_stale");
  const fs::path marker = d.dir() / "state" / "gpu_attempt";
  fs::create_directories(marker.parent_path());
  std::ofstream(marker) << "pid 1\nprocess 1@1\nidentity lippmannd 0.0.0-old\nsince 2026-01-01T00:00:00Z\n";
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n"));
  d.start({"--simulate"});
  const json s = wait_frames(d, 3);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["render"]["backend"], "gpu") << s["render"];
  EXPECT_NE(d.log().find("was for another driver or daemon"), std::string::npos) << d.log();
}

TEST(LippmanndGpu, AutoOnHeadlessOutputDrawsOnTheCpuAndAReloadSwitchesBackends) {
  DaemonProcess d("gpu_reload");
  d.write_config(d.config_text(""));
  d.start({"--simulate"});
  json s = wait_frames(d, 3);
  ASSERT_FALSE(s.is_null()) << d.log();
  EXPECT_EQ(s["render"]["backend"], "cpu");
  EXPECT_EQ(s["render"]["requested"], "auto");
  d.write_config(d.config_text("[render]\nbackend = \"gpu\"\n"));
  d.signal(SIGHUP);
  s = d.wait_for([](const json& j) { return j["render"]["backend"] == "gpu"; }, 30);
  ASSERT_FALSE(s.is_null()) << d.log();
  const int frames = s["frames"].get<int>();
  s = d.wait_for([frames](const json& j) { return j["frames"].get<int>() >= frames + 5; }, 30);
  ASSERT_FALSE(s.is_null()) << "frames stopped after the switch\n" << d.log();
}

TEST(LippmanndGpu, ASceneSwitchOnTheGpuWidensTheWatchdogForTheBuildAndSetsItBack) {
  // The GPU renderer is built on the loop (texture uploads, the program
  // compile). Under llvmpipe on an emulated CPU that outlasted WatchdogSec=5 s
  // (the board image's test, docs/image.md): around the build the daemon asks
  // systemd for a 60 s period and then for its own again. Not before READY
  // (the watchdog runs from READY on), and never on the CPU backend.
  const std::string widen = "WATCHDOG=1\nWATCHDOG_USEC=60000000", restore = "WATCHDOG_USEC=2000000\nWATCHDOG=1";
  for (const std::string backend : {"gpu", "cpu"}) {
    SCOPED_TRACE("render.backend = " + backend);
    DaemonProcess d("gpu_leash_" + backend);
    NotifySink sink(d.dir() / "notify.sock");
    d.write_config(d.config_text("[render]\nbackend = \"" + backend + "\"\n"));
    d.start({"--simulate"}, {"NOTIFY_SOCKET=" + (d.dir() / "notify.sock").string(), "WATCHDOG_USEC=2000000"});
    json s = wait_frames(d, 3);
    ASSERT_FALSE(s.is_null()) << d.log();
    ASSERT_EQ(s["render"]["backend"], backend) << s["render"];
    const auto at_start = sink.collect(1.5);
    EXPECT_EQ(count(at_start, "READY=1"), 1);
    EXPECT_EQ(count(at_start, widen), 0) << "the first renderer is built before READY";

    const std::string first = s["scene"];
    ASSERT_EQ(d.request("next-scene")["ok"], true);
    s = d.wait_for([&](const json& j) { return j["scene"] != first && !j["scene_loading"].get<bool>(); }, 60);
    ASSERT_FALSE(s.is_null()) << d.log();
    auto m = sink.collect(1.5);
    EXPECT_EQ(s["render"]["backend"], backend) << s["render"];
    int widened_at = -1, restored_at = -1;
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (m[i].second == widen && widened_at < 0) widened_at = int(i);
      if (m[i].second == restore && restored_at < 0) restored_at = int(i);
    }
    if (backend == "gpu") {
      ASSERT_GE(widened_at, 0) << "no widened watchdog around the GPU build";
      ASSERT_GT(restored_at, widened_at) << "the period was not set back after the build";
      EXPECT_EQ(count(m, widen), count(m, restore));
      int kicks_after = 0;
      for (std::size_t i = std::size_t(restored_at) + 1; i < m.size(); ++i) kicks_after += m[i].second == "WATCHDOG=1";
      EXPECT_GE(kicks_after, 1) << "frames (and kicks) go on after the build";
    } else {
      EXPECT_EQ(widened_at, -1);
      EXPECT_EQ(restored_at, -1);
    }
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait(20), 0) << d.log();
  }
}

}  // namespace
}  // namespace lippmann::daemon::test

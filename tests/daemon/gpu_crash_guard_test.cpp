// GpuCrashGuard (service/daemon/gpu_crash_guard.h): the marker a start leaves
// while the GPU renderer is made, read by the next start.

#include "service/daemon/gpu_crash_guard.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace lippmann::daemon {
namespace {

namespace fs = std::filesystem;

struct Dir {
  fs::path path = fs::temp_directory_path() / ("gpu_crash_guard_" + std::to_string(::getpid()));
  Dir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

TEST(GpuCrashGuard, NoMarkerNoCrash) {
  const Dir d;
  GpuCrashGuard g(d.path / "gpu_attempt");
  EXPECT_EQ(g.previous_crash("lippmannd 1"), "");
  GpuCrashGuard none;
  none.begin("lippmannd 1", "llvmpipe");
  EXPECT_FALSE(none.armed());
  EXPECT_EQ(none.previous_crash("lippmannd 1"), "");
}

TEST(GpuCrashGuard, ItsOwnMarkerIsNoCrashAndTheTrustedFramesRemoveIt) {
  const Dir d;
  const fs::path f = d.path / "sub" / "gpu_attempt";  // the directory made as needed
  GpuCrashGuard g(f);
  g.begin("lippmannd 1", "llvmpipe (LLVM 15), OpenGL ES 3.2 Mesa 22.3.6");
  ASSERT_TRUE(g.armed());
  ASSERT_TRUE(fs::exists(f));
  EXPECT_EQ(g.previous_crash("lippmannd 1"), "") << "this process's own marker";
  for (int k = 1; k < GpuCrashGuard::kTrustedFrames; ++k) g.frame_drawn();
  EXPECT_TRUE(fs::exists(f)) << "not yet trusted";
  g.frame_drawn();
  EXPECT_FALSE(fs::exists(f));
  EXPECT_FALSE(g.armed());
}

TEST(GpuCrashGuard, AnotherProcesssMarkerIsACrashUntilTheVersionChanges) {
  const Dir d;
  const fs::path f = d.path / "gpu_attempt";
  // What a process that died left: the same pid as this one (pids come again
  // after a reboot), another process tag.
  std::ofstream(f) << "# a comment\npid " << ::getpid() << "\nprocess " << ::getpid()
                   << "@12\nidentity lippmannd 1\nsince 2026-12-24T18:07:35Z\ndriver llvmpipe, Mesa 22.3.6\n"
                   << "an unknown line\n";
  GpuCrashGuard g(f);
  const std::string crash = g.previous_crash("lippmannd 1");
  EXPECT_NE(crash.find("pid " + std::to_string(::getpid()) + " at 2026-12-24T18:07:35Z"), std::string::npos) << crash;
  EXPECT_NE(crash.find("llvmpipe, Mesa 22.3.6"), std::string::npos) << crash;
  EXPECT_NE(crash.find(f.string()), std::string::npos) << crash;
  EXPECT_TRUE(fs::exists(f));
  // A new daemon version: stale, removed, the GPU tried again.
  EXPECT_EQ(g.previous_crash("lippmannd 2"), "");
  EXPECT_FALSE(fs::exists(f));
}

TEST(GpuCrashGuard, ACaughtFailureOrAForgetRemovesTheMarker) {
  const Dir d;
  const fs::path f = d.path / "gpu_attempt";
  GpuCrashGuard g(f);
  g.begin("lippmannd 1", "x");
  g.end();
  EXPECT_FALSE(fs::exists(f));
  std::ofstream(f) << "pid 7\nprocess 7@7\nidentity lippmannd 1\n";
  g.forget();
  EXPECT_FALSE(fs::exists(f));
}

TEST(GpuCrashGuard, GarbageIsNoMarker) {
  const Dir d;
  const fs::path f = d.path / "gpu_attempt";
  for (const char* text : {"", "pid\n", "pid x\nidentity lippmannd 1\n", "pid -4\nidentity lippmannd 1\n",
                           "pid 99999999999999999999999\nidentity lippmannd 1\n"}) {
    std::ofstream(f, std::ios::trunc) << text;
    GpuCrashGuard g(f);
    EXPECT_EQ(g.previous_crash("lippmannd 1"), "") << "'" << text << "'";
  }
}

TEST(GpuCrashGuard, AStateDirectoryThatCannotBeWrittenLeavesTheGuardOff) {
  // A regular file where the directory should be: no one, root included,
  // writes below it.
  const Dir d;
  std::ofstream(d.path / "not_a_dir") << "x";
  GpuCrashGuard g(d.path / "not_a_dir" / "gpu_attempt");
  g.begin("lippmannd 1", "x");
  EXPECT_FALSE(g.armed());
  g.frame_drawn();
  g.end();
}

}  // namespace
}  // namespace lippmann::daemon

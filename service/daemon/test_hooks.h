#pragma once
// The test hooks, all in one place, behind one switch (docs/daemon.md, "Test
// hooks"): the configuration's [test] section, which only a build with the
// CMake option LIPPMANN_TEST_HOOKS (on for development, off in the Debian
// package: debian/rules) accepts. What they do:
//   test.hooks = true     the control verbs test-stall MS (the loop sleeps:
//                         the watchdog's test), test-button NAME short|long
//                         (a press as the GPIO driver reports it) and
//                         test-camera-loss (the cameras fail as a pulled
//                         cable makes them: the soak);
//   test.gpu_fail         fault injection in the GPU path: "context" (every
//                         GPU context fails, as a driver without GLES 3),
//                         "draw" (the GPU fails on its 10th frame, as a lost
//                         context), "crash" (the process dies of SIGSEGV
//                         while the GPU renderer is made, as a driver fault).
// Nothing else in the daemon reads the environment or sleeps for a test.

#include <cstdint>
#include <functional>
#include <string>

#include "drivers/press_detector.h"
#include "service/daemon/config.h"

namespace lippmann::daemon {

class Cameras;
class CommandRouter;

class TestHooks {
 public:
  /// The [test] section in force (all off when the build has no hooks: the
  /// configuration reader has refused anything else already).
  void configure(const TestConfig& config) { config_ = test_hooks_built() ? config : TestConfig{}; }

  /// The test verbs are answered.
  bool verbs() const { return config_.hooks; }
  /// test.gpu_fail = "context": no GPU context can be made, the panel's included.
  bool gpu_context_fails() const { return config_.gpu_fail == TestConfig::GpuFault::context; }
  /// test.gpu_fail = "draw": the GPU renderer fails on its 10th frame.
  bool gpu_draw_fails(std::uint64_t frames_drawn) const {
    return config_.gpu_fail == TestConfig::GpuFault::draw && frames_drawn >= 10;
  }

  /// test.gpu_fail = "crash": SIGSEGV while the GPU renderer is made.
  bool gpu_crashes() const { return config_.gpu_fail == TestConfig::GpuFault::crash; }

  /// Binds the test verbs to what they act on. `press` is the buttons' path
  /// (Daemon::on_button).
  void bind_verbs(CommandRouter& router, Cameras& cameras,
                  std::function<void(const std::string& name, const drivers::Press& press)> press);
  /// Called after every batch of events: a test-stall asked for sleeps here.
  void after_batch();

 private:
  TestConfig config_;
  int stall_ms_ = 0;
};

}  // namespace lippmann::daemon

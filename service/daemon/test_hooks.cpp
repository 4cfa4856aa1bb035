#include "service/daemon/test_hooks.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <utility>

#include "service/daemon/cameras.h"
#include "service/daemon/command_router.h"

namespace lippmann::daemon {

void TestHooks::bind_verbs(CommandRouter& router, Cameras& cameras,
                           std::function<void(const std::string& name, const drivers::Press& press)> press) {
  router.bind("test-camera-loss", [&cameras](const std::string&) {
    if (!cameras.is_open()) return ok_reply(false, "the cameras are not open");
    cameras.lost("test: camera loss injected");
    return ok_reply(true, "cameras lost; they come back at the next retry");
  });
  router.bind("test-button", [press = std::move(press)](const std::string& arg) {
    const auto space = arg.find(' ');
    const std::string name = arg.substr(0, space), kind = space == std::string::npos ? "" : arg.substr(space + 1);
    if ((name != "next_scene" && name != "recalibrate") || (kind != "short" && kind != "long"))
      return ok_reply(false, "test-button NAME short|long, NAME next_scene or recalibrate");
    press(name, drivers::Press{.kind = kind == "long" ? drivers::PressKind::Long : drivers::PressKind::Short});
    return ok_reply(true, "pressed " + name + " (" + kind + ")");
  });
  router.bind("test-stall", [this](const std::string& arg) {
    stall_ms_ = int(std::clamp(std::strtol(arg.c_str(), nullptr, 10), 0L, 60000L));
    return ok_reply(true, "stalling the loop for " + std::to_string(stall_ms_) + " ms");
  });
}

void TestHooks::after_batch() {
  // The loop is stuck: no frames, no watchdog kicks.
  if (stall_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(std::exchange(stall_ms_, 0)));
}

}  // namespace lippmann::daemon

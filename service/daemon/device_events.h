#pragma once
// The kernel's uevents (drivers/device_monitor.h) as the daemon uses them: a
// device that appeared may be what a retry waits for, so its subsystem's
// part is told at once instead of at the end of its backoff. Without the
// netlink socket (a sandbox that forbids it) devices that come back wait
// for the next retry; that is a warning, not a failure.

#include <functional>
#include <memory>
#include <string>

#include "service/daemon/event_loop.h"

namespace lippmann::drivers {
class DeviceMonitor;
}

namespace lippmann::daemon {

/// What appeared ("video4linux video2"), by who cares.
struct DeviceAdded {
  std::function<void(const std::string& what)> camera;   ///< video4linux, media
  std::function<void(const std::string& what)> display;  ///< drm
  std::function<void(const std::string& what)> gpio;     ///< gpio
};

class DeviceEvents {
 public:
  DeviceEvents(EventLoop& loop, DeviceAdded added);
  ~DeviceEvents();
  DeviceEvents(const DeviceEvents&) = delete;
  DeviceEvents& operator=(const DeviceEvents&) = delete;

 private:
  void on_readable();

  DeviceAdded added_;
  std::unique_ptr<drivers::DeviceMonitor> monitor_;
  EventLoop::Watch watch_;
};

}  // namespace lippmann::daemon

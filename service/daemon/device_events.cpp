#include "service/daemon/device_events.h"

#include "drivers/device_monitor.h"
#include "service/daemon/log.h"

namespace lippmann::daemon {

DeviceEvents::DeviceEvents(EventLoop& loop, DeviceAdded added) : added_(std::move(added)) {
  try {
    monitor_ = std::make_unique<drivers::DeviceMonitor>();
    watch_ = loop.add_fd(monitor_->poll_fd(), [this] { on_readable(); });
  } catch (const std::exception& e) {
    log_warning(std::string("no device events (devices that come back wait for the next retry): ") + e.what());
  }
}

DeviceEvents::~DeviceEvents() = default;

void DeviceEvents::on_readable() {
  for (const drivers::DeviceEvent& e : monitor_->read()) {
    log(LogLevel::debug, "uevent: " + e.action + " " + e.subsystem + " " + e.devname);
    if (e.action != "add" && e.action != "bind") continue;
    const std::string what = e.subsystem + " " + (e.devname.empty() ? std::string("device") : e.devname);
    const std::function<void(const std::string&)>* tell = nullptr;
    if (e.subsystem == "video4linux" || e.subsystem == "media")
      tell = &added_.camera;
    else if (e.subsystem == "drm")
      tell = &added_.display;
    else if (e.subsystem == "gpio")
      tell = &added_.gpio;
    if (tell && *tell) (*tell)(what);
  }
}

}  // namespace lippmann::daemon

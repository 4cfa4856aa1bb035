#pragma once
// Devices appearing: the kernel's uevents (NETLINK_KOBJECT_UEVENT) for the
// subsystems the appliance uses, so that a replugged camera or panel is
// reopened at once instead of at the next backoff retry. The kernel's own
// multicast group needs no udevd (the appliance image may not run one, and
// the VM tests do not); when udevd runs, the device node's permissions may be
// set a moment after the kernel's event, so the caller retries shortly after
// rather than on the event itself.

#include <string>
#include <vector>

#include "common/unique_fd.h"

namespace lippmann::drivers {

struct DeviceEvent {
  std::string action;     ///< "add", "remove", "change", "bind"…
  std::string subsystem;  ///< "video4linux", "drm", "gpio", "media"…
  std::string devname;    ///< "video0", "dri/card0" (may be empty)
};

class DeviceMonitor {
 public:
  /// Throws DeviceError when the netlink socket cannot be opened.
  DeviceMonitor();
  int poll_fd() const { return fd_.get(); }
  /// The events read since the last call (non-blocking).
  std::vector<DeviceEvent> read();

 private:
  common::UniqueFd fd_;
};

/// Parses one kernel uevent datagram ("ACTION@DEVPATH\0KEY=VALUE\0..."); an
/// event without ACTION or SUBSYSTEM (a udevd datagram, garbage) gives nothing.
std::vector<DeviceEvent> parse_uevent(const char* data, std::size_t size);

}  // namespace lippmann::drivers

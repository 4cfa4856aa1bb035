#include "drivers/device_monitor.h"

#include <linux/netlink.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>

#include "drivers/device_error.h"

namespace lippmann::drivers {

std::vector<DeviceEvent> parse_uevent(const char* data, std::size_t size) {
  DeviceEvent e;
  // Fields are NUL-separated; the first is "ACTION@DEVPATH" (kernel format).
  std::size_t i = 0;
  bool first = true;
  while (i < size) {
    const char* f = data + i;
    const std::size_t n = strnlen(f, size - i);
    const std::string field(f, n);
    i += n + 1;
    if (first) {
      first = false;
      if (field.find('@') == std::string::npos) return {};  // not the kernel's format
      continue;
    }
    const auto eq = field.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = field.substr(0, eq), value = field.substr(eq + 1);
    if (key == "ACTION")
      e.action = value;
    else if (key == "SUBSYSTEM")
      e.subsystem = value;
    else if (key == "DEVNAME")
      e.devname = value;
  }
  if (e.action.empty() || e.subsystem.empty()) return {};
  return {e};
}

DeviceMonitor::DeviceMonitor() {
  fd_.reset(::socket(AF_NETLINK, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, NETLINK_KOBJECT_UEVENT));
  if (!fd_.valid()) throw DeviceError("uevent netlink", errno_message("cannot open", errno));
  sockaddr_nl a{};
  a.nl_family = AF_NETLINK;
  a.nl_groups = 1;  // the kernel's own group (udevd re-sends on group 2)
  if (::bind(fd_.get(), reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
    throw DeviceError("uevent netlink", errno_message("cannot bind to the kernel's group", errno));
}

std::vector<DeviceEvent> DeviceMonitor::read() {
  std::vector<DeviceEvent> out;
  char buf[8192];
  for (;;) {
    sockaddr_nl from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_.get(), buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n <= 0) break;               // EAGAIN: drained (ENOBUFS: events were lost; the backoff retry covers them)
    if (from.nl_pid != 0) continue;  // only the kernel speaks on this group
    for (DeviceEvent& e : parse_uevent(buf, std::size_t(n))) out.push_back(std::move(e));
  }
  return out;
}

}  // namespace lippmann::drivers

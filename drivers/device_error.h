#pragma once
// Errors of the drivers. Every message names the device (path or id) first, so
// a log line says which camera or chip is at fault and what to do about it.

#include <stdexcept>
#include <string>

namespace lippmann::drivers {

/// A device that cannot be opened or configured as asked (missing, busy, no
/// such format, no such line). The caller runs without it or reports the
/// configuration as wrong.
class DeviceError : public std::runtime_error {
 public:
  DeviceError(const std::string& device, const std::string& message)
      : std::runtime_error(device + ": " + message), device_(device) {}
  const std::string& device() const { return device_; }

 private:
  std::string device_;
};

/// Builds "MESSAGE: the errno value's message" (common/errno_text.h).
std::string errno_message(const std::string& message, int errno_value);

}  // namespace lippmann::drivers

#include "drivers/device_error.h"

#include <cstring>

namespace lippmann::drivers {

std::string errno_message(const std::string& message, int errno_value) {
  return message + ": " + std::strerror(errno_value);
}

}  // namespace lippmann::drivers

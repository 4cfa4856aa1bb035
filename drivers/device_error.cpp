#include "drivers/device_error.h"

#include "common/errno_text.h"

namespace lippmann::drivers {

std::string errno_message(const std::string& message, int errno_value) {
  return message + ": " + errno_text(errno_value);
}

}  // namespace lippmann::drivers

#include "drivers/camera_controls.h"

namespace lippmann::drivers {

const char* to_string(Control c) {
  switch (c) {
    case Control::auto_exposure:
      return "auto_exposure";
    case Control::exposure:
      return "exposure_us";
    case Control::gain:
      return "gain";
    case Control::auto_white_balance:
      return "auto_white_balance";
    case Control::white_balance:
      return "white_balance_k";
    case Control::red_gain:
      return "red_gain";
    case Control::blue_gain:
      return "blue_gain";
    case Control::power_line:
      return "power_line_hz";
  }
  return "?";
}

}  // namespace lippmann::drivers

#pragma once
// What a camera offers of the controls the daemon locks (exposure, gain,
// white balance) and sets (the power-line frequency), in one normalised
// vocabulary over V4L2's and libcamera's own names and units. Queried once
// at open; get and set are called on the caller's thread when it decides to
// (the daemon: at a lock or an unlock), never per frame (a UVC control is a
// USB round trip). Errors are returned as text, never thrown: a camera that
// refuses a control is a fact to report, not a failure of the camera.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace lippmann::drivers {

/// The controls in the daemon's vocabulary. Units are the same for every
/// camera where a physical unit exists; gain is the camera's own number.
enum class Control {
  auto_exposure,       ///< 1: the camera's auto exposure, 0: manual
  exposure,            ///< exposure time, microseconds
  gain,                ///< sensor gain, the camera's own unit (V4L2 `gain`; libcamera AnalogueGain, x1.0)
  auto_white_balance,  ///< 1: auto, 0: manual
  white_balance,       ///< colour temperature, kelvin (V4L2)
  red_gain,            ///< libcamera ColourGains[0] (red/green), manual white balance
  blue_gain,           ///< libcamera ColourGains[1] (blue/green), manual white balance
  power_line,          ///< anti-flicker: 0 off, 50 or 60 Hz
};
/// "auto_exposure", "exposure_us", "gain", ... (as status and the log name them).
const char* to_string(Control c);

/// One control a camera has, with its range in the normalised unit.
struct ControlInfo {
  Control control = Control::exposure;
  std::string native;  ///< the camera's own name: "exposure_time_absolute", "ExposureTime", ...
  double minimum = 0, maximum = 0, default_value = 0;
  /// The value last read or set (at open, at a lock): not refreshed per frame.
  std::optional<double> value;
};

class CameraControls {
 public:
  virtual ~CameraControls() = default;
  /// The controls this camera has (queried at open), in enum order.
  virtual const std::vector<ControlInfo>& available() const = 0;
  /// The current value; an error message when it cannot be read.
  struct Read {
    std::optional<double> value;
    std::string error;
  };
  virtual Read get(Control c) = 0;
  /// Empty when done; else why not (no such control, out of range, refused).
  virtual std::string set(Control c, double value) = 0;

  const ControlInfo* find(Control c) const {
    for (const ControlInfo& i : available())
      if (i.control == c) return &i;
    return nullptr;
  }
  bool has(Control c) const { return find(c) != nullptr; }
};

}  // namespace lippmann::drivers

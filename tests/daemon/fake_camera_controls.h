#pragma once
// A FAKE camera's controls for the control policy's tests: a drivers::CameraControls
// whose auto exposure and white balance are numbers the test moves, which
// records every set, and which refuses what the test says it refuses. Not a
// model of any real camera's timing (a real set takes effect a few frames on).

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "drivers/camera_controls.h"

namespace lippmann::daemon::testing {

using drivers::Control;

class FakeCameraControls final : public drivers::CameraControls {
 public:
  /// A UVC webcam as V4L2 shows it: all six controls.
  static FakeCameraControls webcam() {
    FakeCameraControls f;
    f.add(Control::auto_exposure, "auto_exposure", 0, 1, 1);
    f.add(Control::exposure, "exposure_time_absolute", 300, 2'000'000, 15'600);
    f.add(Control::gain, "gain", 0, 255, 32);
    f.add(Control::auto_white_balance, "white_balance_automatic", 0, 1, 1);
    f.add(Control::white_balance, "white_balance_temperature", 2800, 6500, 4600);
    f.add(Control::power_line, "power_line_frequency", 0, 60, 60);
    return f;
  }
  /// A libcamera camera with an AE/AWB IPA: no kelvin, colour gains, no flicker control.
  static FakeCameraControls libcamera() {
    FakeCameraControls f;
    f.add(Control::auto_exposure, "AeEnable", 0, 1, 1);
    f.add(Control::exposure, "ExposureTime", 100, 66'000, 20'000);
    f.add(Control::gain, "AnalogueGain", 1, 16, 1);
    f.add(Control::auto_white_balance, "AwbEnable", 0, 1, 1);
    f.add(Control::red_gain, "ColourGains[0]", 0, 32, 1);
    f.add(Control::blue_gain, "ColourGains[1]", 0, 32, 1);
    return f;
  }
  /// vivid-like: power line and gain, nothing to lock exposure with.
  static FakeCameraControls gain_only() {
    FakeCameraControls f;
    f.add(Control::gain, "gain", 0, 255, 100);
    f.add(Control::power_line, "power_line_frequency", 0, 60, 50);
    return f;
  }

  // What the camera's own algorithms chose while in auto.
  double auto_exposure_us = 10'000, auto_gain = 40, auto_kelvin = 4500, auto_red = 1.8, auto_blue = 1.4;
  /// A set of this control fails with this message.
  std::map<Control, std::string> refuse;
  /// A set of this auto control to 0 (manual) fails with this message: the
  /// camera stays in auto.
  std::map<Control, std::string> refuse_manual;
  /// Every set that succeeded, in order.
  std::vector<std::pair<Control, double>> sets;

  const std::vector<drivers::ControlInfo>& available() const override { return info_; }

  Read get(Control c) override {
    drivers::ControlInfo* i = entry(c);
    if (!i) return {std::nullopt, "fake: no " + std::string(drivers::to_string(c))};
    const bool ae = value(Control::auto_exposure) != 0, awb = value(Control::auto_white_balance) != 0;
    double v = i->value.value_or(i->default_value);
    if (c == Control::exposure && ae) v = auto_exposure_us;
    if (c == Control::gain && ae) v = auto_gain;
    if (c == Control::white_balance && awb) v = auto_kelvin;
    if (c == Control::red_gain && awb) v = auto_red;
    if (c == Control::blue_gain && awb) v = auto_blue;
    i->value = v;
    return {v, {}};
  }

  std::string set(Control c, double v) override {
    drivers::ControlInfo* i = entry(c);
    if (!i) return "fake: no " + std::string(drivers::to_string(c));
    if (auto r = refuse.find(c); r != refuse.end()) return r->second;
    if (auto r = refuse_manual.find(c); r != refuse_manual.end() && v == 0) return r->second;
    if (v < i->minimum || v > i->maximum) return "fake: " + i->native + " out of range";
    i->value = v;
    sets.emplace_back(c, v);
    return {};
  }

  double value(Control c) const {
    for (const auto& i : info_)
      if (i.control == c) return i.value.value_or(i.default_value);
    return -1;
  }
  bool was_set(Control c) const {
    for (const auto& [k, v] : sets)
      if (k == c) return true;
    return false;
  }

 private:
  void add(Control c, const std::string& native, double lo, double hi, double def) {
    info_.push_back({c, native, lo, hi, def, def});
  }
  drivers::ControlInfo* entry(Control c) {
    for (auto& i : info_)
      if (i.control == c) return &i;
    return nullptr;
  }
  std::vector<drivers::ControlInfo> info_;
};

}  // namespace lippmann::daemon::testing

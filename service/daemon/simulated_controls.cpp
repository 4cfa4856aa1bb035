#include "service/daemon/simulated_controls.h"

#include <cmath>

namespace lippmann::daemon {

using drivers::Control;

SimulatedControls::SimulatedControls(const synth::WebcamModel& model, int camera)
    : base_(model),
      camera_(camera),
      drawn_exposure_us_(synth::webcam_frame(model, camera, 0).exposure_ms * 1000),
      exposure_us_(drawn_exposure_us_),
      reference_us_(drawn_exposure_us_) {
  info_ = {{Control::auto_exposure, "simulated auto_exposure", 0, 1, 1, 1},
           {Control::exposure, "simulated exposure_time", 100, 33000, drawn_exposure_us_, drawn_exposure_us_},
           {Control::gain, "simulated gain", 25, 400, 100, 100},
           {Control::auto_white_balance, "simulated white_balance_automatic", 0, 1, 1, 1},
           {Control::white_balance, "simulated white_balance_temperature", 2800, 6500, 4600, 4600},
           {Control::power_line, "simulated power_line_frequency", 0, 60, 0, 0}};
}

SimulatedControls::Read SimulatedControls::get(Control c) {
  std::lock_guard<std::mutex> lock(mutex_);
  switch (c) {
    case Control::auto_exposure:
      return {auto_exposure_ ? 1.0 : 0.0, {}};
    case Control::exposure:
      return {auto_exposure_ ? auto_exposure_us() : exposure_us_, {}};
    case Control::gain:
      return {auto_exposure_ ? 100 * synth::webcam_frame(base_, camera_, last_frame_).gain : gain_, {}};
    case Control::auto_white_balance:
      return {auto_white_balance_ ? 1.0 : 0.0, {}};
    case Control::white_balance:
      return {kelvin_, {}};
    case Control::power_line:
      return {double(power_line_hz_), {}};
    case Control::red_gain:
    case Control::blue_gain:
      break;
  }
  return {std::nullopt, std::string("the simulated webcam has no ") + drivers::to_string(c)};
}

std::string SimulatedControls::set(Control c, double value) {
  std::lock_guard<std::mutex> lock(mutex_);
  const drivers::ControlInfo* info = find(c);
  if (!info) return std::string("the simulated webcam has no ") + drivers::to_string(c);
  if (!(value >= info->minimum && value <= info->maximum))
    return std::string(drivers::to_string(c)) + " " + std::to_string(value) + " is outside " +
           std::to_string(info->minimum) + ".." + std::to_string(info->maximum);
  switch (c) {
    case Control::auto_exposure:
      // Leaving auto: the light the loop had reached is the reference the
      // manual exposure and gain are taken against.
      if (auto_exposure_ && value == 0) reference_us_ = auto_exposure_us();
      auto_exposure_ = value != 0;
      break;
    case Control::exposure:
      exposure_us_ = value;
      break;
    case Control::gain:
      gain_ = value;
      break;
    case Control::auto_white_balance:
      auto_white_balance_ = value != 0;
      break;
    case Control::white_balance:
      kelvin_ = value;
      break;
    case Control::power_line:
      if (value != 0 && value != 50 && value != 60) return "power_line_hz must be 0, 50 or 60";
      power_line_hz_ = int(value);
      break;
    case Control::red_gain:
    case Control::blue_gain:
      break;
  }
  for (drivers::ControlInfo& i : info_)
    if (i.control == c) i.value = value;
  return {};
}

double SimulatedControls::auto_exposure_us() const {
  // What the camera's exposure loop picked; with the light's ripple known
  // (the power line set to it), whole ripple periods.
  const double us = drawn_exposure_us_;
  if (power_line_hz_ > 0 && 2.0 * power_line_hz_ == base_.flicker_hz)
    return std::max(1.0, std::round(us / 1e6 * base_.flicker_hz)) / base_.flicker_hz * 1e6;
  return us;
}

synth::WebcamModel SimulatedControls::model_for(std::int64_t frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_frame_ = frame;
  synth::WebcamModel m = base_;
  m.power_line_locked = power_line_hz_ > 0 && 2.0 * power_line_hz_ == base_.flicker_hz;
  if (!auto_exposure_) {
    // Locked: the exposure loop stops where it was set; the light the frame
    // gets is the gain and the exposure against what the loop had picked.
    m.exposure = synth::WebcamExposure::locked;
    m.locked_gain = gain_ / 100 * exposure_us_ / reference_us_;
    m.exposure_ms = {exposure_us_ / 1000, exposure_us_ / 1000};
  }
  if (!auto_white_balance_) m.white_balance_locked = true;
  return m;
}

}  // namespace lippmann::daemon

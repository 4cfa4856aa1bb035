#pragma once
// The simulated webcams' controls (simulation.camera = "webcam..."): a
// stand-in for a UVC camera's control set, named as such (there is no device
// behind it), so that the daemon's control policy runs in the simulation and
// what it locks takes the webcam model's effect away: auto exposure off
// freezes the exposure loop at the gain and exposure set, auto white balance
// off freezes the white balance, a power-line frequency matching the light's
// ripple makes the exposure loop pick flicker-free times. The values follow
// drivers/camera_controls.h's units (exposure in microseconds, gain x100,
// white balance in kelvin). Set on the loop thread, read by the camera
// thread: every member is guarded.

#include <mutex>
#include <string>
#include <vector>

#include "drivers/camera_controls.h"
#include "synth/webcam.h"

namespace lippmann::daemon {

class SimulatedControls final : public drivers::CameraControls {
 public:
  SimulatedControls(const synth::WebcamModel& model, int camera);

  const std::vector<drivers::ControlInfo>& available() const override { return info_; }
  Read get(drivers::Control c) override;
  std::string set(drivers::Control c, double value) override;

  /// The model as the controls leave it, for frame `frame` of this camera
  /// (remembered: the exposure loop's values get() reports are that frame's).
  synth::WebcamModel model_for(std::int64_t frame);

 private:
  mutable std::mutex mutex_;
  synth::WebcamModel base_;
  int camera_;
  double drawn_exposure_us_;  // what the camera's exposure loop picked (its own draw)
  std::vector<drivers::ControlInfo> info_;
  bool auto_exposure_ = true, auto_white_balance_ = true;
  double exposure_us_, reference_us_, gain_ = 100, kelvin_ = 4600;
  int power_line_hz_ = 0;
  std::int64_t last_frame_ = 0;
  double auto_exposure_us() const;  // with mutex_ held
};

}  // namespace lippmann::daemon

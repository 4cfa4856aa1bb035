#pragma once
// Real cameras: two drivers::CameraSource (V4L2 or libcamera) whose frames
// are paired by the midpoints of their exposures (drivers::StereoPairer);
// poll() hands over the newest pair only.

#include <memory>

#include "drivers/camera_source.h"
#include "drivers/libcamera_camera.h"
#include "drivers/stereo_pairer.h"
#include "service/daemon/config.h"
#include "service/daemon/stereo_source.h"

namespace lippmann::daemon {

class CameraPairSource final : public StereoSource {
 public:
  /// Opens both cameras as configured. Throws drivers::DeviceError naming the
  /// device when one cannot be opened (the daemon goes degraded and retries).
  explicit CameraPairSource(const CameraConfig& config);
  ~CameraPairSource() override;

  std::string describe() const override;
  std::vector<int> poll_fds() const override;
  bool rearm_after_poll() const override { return config_.kind == CameraConfig::Kind::v4l2; }
  SourceEvent poll() override;

  std::optional<drivers::PairingStats> pairing() const override { return pairer_.stats(); }
  std::optional<TimingReport> timing() const override { return timing_; }
  std::uint64_t frames_rejected() const override { return left_->rejected_frames() + right_->rejected_frames(); }
  drivers::CameraControls* controls(int side) override { return (side == 0 ? left_ : right_)->controls(); }

 private:
  CameraConfig config_;
  std::unique_ptr<drivers::LibcameraManager> manager_;  // libcamera only; outlives the cameras
  std::unique_ptr<drivers::CameraSource> left_, right_;
  drivers::StereoPairer pairer_;
  TimingReport timing_;
  bool timestamp_note_logged_[2] = {false, false};  // left, right: said once
};

}  // namespace lippmann::daemon

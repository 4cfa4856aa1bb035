#pragma once
// drivers::CameraControls over a V4L2 device's user controls: queried once
// (VIDIOC_QUERYCTRL, VIDIOC_QUERYMENU) when made, read and set with
// VIDIOC_G_CTRL / VIDIOC_S_CTRL when the caller asks, never per frame.
// The mapping (docs/daemon.md, "Camera controls"):
//   auto_exposure      auto_exposure (V4L2_CID_EXPOSURE_AUTO): manual, or
//                      aperture priority (else auto) for 1
//   exposure           exposure_time_absolute, 100 us units -> us
//   gain               gain
//   auto_white_balance white_balance_automatic
//   white_balance      white_balance_temperature, kelvin
//   power_line         power_line_frequency: menu 0 off, 1 50 Hz, 2 60 Hz
//                      (3 auto, read as 1)

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/camera_controls.h"

namespace lippmann::drivers {

class V4l2Controls final : public CameraControls {
 public:
  /// Queries the controls of the open device `fd` (not owned; it must
  /// outlive this). `path` names the device in messages.
  V4l2Controls(int fd, std::string path);

  const std::vector<ControlInfo>& available() const override { return info_; }
  Read get(Control c) override;
  std::string set(Control c, double value) override;

 private:
  struct Native {
    std::uint32_t id = 0;
    double scale = 1;  ///< normalised = native * scale
    bool read_only = false;
    std::int32_t auto_menu = 0;  ///< auto_exposure: the menu item that means "auto"
  };
  std::string message(const ControlInfo& i, const std::string& what) const;
  int fd_;
  std::string path_;
  std::vector<ControlInfo> info_;
  std::vector<Native> native_;  // same index as info_
};

}  // namespace lippmann::drivers

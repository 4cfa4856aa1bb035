#pragma once
// What capture, GPIO and display devices this machine has, for `lippmann
// devices`: each lister asks one OS interface and never throws (a device that
// cannot be opened is listed with the reason).

#include <string>
#include <vector>

namespace lippmann::drivers {

struct CameraFormatInfo {
  std::string format;              ///< "YUYV", "MJPG", "RGB888"
  std::vector<std::string> sizes;  ///< "640x480" or "WxH-WxH"
};

struct CameraInfo {
  std::string interface;                  ///< "v4l2" or "libcamera"
  std::string id;                         ///< /dev/videoN or the libcamera id
  std::string card;                       ///< the driver's name for it
  std::vector<std::string> stable_names;  ///< /dev/v4l/by-id, by-path links to it
  std::vector<CameraFormatInfo> formats;
  std::string error;  ///< why it could not be queried, if it could not
};

struct GpioLineInfo {
  unsigned offset = 0;
  std::string name, consumer;
  bool output = false, active_low = false, used = false;
};

struct GpioChipInfo {
  std::string name, label;
  std::vector<GpioLineInfo> lines;
};

struct DrmConnectorInfo {
  std::string name;  ///< "HDMI-A-1", "Virtual-1"
  std::string status;
  std::vector<std::string> modes;  ///< "1920x1080@60"
};

struct DrmDeviceInfo {
  std::string path, driver;
  std::vector<DrmConnectorInfo> connectors;
  std::string error;
};

/// V4L2 capture nodes (/dev/video*) with their formats and sizes.
std::vector<CameraInfo> list_v4l2_cameras();
/// libcamera's cameras (starts and stops a CameraManager: not while one runs).
std::vector<CameraInfo> list_libcamera_cameras();
std::vector<GpioChipInfo> list_gpio_chips();
/// DRM primary nodes (/dev/dri/card*) with their connectors and modes.
std::vector<DrmDeviceInfo> list_drm_devices();

}  // namespace lippmann::drivers

#include "drivers/v4l2_controls.h"

#include <linux/videodev2.h>

#include <cerrno>
#include <cmath>

#include "drivers/device_error.h"
#include "drivers/v4l2_query.h"

namespace lippmann::drivers {

using v4l2::xioctl;

namespace {

struct Mapping {
  Control control;
  std::uint32_t id;
  double scale;
};
// In Control's order: available() lists them so.
constexpr Mapping kMappings[] = {
    {Control::auto_exposure, V4L2_CID_EXPOSURE_AUTO, 1},
    {Control::exposure, V4L2_CID_EXPOSURE_ABSOLUTE, 100},  // 100 us units
    {Control::gain, V4L2_CID_GAIN, 1},
    {Control::auto_white_balance, V4L2_CID_AUTO_WHITE_BALANCE, 1},
    {Control::white_balance, V4L2_CID_WHITE_BALANCE_TEMPERATURE, 1},
    {Control::power_line, V4L2_CID_POWER_LINE_FREQUENCY, 1},
};

bool has_menu_item(int fd, std::uint32_t id, std::int32_t index) {
  v4l2_querymenu m{};
  m.id = id;
  m.index = static_cast<std::uint32_t>(index);
  return xioctl(fd, VIDIOC_QUERYMENU, &m) == 0;
}

// power_line_frequency's menu <-> hertz.
double power_line_hz(std::int32_t menu) {
  switch (menu) {
    case V4L2_CID_POWER_LINE_FREQUENCY_50HZ:
      return 50;
    case V4L2_CID_POWER_LINE_FREQUENCY_60HZ:
      return 60;
    case V4L2_CID_POWER_LINE_FREQUENCY_AUTO:
      return 1;
    default:
      return 0;
  }
}

}  // namespace

V4l2Controls::V4l2Controls(int fd, std::string path) : fd_(fd), path_(std::move(path)) {
  for (const Mapping& m : kMappings) {
    v4l2_queryctrl q{};
    q.id = m.id;
    if (xioctl(fd_, VIDIOC_QUERYCTRL, &q) != 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED)) continue;
    ControlInfo info;
    info.control = m.control;
    info.native = reinterpret_cast<const char*>(q.name);
    Native n{m.id, m.scale, (q.flags & V4L2_CTRL_FLAG_READ_ONLY) != 0, 0};
    // The kernel's names are words ("Auto Exposure"); ours are the ones
    // v4l2-ctl prints, which the user can type.
    switch (m.id) {
      case V4L2_CID_EXPOSURE_AUTO:
        info.native = "auto_exposure";
        // Webcams (UVC) offer manual and aperture priority; others auto.
        n.auto_menu = has_menu_item(fd_, m.id, V4L2_EXPOSURE_APERTURE_PRIORITY) ? V4L2_EXPOSURE_APERTURE_PRIORITY
                                                                                : V4L2_EXPOSURE_AUTO;
        info.minimum = 0;
        info.maximum = 1;
        info.default_value = q.default_value == V4L2_EXPOSURE_MANUAL ? 0 : 1;
        break;
      case V4L2_CID_POWER_LINE_FREQUENCY:
        info.native = "power_line_frequency";
        info.minimum = 0;
        info.maximum = q.maximum >= V4L2_CID_POWER_LINE_FREQUENCY_60HZ ? 60 : 50;
        info.default_value = power_line_hz(q.default_value);
        break;
      default:
        info.native = m.id == V4L2_CID_EXPOSURE_ABSOLUTE    ? "exposure_time_absolute"
                      : m.id == V4L2_CID_GAIN               ? "gain"
                      : m.id == V4L2_CID_AUTO_WHITE_BALANCE ? "white_balance_automatic"
                                                            : "white_balance_temperature";
        info.minimum = q.minimum * m.scale;
        info.maximum = q.maximum * m.scale;
        info.default_value = q.default_value * m.scale;
        break;
    }
    info_.push_back(std::move(info));
    native_.push_back(n);
  }
  for (ControlInfo& i : info_) i.value = get(i.control).value;
}

std::string V4l2Controls::message(const ControlInfo& i, const std::string& what) const {
  return path_ + ": " + i.native + ": " + what;
}

CameraControls::Read V4l2Controls::get(Control c) {
  for (std::size_t i = 0; i < info_.size(); ++i) {
    if (info_[i].control != c) continue;
    v4l2_control ctl{};
    ctl.id = native_[i].id;
    if (xioctl(fd_, VIDIOC_G_CTRL, &ctl) != 0)
      return {std::nullopt, message(info_[i], errno_message("cannot read", errno))};
    double v = 0;
    if (c == Control::auto_exposure)
      v = ctl.value == V4L2_EXPOSURE_MANUAL ? 0 : 1;
    else if (c == Control::power_line)
      v = power_line_hz(ctl.value);
    else
      v = ctl.value * native_[i].scale;
    info_[i].value = v;
    return {v, {}};
  }
  return {std::nullopt, path_ + ": has no " + to_string(c) + " control"};
}

std::string V4l2Controls::set(Control c, double value) {
  for (std::size_t i = 0; i < info_.size(); ++i) {
    if (info_[i].control != c) continue;
    const ControlInfo& info = info_[i];
    if (native_[i].read_only) return message(info, "read-only");
    std::int32_t native = 0;
    if (c == Control::auto_exposure) {
      native = value != 0 ? native_[i].auto_menu : V4L2_EXPOSURE_MANUAL;
    } else if (c == Control::power_line) {
      if (value != 0 && value != 50 && value != 60) return message(info, "no setting for " + std::to_string(value));
      native = value == 50   ? V4L2_CID_POWER_LINE_FREQUENCY_50HZ
               : value == 60 ? V4L2_CID_POWER_LINE_FREQUENCY_60HZ
                             : V4L2_CID_POWER_LINE_FREQUENCY_DISABLED;
      if (!has_menu_item(fd_, native_[i].id, native))
        return message(info, "offers no " + std::to_string(int(value)) + " Hz");
    } else {
      if (!std::isfinite(value) || value < info.minimum || value > info.maximum)
        return message(info, std::to_string(value) + " out of range " + std::to_string(info.minimum) + ".." +
                                 std::to_string(info.maximum));
      native = static_cast<std::int32_t>(std::lround(value / native_[i].scale));
    }
    v4l2_control ctl{};
    ctl.id = native_[i].id;
    ctl.value = native;
    if (xioctl(fd_, VIDIOC_S_CTRL, &ctl) != 0)
      return message(info, errno_message("= " + std::to_string(native) + " refused", errno));
    info_[i].value = c == Control::auto_exposure ? (value != 0 ? 1 : 0)
                     : c == Control::power_line  ? value
                                                 : native * native_[i].scale;
    return {};
  }
  return path_ + ": has no " + std::string(to_string(c)) + " control";
}

}  // namespace lippmann::drivers

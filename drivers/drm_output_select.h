#pragma once
// Internal to drivers/: choosing the display output (card, connector, CRTC and
// mode) the way KmsOutput and GbmScanout both do, and restoring the CRTC the
// console had. Not a public interface: only drivers/*.cpp include it.

#include <xf86drmMode.h>

#include <cstdint>
#include <string>

#include "drivers/device_error.h"
#include "drivers/drm_output.h"
#include "drivers/kms_output.h"

namespace lippmann::drivers::detail {

/// The device named in `config` (or, for "auto", the first card with the
/// connector wanted), its connector, a CRTC that can drive it and the mode.
/// Throws DeviceError naming the device and every reason a candidate failed.
DrmOutput select_drm_output(const KmsOutputConfig& config);

/// "cannot set mode WxH on CONNECTOR: <errno>" (and, for EACCES/EPERM, that
/// another display server may be the DRM master), naming the device.
DeviceError modeset_error(const std::string& path, const std::string& connector, int width, int height,
                          int errno_value);

/// The CRTC as it was before we set a mode (nullptr when it cannot be read).
drmModeCrtcPtr save_crtc(int fd, std::uint32_t crtc_id);

/// Gives the console (or whoever had it) its picture back and frees `saved`.
void restore_crtc(int fd, drmModeCrtcPtr saved, std::uint32_t connector_id);

}  // namespace lippmann::drivers::detail

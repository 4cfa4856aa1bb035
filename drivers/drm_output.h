#pragma once
// Internal to drivers/: the display output KmsOutput and GbmScanout drive
// (drivers/drm_output_select.h chooses it), without libdrm's headers.

#include <array>
#include <cstdint>
#include <string>

#include "common/unique_fd.h"

namespace lippmann::drivers::detail {

struct DrmOutput {
  std::string path, connector_name;
  common::UniqueFd fd;  // O_RDWR | O_CLOEXEC | O_NONBLOCK
  std::uint32_t connector_id = 0, crtc_id = 0;
  std::array<std::uint8_t, 68> mode{};  // drmModeModeInfo, kept opaque
  int width = 0, height = 0, refresh_hz = 0;
};

}  // namespace lippmann::drivers::detail

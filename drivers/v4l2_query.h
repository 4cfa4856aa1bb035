#pragma once
// Small V4L2 queries shared by the capture driver and the device listing.

#include <cstdint>
#include <string>
#include <vector>

namespace lippmann::drivers::v4l2 {

/// ioctl that retries on EINTR; returns -1 with errno set on failure.
int xioctl(int fd, unsigned long request, void* arg);

struct FormatSizes {
  std::uint32_t fourcc = 0;
  std::string description;
  /// "640x480" for discrete sizes; "WxH-WxH" for a stepwise range.
  std::vector<std::string> sizes;
};

/// The capture formats of an open device, each with its frame sizes.
std::vector<FormatSizes> capture_formats(int fd);

}  // namespace lippmann::drivers::v4l2

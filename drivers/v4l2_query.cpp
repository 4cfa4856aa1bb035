#include "drivers/v4l2_query.h"

#include <linux/videodev2.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>

namespace lippmann::drivers::v4l2 {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

std::vector<FormatSizes> capture_formats(int fd) {
  std::vector<FormatSizes> formats;
  for (std::uint32_t i = 0;; ++i) {
    v4l2_fmtdesc desc{};
    desc.index = i;
    desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd, VIDIOC_ENUM_FMT, &desc) != 0) break;
    FormatSizes f;
    f.fourcc = desc.pixelformat;
    f.description = reinterpret_cast<const char*>(desc.description);
    for (std::uint32_t j = 0;; ++j) {
      v4l2_frmsizeenum size{};
      size.index = j;
      size.pixel_format = desc.pixelformat;
      if (xioctl(fd, VIDIOC_ENUM_FRAMESIZES, &size) != 0) break;
      if (size.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
        f.sizes.push_back(std::to_string(size.discrete.width) + "x" + std::to_string(size.discrete.height));
      } else {
        f.sizes.push_back(std::to_string(size.stepwise.min_width) + "x" + std::to_string(size.stepwise.min_height) +
                          "-" + std::to_string(size.stepwise.max_width) + "x" +
                          std::to_string(size.stepwise.max_height));
        break;
      }
    }
    formats.push_back(std::move(f));
  }
  return formats;
}

}  // namespace lippmann::drivers::v4l2

#include <fcntl.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "common/errno_text.h"
#include "common/unique_fd.h"
#include "drivers/device_inventory.h"
#include "drivers/v4l2_camera.h"
#include "drivers/v4l2_query.h"

namespace lippmann::drivers {

namespace fs = std::filesystem;

std::vector<CameraInfo> list_v4l2_cameras() {
  std::vector<std::string> nodes;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev", ec))
    if (e.path().filename().string().rfind("video", 0) == 0) nodes.push_back(e.path().string());
  std::sort(nodes.begin(), nodes.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  std::vector<CameraInfo> out;
  for (const auto& node : nodes) {
    CameraInfo info;
    info.interface = "v4l2";
    info.id = node;
    for (const char* dir : {"/dev/v4l/by-id", "/dev/v4l/by-path"}) {
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (fs::equivalent(e.path(), node, ec)) info.stable_names.push_back(e.path().string());
    }
    common::UniqueFd fd(::open(node.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
    if (!fd.valid()) {
      info.error = errno_text(errno);
      out.push_back(std::move(info));
      continue;
    }
    v4l2_capability cap{};
    if (v4l2::xioctl(fd.get(), VIDIOC_QUERYCAP, &cap) != 0) continue;
    const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) continue;  // output, metadata and m2m nodes are no cameras
    info.card = reinterpret_cast<const char*>(cap.card);
    for (auto& f : v4l2::capture_formats(fd.get())) info.formats.push_back({fourcc_to_string(f.fourcc), f.sizes});
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace lippmann::drivers

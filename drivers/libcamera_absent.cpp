// The libcamera driver in a build without libcamera
// (LIPPMANN_WITH_LIBCAMERA=OFF, docs/architecture.md "Optional features"):
// libcamera_camera.h and the libcamera listing, where starting the camera
// manager fails as a camera stack that cannot start does and names the
// option, and the listing says so in place of a camera.

#include "common/build_features.h"
#include "drivers/device_error.h"
#include "drivers/device_inventory.h"
#include "drivers/libcamera_camera.h"

namespace lippmann::drivers {

namespace {

DeviceError no_libcamera() {
  return {common::kLibcamera.what, common::none_built(common::kLibcamera)};
}

}  // namespace

struct LibcameraManager::Impl {};

LibcameraManager::LibcameraManager() {
  throw no_libcamera();
}

LibcameraManager::~LibcameraManager() = default;

// NOLINTBEGIN(readability-convert-member-functions-to-static): the header's members, without a manager to ask

std::vector<std::string> LibcameraManager::camera_ids() const {
  return {};
}

libcamera::CameraManager& LibcameraManager::manager() {
  throw no_libcamera();
}

// NOLINTEND(readability-convert-member-functions-to-static)

struct LibcameraCamera::Buffers {};
class LibcameraCamera::Controls {};

LibcameraCamera::LibcameraCamera(LibcameraManager& /*manager*/, const LibcameraConfig& /*config*/) {
  throw no_libcamera();
}

LibcameraCamera::~LibcameraCamera() = default;

CaptureEvent LibcameraCamera::next() {
  return {};
}

CameraControls* LibcameraCamera::controls() {
  return nullptr;
}

std::vector<CameraInfo> list_libcamera_cameras() {
  CameraInfo note;
  note.interface = "libcamera";
  note.error = no_libcamera().what();
  return {note};
}

}  // namespace lippmann::drivers

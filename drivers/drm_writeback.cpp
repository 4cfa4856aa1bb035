#include "drivers/drm_writeback.h"

#include <drm_fourcc.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <cerrno>
#include <cstring>

#include "drivers/device_error.h"

namespace lippmann::drivers {
namespace {

// The properties of a DRM object by name.
std::map<std::string, std::uint32_t> properties(int fd, std::uint32_t object, std::uint32_t type) {
  std::map<std::string, std::uint32_t> out;
  drmModeObjectPropertiesPtr props = drmModeObjectGetProperties(fd, object, type);
  for (std::uint32_t i = 0; props && i < props->count_props; ++i) {
    drmModePropertyPtr p = drmModeGetProperty(fd, props->props[i]);
    if (p) out[p->name] = p->prop_id;
    if (p) drmModeFreeProperty(p);
  }
  if (props) drmModeFreeObjectProperties(props);
  return out;
}

}  // namespace

DrmWriteback::DrmWriteback(int fd, std::uint32_t crtc, std::uint32_t connector, int w, int h)
    : fd_(fd), crtc_(crtc), out_conn_(connector), w_(w), h_(h) {
  if (drmSetClientCap(fd_, DRM_CLIENT_CAP_ATOMIC, 1) != 0 ||
      drmSetClientCap(fd_, DRM_CLIENT_CAP_WRITEBACK_CONNECTORS, 1) != 0) {
    error_ = "the device does not offer atomic writeback connectors";
    return;
  }
  drmModeResPtr res = drmModeGetResources(fd_);
  for (int i = 0; res && i < res->count_connectors && !conn_; ++i) {
    drmModeConnectorPtr c = drmModeGetConnector(fd_, res->connectors[i]);
    if (c && c->connector_type == DRM_MODE_CONNECTOR_WRITEBACK) conn_ = c->connector_id;
    if (c) drmModeFreeConnector(c);
  }
  if (res) drmModeFreeResources(res);
  if (!conn_) {
    error_ = "no writeback connector (vkms: enable_writeback=1)";
    return;
  }
  prop_ = properties(fd_, conn_, DRM_MODE_OBJECT_CONNECTOR);
  for (const char* name : {"CRTC_ID", "WRITEBACK_FB_ID", "WRITEBACK_OUT_FENCE_PTR"})
    if (!prop_.contains(name)) error_ = std::string("the writeback connector lacks ") + name;
  const auto out_props = properties(fd_, out_conn_, DRM_MODE_OBJECT_CONNECTOR);
  if (const auto it = out_props.find("CRTC_ID"); it != out_props.end()) out_crtc_prop_ = it->second;
  if (!out_crtc_prop_) error_ = "the output's connector has no CRTC_ID property";
  if (!error_.empty()) return;
  if (drmModeCreateDumbBuffer(fd_, std::uint32_t(w_), std::uint32_t(h_), 32, 0, &handle_, &pitch_, &size_) != 0) {
    error_ = errno_message("cannot create the writeback buffer", errno);
    return;
  }
  const std::uint32_t handles[4] = {handle_}, pitches[4] = {pitch_}, offsets[4] = {0};
  if (drmModeAddFB2(fd_, std::uint32_t(w_), std::uint32_t(h_), DRM_FORMAT_XRGB8888, handles, pitches, offsets, &fb_,
                    0) != 0) {
    error_ = errno_message("cannot add the writeback framebuffer", errno);
    return;
  }
  std::uint64_t off = 0;
  if (drmModeMapDumbBuffer(fd_, handle_, &off) != 0) {
    error_ = errno_message("cannot map the writeback buffer", errno);
    return;
  }
  void* m = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED, fd_, off_t(off));
  if (m == MAP_FAILED)
    error_ = errno_message("cannot map the writeback buffer", errno);
  else
    map_ = static_cast<const std::uint8_t*>(m);
}

DrmWriteback::~DrmWriteback() {
  if (map_) ::munmap(const_cast<std::uint8_t*>(map_), size_);
  if (fb_) drmModeRmFB(fd_, fb_);
  if (handle_) drmModeDestroyDumbBuffer(fd_, handle_);
}

std::optional<std::string> DrmWriteback::capture() {
  if (!error_.empty()) return error_;
  std::int32_t fence = -1;
  drmModeAtomicReqPtr req = drmModeAtomicAlloc();
  drmModeAtomicAddProperty(req, out_conn_, out_crtc_prop_, 0);
  drmModeAtomicAddProperty(req, conn_, prop_["CRTC_ID"], crtc_);
  drmModeAtomicAddProperty(req, conn_, prop_["WRITEBACK_FB_ID"], fb_);
  drmModeAtomicAddProperty(req, conn_, prop_["WRITEBACK_OUT_FENCE_PTR"], std::uint64_t(std::uintptr_t(&fence)));
  const int rc = drmModeAtomicCommit(fd_, req, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
  drmModeAtomicFree(req);
  if (rc != 0) return errno_message("the writeback commit was refused", errno);
  if (fence < 0) return std::string("the writeback commit gave no out-fence");
  pollfd p{fence, POLLIN, 0};
  const int n = ::poll(&p, 1, 5000);
  ::close(fence);
  // Back to the panel's connector.
  drmModeAtomicReqPtr back = drmModeAtomicAlloc();
  drmModeAtomicAddProperty(back, conn_, prop_["CRTC_ID"], 0);
  drmModeAtomicAddProperty(back, out_conn_, out_crtc_prop_, crtc_);
  const int rc2 = drmModeAtomicCommit(fd_, back, DRM_MODE_ATOMIC_ALLOW_MODESET, nullptr);
  drmModeAtomicFree(back);
  if (n != 1) return std::string("the writeback fence did not signal in 5 s");
  if (rc2 != 0) return errno_message("moving the CRTC back to the output failed", errno);
  return std::nullopt;
}

}  // namespace lippmann::drivers

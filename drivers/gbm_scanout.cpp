#include "drivers/gbm_scanout.h"

#include <drm_fourcc.h>
#include <gbm.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <map>
#include <stdexcept>
#include <utility>

#include "common/clock.h"
#include "drivers/device_error.h"
#include "drivers/drm_output_select.h"

namespace lippmann::drivers {

static_assert(sizeof(drmModeModeInfo) == 68, "GbmScanout keeps the mode as 68 opaque bytes");

const char* to_string(Modeset m) {
  switch (m) {
    case Modeset::Automatic:
      return "automatic";
    case Modeset::Atomic:
      return "atomic";
    case Modeset::Legacy:
      return "legacy";
  }
  return "?";
}

Modeset parse_modeset(const std::string& text) {
  for (Modeset m : {Modeset::Automatic, Modeset::Atomic, Modeset::Legacy})
    if (text == to_string(m)) return m;
  throw std::invalid_argument("modeset must be automatic, atomic or legacy, not '" + text + "'");
}

namespace {

/// The properties of one KMS object, by name.
std::map<std::string, std::uint32_t> properties(int fd, std::uint32_t object, std::uint32_t type,
                                                std::map<std::string, std::uint64_t>* values = nullptr) {
  std::map<std::string, std::uint32_t> ids;
  drmModeObjectPropertiesPtr props = drmModeObjectGetProperties(fd, object, type);
  for (std::uint32_t i = 0; props && i < props->count_props; ++i) {
    drmModePropertyPtr p = drmModeGetProperty(fd, props->props[i]);
    if (!p) continue;
    ids[p->name] = p->prop_id;
    if (values) (*values)[p->name] = props->prop_values[i];
    drmModeFreeProperty(p);
  }
  if (props) drmModeFreeObjectProperties(props);
  return ids;
}

// The framebuffer id rides on the buffer object as its user data; the
// destroy callback (the buffer object goes with the EGL surface) removes it
// on the device the buffer object lives on, which is the scanout's fd.
void destroy_framebuffer(gbm_bo* bo, void* data) {
  const auto fb = std::uint32_t(reinterpret_cast<std::uintptr_t>(data));
  if (fb) drmModeRmFB(gbm_device_get_fd(gbm_bo_get_device(bo)), fb);
}

struct AtomicRequest {
  drmModeAtomicReqPtr p = drmModeAtomicAlloc();
  ~AtomicRequest() { drmModeAtomicFree(p); }
  AtomicRequest(const AtomicRequest&) = delete;
  AtomicRequest() = default;
  // Not const: it adds to the request p points to.
  // NOLINTNEXTLINE(readability-make-member-function-const)
  void add(std::uint32_t object, std::uint32_t property, std::uint64_t value) {
    drmModeAtomicAddProperty(p, object, property, value);
  }
};

}  // namespace

GbmScanout::GbmScanout(const GbmScanoutConfig& config) : requested_(config.modeset) {
  out_ = detail::select_drm_output(config.output);
  if (requested_ != Modeset::Legacy) {
    std::string why;
    atomic_ = setup_atomic(why);
    if (!atomic_ && requested_ == Modeset::Atomic)
      throw DeviceError(out_.path, "no atomic modesetting for " + out_.connector_name + ": " + why);
  }
  saved_crtc_ = detail::save_crtc(out_.fd.get(), out_.crtc_id);
}

bool GbmScanout::setup_atomic(std::string& why) {
  const int fd = out_.fd.get();
  if (drmSetClientCap(fd, DRM_CLIENT_CAP_ATOMIC, 1) != 0) {
    why = errno_message("the driver refuses DRM_CLIENT_CAP_ATOMIC", errno);
    return false;
  }
  // The primary plane for our CRTC: the one on it now, else the first that can be.
  int crtc_index = -1;
  if (drmModeResPtr res = drmModeGetResources(fd)) {
    for (int i = 0; i < res->count_crtcs; ++i)
      if (res->crtcs[i] == out_.crtc_id) crtc_index = i;
    drmModeFreeResources(res);
  }
  drmModePlaneResPtr planes = drmModeGetPlaneResources(fd);
  for (std::uint32_t i = 0; planes && crtc_index >= 0 && i < planes->count_planes; ++i) {
    drmModePlanePtr plane = drmModeGetPlane(fd, planes->planes[i]);
    if (!plane) continue;
    std::map<std::string, std::uint64_t> values;
    properties(fd, plane->plane_id, DRM_MODE_OBJECT_PLANE, &values);
    const bool primary = values.contains("type") && values["type"] == DRM_PLANE_TYPE_PRIMARY;
    if (primary && (plane->possible_crtcs & (1u << crtc_index)) && (!ids_.plane || plane->crtc_id == out_.crtc_id))
      ids_.plane = plane->plane_id;
    drmModeFreePlane(plane);
  }
  if (planes) drmModeFreePlaneResources(planes);
  if (!ids_.plane) {
    why = "no primary plane can feed CRTC " + std::to_string(out_.crtc_id);
    return false;
  }
  auto conn = properties(fd, out_.connector_id, DRM_MODE_OBJECT_CONNECTOR);
  auto crtc = properties(fd, out_.crtc_id, DRM_MODE_OBJECT_CRTC);
  auto plane = properties(fd, ids_.plane, DRM_MODE_OBJECT_PLANE);
  std::string missing;
  auto need = [&](std::map<std::string, std::uint32_t>& m, const char* object, const char* name) {
    if (m.contains(name)) return m[name];
    missing.append(missing.empty() ? "" : ", ").append(object).append(" ").append(name);
    return 0u;
  };
  ids_.conn_crtc_id = need(conn, "connector", "CRTC_ID");
  ids_.crtc_mode_id = need(crtc, "CRTC", "MODE_ID");
  ids_.crtc_active = need(crtc, "CRTC", "ACTIVE");
  const std::pair<std::uint32_t*, const char*> plane_properties[] = {
      {&ids_.fb_id, "FB_ID"},   {&ids_.plane_crtc_id, "CRTC_ID"}, {&ids_.src_x, "SRC_X"},   {&ids_.src_y, "SRC_Y"},
      {&ids_.src_w, "SRC_W"},   {&ids_.src_h, "SRC_H"},           {&ids_.crtc_x, "CRTC_X"}, {&ids_.crtc_y, "CRTC_Y"},
      {&ids_.crtc_w, "CRTC_W"}, {&ids_.crtc_h, "CRTC_H"}};
  for (const auto& [id, name] : plane_properties) *id = need(plane, "plane", name);
  if (!missing.empty()) {
    why = "missing atomic properties: " + missing;
    return false;
  }
  return true;
}

GbmScanout::~GbmScanout() {
  // The buffer objects belong to the EGL surface (gone first, with their
  // framebuffers); what is left: the console's picture, the surface, the
  // device reference, the mode blob, the fd.
  detail::restore_crtc(out_.fd.get(), static_cast<drmModeCrtcPtr>(saved_crtc_), out_.connector_id);
  if (surface_) gbm_surface_destroy(static_cast<gbm_surface*>(surface_));
  gbm_device_.reset();
  if (mode_blob_) drmModeDestroyPropertyBlob(out_.fd.get(), mode_blob_);
}

void* GbmScanout::create_surface(std::shared_ptr<void> gbm_device) {
  if (surface_) throw std::logic_error("GbmScanout::create_surface: the surface exists already");
  auto* dev = static_cast<::gbm_device*>(gbm_device.get());
  if (!dev) throw DeviceError(out_.path, "no gbm_device to create the scanout surface on");
  if (!gbm_device_is_format_supported(dev, GBM_FORMAT_XRGB8888, GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING))
    throw DeviceError(out_.path, std::string("GBM (") + gbm_device_get_backend_name(dev) +
                                     ") cannot make XRGB8888 buffers for both scanout and rendering");
  surface_ = gbm_surface_create(dev, std::uint32_t(out_.width), std::uint32_t(out_.height), GBM_FORMAT_XRGB8888,
                                GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING);
  if (!surface_)
    throw DeviceError(out_.path, errno_message("cannot create a " + std::to_string(out_.width) + "x" +
                                                   std::to_string(out_.height) + " XRGB8888 scanout surface",
                                               errno));
  gbm_device_ = std::move(gbm_device);
  return surface_;
}

std::uint32_t GbmScanout::framebuffer_for(void* p) {
  auto* bo = static_cast<gbm_bo*>(p);
  if (void* cached = gbm_bo_get_user_data(bo)) return std::uint32_t(reinterpret_cast<std::uintptr_t>(cached));
  std::uint32_t handles[4] = {}, strides[4] = {}, offsets[4] = {}, fb = 0;
  std::uint64_t modifiers[4] = {};
  const int planes = gbm_bo_get_plane_count(bo);
  const std::uint64_t modifier = gbm_bo_get_modifier(bo);
  for (int i = 0; i < planes && i < 4; ++i) {
    handles[i] = gbm_bo_get_handle_for_plane(bo, i).u32;
    strides[i] = gbm_bo_get_stride_for_plane(bo, i);
    offsets[i] = gbm_bo_get_offset(bo, i);
    modifiers[i] = modifier;
  }
  const std::uint32_t w = gbm_bo_get_width(bo), h = gbm_bo_get_height(bo), format = gbm_bo_get_format(bo);
  int rc = -1;
  if (modifier != DRM_FORMAT_MOD_INVALID)
    rc = drmModeAddFB2WithModifiers(out_.fd.get(), w, h, format, handles, strides, offsets, modifiers, &fb,
                                    DRM_MODE_FB_MODIFIERS);
  if (rc != 0) rc = drmModeAddFB2(out_.fd.get(), w, h, format, handles, strides, offsets, &fb, 0);
  if (rc != 0) throw DeviceError(out_.path, errno_message("cannot add a framebuffer for a GBM buffer", errno));
  // The framebuffer id itself is the user data (no allocation to free).
  gbm_bo_set_user_data(bo, reinterpret_cast<void*>(std::uintptr_t(fb)),  // NOLINT(performance-no-int-to-ptr)
                       &destroy_framebuffer);
  ++fbs_created_;
  return fb;
}

bool GbmScanout::atomic_modeset(std::uint32_t fb, std::uint32_t flags) {
  AtomicRequest req;
  req.add(out_.connector_id, ids_.conn_crtc_id, out_.crtc_id);
  req.add(out_.crtc_id, ids_.crtc_mode_id, mode_blob_);
  req.add(out_.crtc_id, ids_.crtc_active, 1);
  req.add(ids_.plane, ids_.fb_id, fb);
  req.add(ids_.plane, ids_.plane_crtc_id, out_.crtc_id);
  req.add(ids_.plane, ids_.src_x, 0);
  req.add(ids_.plane, ids_.src_y, 0);
  req.add(ids_.plane, ids_.src_w, std::uint64_t(out_.width) << 16);  // 16.16 fixed point
  req.add(ids_.plane, ids_.src_h, std::uint64_t(out_.height) << 16);
  req.add(ids_.plane, ids_.crtc_x, 0);
  req.add(ids_.plane, ids_.crtc_y, 0);
  req.add(ids_.plane, ids_.crtc_w, std::uint64_t(out_.width));
  req.add(ids_.plane, ids_.crtc_h, std::uint64_t(out_.height));
  return drmModeAtomicCommit(out_.fd.get(), req.p, flags | DRM_MODE_ATOMIC_ALLOW_MODESET, this) == 0;
}

void GbmScanout::first_frame(void* bo, std::uint32_t fb) {
  auto* mode = reinterpret_cast<drmModeModeInfo*>(out_.mode.data());
  if (atomic_) {
    if (!mode_blob_ && drmModeCreatePropertyBlob(out_.fd.get(), mode, sizeof *mode, &mode_blob_) != 0)
      throw DeviceError(out_.path, errno_message("cannot create the mode's property blob", errno));
    // Ask first: a refused test-only commit changes nothing, and then the
    // legacy path can still be tried (unless atomic was demanded).
    if (!atomic_modeset(fb, DRM_MODE_ATOMIC_TEST_ONLY)) {
      const int e = errno;
      if (requested_ == Modeset::Atomic)
        throw detail::modeset_error(out_.path, out_.connector_name, out_.width, out_.height, e);
      atomic_ = false;
    } else if (!atomic_modeset(fb, DRM_MODE_PAGE_FLIP_EVENT)) {
      throw detail::modeset_error(out_.path, out_.connector_name, out_.width, out_.height, errno);
    } else {
      pending_ = bo;  // on screen when its event arrives
      mode_set_ = true;
      return;
    }
  }
  if (drmModeSetCrtc(out_.fd.get(), out_.crtc_id, fb, 0, 0, &out_.connector_id, 1, mode) != 0)
    throw detail::modeset_error(out_.path, out_.connector_name, out_.width, out_.height, errno);
  front_ = bo;  // drmModeSetCrtc returns once it is on screen; no event comes
  mode_set_ = true;
  ++flips_;
  last_flip_ns_ = common::monotonic_now_ns();
}

void GbmScanout::page_flip(std::uint32_t fb) {
  int rc = 0;
  if (atomic_) {
    AtomicRequest req;
    req.add(ids_.plane, ids_.fb_id, fb);
    rc = drmModeAtomicCommit(out_.fd.get(), req.p, DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT, this);
  } else {
    rc = drmModePageFlip(out_.fd.get(), out_.crtc_id, fb, DRM_MODE_PAGE_FLIP_EVENT, this);
  }
  if (rc != 0)
    throw DeviceError(out_.path, errno_message(std::string(atomic_ ? "atomic" : "legacy") + " page flip on " +
                                                   out_.connector_name + " failed",
                                               errno));
}

void GbmScanout::flip_front_buffer() {
  if (!surface_) throw std::logic_error("GbmScanout::flip_front_buffer before create_surface");
  if (pending_) throw std::logic_error("GbmScanout::flip_front_buffer while a flip is pending (see ready_for_frame)");
  auto* surface = static_cast<gbm_surface*>(surface_);
  gbm_bo* bo = gbm_surface_lock_front_buffer(surface);
  if (!bo) throw DeviceError(out_.path, "no front buffer to show (was eglSwapBuffers called?)");
  try {
    const std::uint32_t fb = framebuffer_for(bo);
    if (!mode_set_) {
      first_frame(bo, fb);
      return;
    }
    page_flip(fb);
    pending_ = bo;
  } catch (...) {
    gbm_surface_release_buffer(surface, bo);
    throw;
  }
}

void GbmScanout::on_flip(int /*fd*/, unsigned int /*sequence*/, unsigned int sec, unsigned int usec, void* data) {
  auto* self = static_cast<GbmScanout*>(data);
  if (!self->pending_) return;
  if (self->front_)
    gbm_surface_release_buffer(static_cast<gbm_surface*>(self->surface_), static_cast<gbm_bo*>(self->front_));
  self->front_ = std::exchange(self->pending_, nullptr);
  ++self->flips_;
  self->last_flip_ns_ = std::int64_t(sec) * 1000000000 + std::int64_t(usec) * 1000;
}

// Not const: the flip handler it calls updates this object.
void GbmScanout::handle_events() {  // NOLINT(readability-make-member-function-const)
  drmEventContext ctx{};
  ctx.version = 2;
  ctx.page_flip_handler = &GbmScanout::on_flip;
  if (drmHandleEvent(out_.fd.get(), &ctx) != 0 && errno != EAGAIN)
    throw DeviceError(out_.path, errno_message("reading display events failed", errno));
}

std::string GbmScanout::describe() const {
  std::string s = "gbm ";
  s.append(out_.path)
      .append(" ")
      .append(out_.connector_name)
      .append(" ")
      .append(std::to_string(out_.width))
      .append("x")
      .append(std::to_string(out_.height))
      .append("@")
      .append(std::to_string(out_.refresh_hz))
      .append(atomic_ ? " atomic" : " legacy");
  return s;
}

}  // namespace lippmann::drivers

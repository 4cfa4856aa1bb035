#include "drivers/kms_output.h"

#include <drm_fourcc.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include "common/errno_text.h"
#include "drivers/device_error.h"

namespace lippmann::drivers {

static_assert(sizeof(drmModeModeInfo) == 68, "KmsOutput keeps the mode as 68 opaque bytes");

std::vector<std::string> drm_card_nodes() {
  std::vector<std::string> nodes;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/dri", ec))
    if (e.path().filename().string().rfind("card", 0) == 0) nodes.push_back(e.path().string());
  std::sort(nodes.begin(), nodes.end());
  return nodes;
}

std::string drm_connector_name(std::uint32_t connector_type, std::uint32_t connector_type_id) {
  const char* type = drmModeGetConnectorTypeName(connector_type);
  return std::string(type ? type : "Unknown") + "-" + std::to_string(connector_type_id);
}

namespace {

struct Resources {
  drmModeResPtr p;
  explicit Resources(int fd) : p(drmModeGetResources(fd)) {}
  ~Resources() {
    if (p) drmModeFreeResources(p);
  }
};

struct Connector {
  drmModeConnectorPtr p;
  Connector(int fd, std::uint32_t id) : p(drmModeGetConnector(fd, id)) {}
  ~Connector() {
    if (p) drmModeFreeConnector(p);
  }
  Connector(const Connector&) = delete;
};

std::string modes_text(const drmModeConnector* c) {
  std::string s;
  for (int m = 0; m < c->count_modes; ++m)
    s += (m ? ", " : "") + std::to_string(c->modes[m].hdisplay) + "x" + std::to_string(c->modes[m].vdisplay) + "@" +
         std::to_string(c->modes[m].vrefresh);
  return s.empty() ? "none" : s;
}

/// The CRTC that can drive the connector: its current encoder's, else the
/// first one any of its encoders can use.
std::uint32_t find_crtc(int fd, const drmModeRes* res, const drmModeConnector* conn) {
  if (conn->encoder_id) {
    if (drmModeEncoderPtr e = drmModeGetEncoder(fd, conn->encoder_id)) {
      const std::uint32_t crtc = e->crtc_id;
      drmModeFreeEncoder(e);
      if (crtc) return crtc;
    }
  }
  for (int i = 0; i < conn->count_encoders; ++i) {
    drmModeEncoderPtr e = drmModeGetEncoder(fd, conn->encoders[i]);
    if (!e) continue;
    const std::uint32_t possible = e->possible_crtcs;
    drmModeFreeEncoder(e);
    for (int k = 0; k < res->count_crtcs; ++k)
      if (possible & (1u << k)) return res->crtcs[k];
  }
  return 0;
}

}  // namespace

KmsOutput::KmsOutput(const KmsOutputConfig& config) {
  // The device: the one named, or the first card with the connector wanted.
  std::vector<std::string> candidates =
      config.device == "auto" || config.device.empty() ? drm_card_nodes() : std::vector<std::string>{config.device};
  if (candidates.empty()) throw DeviceError("/dev/dri", "no DRM card (no display driver loaded)");
  std::string reasons;
  for (const std::string& node : candidates) {
    UniqueFd fd(::open(node.c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK));
    if (!fd.valid()) {
      reasons += "; " + node + ": " + errno_text(errno);
      continue;
    }
    Resources res(fd.get());
    if (!res.p) {
      reasons += "; " + node + ": not a KMS device";
      continue;
    }
    for (int i = 0; i < res.p->count_connectors && !connector_id_; ++i) {
      Connector c(fd.get(), res.p->connectors[i]);
      if (!c.p) continue;
      const std::string name = drm_connector_name(c.p->connector_type, c.p->connector_type_id);
      if (!config.connector.empty() && name != config.connector) continue;
      if (c.p->connection != DRM_MODE_CONNECTED || c.p->count_modes == 0) {
        reasons.append("; ").append(node).append(": ").append(name).append(" is not connected");
        continue;
      }
      // The mode: the one asked for, else the preferred one, else the first.
      int pick = -1;
      for (int m = 0; m < c.p->count_modes; ++m) {
        const drmModeModeInfo& mi = c.p->modes[m];
        if (config.width_px > 0) {
          if (mi.hdisplay == config.width_px && mi.vdisplay == config.height_px && pick < 0) pick = m;
        } else if (mi.type & DRM_MODE_TYPE_PREFERRED) {
          pick = m;
          break;
        }
      }
      if (pick < 0 && config.width_px <= 0) pick = 0;
      if (pick < 0) {
        reasons.append("; ")
            .append(node)
            .append(": ")
            .append(name)
            .append(" has no mode ")
            .append(std::to_string(config.width_px))
            .append("x")
            .append(std::to_string(config.height_px))
            .append(" (modes: ")
            .append(modes_text(c.p))
            .append(")");
        continue;
      }
      const std::uint32_t crtc = find_crtc(fd.get(), res.p, c.p);
      if (!crtc) {
        reasons.append("; ").append(node).append(": no CRTC can drive ").append(name);
        continue;
      }
      const drmModeModeInfo& mi = c.p->modes[pick];
      std::memcpy(mode_.data(), &mi, sizeof mi);
      width_ = mi.hdisplay;
      height_ = mi.vdisplay;
      refresh_hz_ = int(mi.vrefresh);
      connector_id_ = c.p->connector_id;
      connector_name_ = name;
      crtc_id_ = crtc;
    }
    if (connector_id_) {
      path_ = node;
      fd_ = std::move(fd);
      break;
    }
    if (!config.connector.empty() && reasons.find(config.connector) == std::string::npos)
      reasons += "; " + node + ": no connector " + config.connector;
  }
  if (!connector_id_) {
    const std::string dev = config.device == "auto" || config.device.empty() ? "/dev/dri" : config.device;
    throw DeviceError(dev,
                      "no usable display output" + (reasons.empty() ? std::string() : " (" + reasons.substr(2) + ")"));
  }

  saved_crtc_ = drmModeGetCrtc(fd_.get(), crtc_id_);
  for (Buffer& b : buffers_) create_buffer(b);
  fill(buffers_[0], {});
  auto* mode = reinterpret_cast<drmModeModeInfo*>(mode_.data());
  if (drmModeSetCrtc(fd_.get(), crtc_id_, buffers_[0].fb, 0, 0, &connector_id_, 1, mode) != 0) {
    const int e = errno;
    for (Buffer& b : buffers_) destroy_buffer(b);
    if (saved_crtc_) drmModeFreeCrtc(static_cast<drmModeCrtcPtr>(saved_crtc_));
    saved_crtc_ = nullptr;
    throw DeviceError(path_, errno_message("cannot set mode " + std::to_string(width_) + "x" + std::to_string(height_) +
                                               " on " + connector_name_ +
                                               (e == EACCES || e == EPERM ? " (not the DRM master: is another display "
                                                                            "server running?)"
                                                                          : ""),
                                           e));
  }
  front_ = 0;
}

KmsOutput::~KmsOutput() {
  if (auto* saved = static_cast<drmModeCrtcPtr>(saved_crtc_)) {
    // Give the console (or whoever had it) its picture back.
    if (saved->mode_valid)
      drmModeSetCrtc(fd_.get(), saved->crtc_id, saved->buffer_id, saved->x, saved->y, &connector_id_, 1, &saved->mode);
    drmModeFreeCrtc(saved);
  }
  for (Buffer& b : buffers_) destroy_buffer(b);
}

void KmsOutput::create_buffer(Buffer& b) {
  if (drmModeCreateDumbBuffer(fd_.get(), std::uint32_t(width_), std::uint32_t(height_), 32, 0, &b.handle, &b.pitch,
                              &b.size) != 0)
    throw DeviceError(path_, errno_message("cannot create a " + std::to_string(width_) + "x" + std::to_string(height_) +
                                               " dumb buffer",
                                           errno));
  const std::uint32_t handles[4] = {b.handle, 0, 0, 0}, pitches[4] = {b.pitch, 0, 0, 0}, offsets[4] = {0, 0, 0, 0};
  if (drmModeAddFB2(fd_.get(), std::uint32_t(width_), std::uint32_t(height_), DRM_FORMAT_XRGB8888, handles, pitches,
                    offsets, &b.fb, 0) != 0)
    throw DeviceError(path_, errno_message("cannot add an XRGB8888 framebuffer", errno));
  std::uint64_t offset = 0;
  if (drmModeMapDumbBuffer(fd_.get(), b.handle, &offset) != 0)
    throw DeviceError(path_, errno_message("cannot map a dumb buffer", errno));
  void* p = ::mmap(nullptr, b.size, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), off_t(offset));
  if (p == MAP_FAILED) throw DeviceError(path_, errno_message("cannot mmap a dumb buffer", errno));
  b.map = static_cast<std::uint8_t*>(p);
}

void KmsOutput::destroy_buffer(Buffer& b) {
  if (b.map) ::munmap(b.map, b.size);
  if (b.fb) drmModeRmFB(fd_.get(), b.fb);
  if (b.handle) drmModeDestroyDumbBuffer(fd_.get(), b.handle);
  b = Buffer{};
}

void KmsOutput::fill(Buffer& b, const RgbaView& f) const {
  // XRGB8888 is little-endian B, G, R, X in memory. The frame is centred:
  // the panel's pixel grid is the lens array's, so it is never scaled.
  const int ox = (width_ - f.width) / 2, oy = (height_ - f.height) / 2;
  for (int y = 0; y < height_; ++y) {
    std::uint8_t* dst = b.map + std::size_t(y) * b.pitch;
    const int sy = y - oy;
    if (!f.data || sy < 0 || sy >= f.height) {
      std::memset(dst, 0, std::size_t(width_) * 4);
      continue;
    }
    const int x0 = std::max(0, ox), x1 = std::min(width_, ox + f.width);
    if (x0 > 0) std::memset(dst, 0, std::size_t(x0) * 4);
    if (x1 < width_) std::memset(dst + std::size_t(std::max(x1, 0)) * 4, 0, std::size_t(width_ - std::max(x1, 0)) * 4);
    const std::uint8_t* src = f.data + std::size_t(sy) * f.stride_bytes;
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* s = src + std::size_t(x - ox) * 4;
      std::uint8_t* d = dst + std::size_t(x) * 4;
      d[0] = s[2];
      d[1] = s[1];
      d[2] = s[0];
      d[3] = 0xff;
    }
  }
}

void KmsOutput::flip_to(int index) {
  if (drmModePageFlip(fd_.get(), crtc_id_, buffers_[std::size_t(index)].fb, DRM_MODE_PAGE_FLIP_EVENT, this) != 0)
    throw DeviceError(path_, errno_message("page flip on " + connector_name_ + " failed", errno));
  pending_ = index;
}

void KmsOutput::present(const RgbaView& frame) {
  if (pending_ < 0) {
    const int b = (front_ + 1) % 3;
    fill(buffers_[std::size_t(b)], frame);
    flip_to(b);
    return;
  }
  // A flip is pending: the buffer that is neither on screen nor pending waits.
  int b = 0;
  while (b == front_ || b == pending_) ++b;
  if (waiting_ >= 0) ++replaced_;
  fill(buffers_[std::size_t(b)], frame);
  waiting_ = b;
}

void KmsOutput::on_flip(int /*fd*/, unsigned int /*sequence*/, unsigned int /*sec*/, unsigned int /*usec*/,
                        void* data) {
  auto* self = static_cast<KmsOutput*>(data);
  self->front_ = self->pending_;
  self->pending_ = -1;
  ++self->flips_;
}

void KmsOutput::handle_events() {
  drmEventContext ctx{};
  ctx.version = 2;
  ctx.page_flip_handler = &KmsOutput::on_flip;
  if (drmHandleEvent(fd_.get(), &ctx) != 0 && errno != EAGAIN)
    throw DeviceError(path_, errno_message("reading display events failed", errno));
  if (pending_ < 0 && waiting_ >= 0) flip_to(std::exchange(waiting_, -1));
}

std::string KmsOutput::describe() const {
  return "kms " + path_ + " " + connector_name_ + " " + std::to_string(width_) + "x" + std::to_string(height_) + "@" +
         std::to_string(refresh_hz_);
}

}  // namespace lippmann::drivers

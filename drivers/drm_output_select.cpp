#include "drivers/drm_output_select.h"

#include <fcntl.h>
#include <xf86drm.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include "common/errno_text.h"
#include "drivers/device_error.h"

namespace lippmann::drivers {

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

namespace detail {

DrmOutput select_drm_output(const KmsOutputConfig& config) {
  DrmOutput out;
  // The device: the one named, or the first card with the connector wanted.
  std::vector<std::string> candidates =
      config.device == "auto" || config.device.empty() ? drm_card_nodes() : std::vector<std::string>{config.device};
  if (candidates.empty()) throw DeviceError("/dev/dri", "no DRM card (no display driver loaded)");
  std::string reasons;
  for (const std::string& node : candidates) {
    common::UniqueFd fd(::open(node.c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK));
    if (!fd.valid()) {
      reasons += "; " + node + ": " + errno_text(errno);
      continue;
    }
    Resources res(fd.get());
    if (!res.p) {
      reasons += "; " + node + ": not a KMS device";
      continue;
    }
    for (int i = 0; i < res.p->count_connectors && !out.connector_id; ++i) {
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
      static_assert(sizeof mi == sizeof out.mode, "the opaque mode is a drmModeModeInfo");
      std::memcpy(out.mode.data(), &mi, sizeof mi);
      out.width = mi.hdisplay;
      out.height = mi.vdisplay;
      out.refresh_hz = int(mi.vrefresh);
      out.connector_id = c.p->connector_id;
      out.connector_name = name;
      out.crtc_id = crtc;
    }
    if (out.connector_id) {
      out.path = node;
      out.fd = std::move(fd);
      return out;
    }
    if (!config.connector.empty() && reasons.find(config.connector) == std::string::npos)
      reasons += "; " + node + ": no connector " + config.connector;
  }
  const std::string dev = config.device == "auto" || config.device.empty() ? "/dev/dri" : config.device;
  throw DeviceError(dev,
                    "no usable display output" + (reasons.empty() ? std::string() : " (" + reasons.substr(2) + ")"));
}

DeviceError modeset_error(const std::string& path, const std::string& connector, int width, int height, int e) {
  std::string what = "cannot set mode ";
  what.append(std::to_string(width)).append("x").append(std::to_string(height)).append(" on ").append(connector);
  if (e == EACCES || e == EPERM) what.append(" (not the DRM master: is another display server running?)");
  return {path, errno_message(what, e)};
}

drmModeCrtcPtr save_crtc(int fd, std::uint32_t crtc_id) {
  return drmModeGetCrtc(fd, crtc_id);
}

void restore_crtc(int fd, drmModeCrtcPtr saved, std::uint32_t connector_id) {
  if (!saved) return;
  if (saved->mode_valid)
    drmModeSetCrtc(fd, saved->crtc_id, saved->buffer_id, saved->x, saved->y, &connector_id, 1, &saved->mode);
  drmModeFreeCrtc(saved);
}

}  // namespace detail
}  // namespace lippmann::drivers

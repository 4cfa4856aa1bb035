#include <fcntl.h>
#include <unistd.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <cerrno>
#include <cstring>

#include "common/errno_text.h"
#include "common/unique_fd.h"
#include "drivers/device_inventory.h"
#include "drivers/kms_output.h"

namespace lippmann::drivers {

namespace {

const char* connection_name(drmModeConnection c) {
  switch (c) {
    case DRM_MODE_CONNECTED:
      return "connected";
    case DRM_MODE_DISCONNECTED:
      return "disconnected";
    default:
      return "unknown";
  }
}

}  // namespace

std::vector<DrmDeviceInfo> list_drm_devices() {
  std::vector<DrmDeviceInfo> out;
  for (const auto& node : drm_card_nodes()) {
    DrmDeviceInfo info;
    info.path = node;
    common::UniqueFd fd(::open(node.c_str(), O_RDWR | O_CLOEXEC));
    if (!fd.valid()) {
      info.error = errno_text(errno);
      out.push_back(std::move(info));
      continue;
    }
    if (drmVersionPtr v = drmGetVersion(fd.get())) {
      info.driver = v->name;
      drmFreeVersion(v);
    }
    drmModeResPtr res = drmModeGetResources(fd.get());
    if (!res) {
      info.error = "not a KMS device (no mode resources)";
      out.push_back(std::move(info));
      continue;
    }
    for (int i = 0; i < res->count_connectors; ++i) {
      drmModeConnectorPtr c = drmModeGetConnector(fd.get(), res->connectors[i]);
      if (!c) continue;
      DrmConnectorInfo ci;
      ci.name = drm_connector_name(c->connector_type, c->connector_type_id);
      ci.status = connection_name(c->connection);
      for (int m = 0; m < c->count_modes; ++m)
        ci.modes.push_back(std::to_string(c->modes[m].hdisplay) + "x" + std::to_string(c->modes[m].vdisplay) + "@" +
                           std::to_string(c->modes[m].vrefresh));
      drmModeFreeConnector(c);
      info.connectors.push_back(std::move(ci));
    }
    drmModeFreeResources(res);
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace lippmann::drivers

#pragma once
// Small pieces the parts' status reports share.

#include <nlohmann/json.hpp>
#include <optional>

#include "vision/geometry.h"

namespace lippmann::daemon {

/// [x, y, z], or null.
inline nlohmann::json vec_json(const std::optional<vision::Vec3>& v) {
  if (!v) return nullptr;
  return nlohmann::json::array({v->x, v->y, v->z});
}

}  // namespace lippmann::daemon

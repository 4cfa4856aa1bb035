#pragma once
// Small pieces the parts' status reports share.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "vision/geometry.h"

namespace lippmann::daemon {

/// [x, y, z], or null.
inline nlohmann::json vec_json(const std::optional<vision::Vec3>& v) {
  if (!v) return nullptr;
  return nlohmann::json::array({v->x, v->y, v->z});
}

/// The document as text that is always valid UTF-8 (what the daemon serves
/// and writes: a scene directory's Latin-1 name must not make dump() throw).
/// Invalid bytes become U+FFFD.
inline std::string json_text(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace lippmann::daemon

#pragma once
// `screenshot` replies: encoding a panel-sized PNG takes the loop some
// milliseconds, so a storm of requests gets the same PNG for up to a second
// (one encode a second at most).

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "render/image.h"
#include "service/daemon/control_socket.h"

namespace lippmann::daemon {

class ScreenshotCache {
 public:
  /// The reply for a request at `now_ns` when `frame` frames were presented:
  /// the cached PNG when it is younger than a second, else `capture()`
  /// encoded. `extra` is added to the JSON line.
  ControlReply reply(std::int64_t now_ns, std::uint64_t frame,
                     const std::function<const render::ImageRGBA8&()>& capture, const nlohmann::json& extra);

 private:
  std::string png_;
  std::uint64_t frame_ = 0;
  int width_ = 0, height_ = 0;
  std::int64_t made_ns_ = 0;
};

}  // namespace lippmann::daemon

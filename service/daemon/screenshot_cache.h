#pragma once
// `screenshot` replies. Encoding a panel-sized PNG is costly (an 8192 x 5120
// panel's took the loop 1.26 s, issue 26): a storm of requests gets the same
// PNG for up to a second (one encode a second at most), and a frame larger
// than kInlinePixels is encoded off the loop. Its request copies the frame
// (tens of ms at the largest panel), starts the encode on a thread of its
// own and is answered with a retry (control_protocol.h, retry_reply): the
// client asks again after the encode's expected time and gets the PNG of
// the frame shown when it first asked. A small frame (the seed's panel is
// 0.8 Mpx, about 20 ms) is encoded at once, as before. PNG replies are at
// most kRepliesPerS a second (each is megabytes the loop writes).

#include <cstdint>
#include <functional>
#include <future>
#include <nlohmann/json.hpp>
#include <string>

#include "render/image.h"
#include "service/daemon/control_socket.h"
#include "service/daemon/rate_limit.h"

namespace lippmann::daemon {

class ScreenshotCache {
 public:
  /// Frames up to this many pixels are encoded on the loop.
  static constexpr std::uint64_t kInlinePixels = std::uint64_t(1) << 20;
  /// PNG replies a second, all clients together.
  static constexpr double kRepliesPerS = 4;

  ScreenshotCache() = default;
  ~ScreenshotCache();  // waits for an encode in flight
  ScreenshotCache(const ScreenshotCache&) = delete;
  ScreenshotCache& operator=(const ScreenshotCache&) = delete;

  /// The reply for a request at `now_ns` when `frame` frames were presented:
  /// the cached PNG when it is younger than a second, else `capture()`
  /// encoded (at once, or off the loop with a retry reply). `extra` is added
  /// to the JSON line of a PNG reply.
  ControlReply reply(std::int64_t now_ns, std::uint64_t frame,
                     const std::function<const render::ImageRGBA8&()>& capture, const nlohmann::json& extra);

  /// Encodes done off the loop, and requests answered with a retry.
  std::uint64_t encoded_off_loop() const { return off_loop_; }
  std::uint64_t retries() const { return retries_; }

 private:
  struct Png {
    std::string bytes;
    std::uint64_t frame = 0;
    int width = 0, height = 0;
    std::int64_t made_ns = 0;
    double encode_s = 0;
  };
  static Png encode(const render::ImageRGBA8& image, std::uint64_t frame, std::int64_t now_ns);
  ControlReply retry_reply_now() const;

  Png png_;
  render::ImageRGBA8 snapshot_;  // what pending_ encodes; untouched while it runs
  std::future<Png> pending_;
  RateLimit replies_{1.0 / kRepliesPerS};
  double last_encode_s_ = 0.05;
  std::uint64_t off_loop_ = 0, retries_ = 0;
};

}  // namespace lippmann::daemon

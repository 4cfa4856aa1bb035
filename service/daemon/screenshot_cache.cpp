#include "service/daemon/screenshot_cache.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <utility>
#include <vector>

#include "formats/image_io.h"
#include "service/daemon/status_json.h"

namespace lippmann::daemon {

ScreenshotCache::~ScreenshotCache() {
  if (pending_.valid()) pending_.wait();
}

ScreenshotCache::Png ScreenshotCache::encode(const render::ImageRGBA8& image, std::uint64_t frame,
                                             std::int64_t now_ns) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::uint8_t> png = formats::encode_png(image);
  Png p{.bytes = std::string(png.begin(), png.end()),
        .frame = frame,
        .width = image.width,
        .height = image.height,
        .made_ns = now_ns,
        .encode_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  return p;
}

ControlReply ScreenshotCache::retry_reply_now() const {
  // The encode's expected time (the last one's), at least 20 ms, at most 2 s.
  return {retry_reply("the screenshot is being encoded", std::clamp(last_encode_s_, 0.02, 2.0), "screenshot"), {}};
}

ControlReply ScreenshotCache::reply(std::int64_t now_ns, std::uint64_t frame,
                                    const std::function<const render::ImageRGBA8&()>& capture,
                                    const nlohmann::json& extra) {
  if (pending_.valid() && pending_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    // Encoding failed (an empty frame): said now, and a later request tries again.
    try {
      png_ = pending_.get();
      last_encode_s_ = png_.encode_s;
      // Fresh from now: an encode slower than a second (a loaded machine)
      // would otherwise be stale when it arrives, and start the next.
      png_.made_ns = now_ns;
    } catch (const std::exception& e) {
      return {json_text({{"ok", false}, {"error", std::string("screenshot: ") + e.what()}}), {}};
    }
  }
  if (png_.bytes.empty() || now_ns - png_.made_ns >= 1'000'000'000) {
    if (pending_.valid()) {
      ++retries_;
      return retry_reply_now();
    }
    const render::ImageRGBA8& f = capture();
    if (std::uint64_t(std::max(0, f.width)) * std::uint64_t(std::max(0, f.height)) <= kInlinePixels) {
      png_ = encode(f, frame, now_ns);
      last_encode_s_ = png_.encode_s;
    } else {
      ++off_loop_;
      ++retries_;
      // Into a buffer kept from one encode to the next: a first copy of the
      // largest frame faults in 160 MiB (0.37 s here), a later one is a
      // memcpy into warm pages (9 ms). The loop leaves it alone meanwhile.
      snapshot_.width = f.width;
      snapshot_.height = f.height;
      snapshot_.pixels.assign(f.pixels.begin(), f.pixels.end());
      pending_ = std::async(std::launch::async, [&image = std::as_const(snapshot_), frame, now_ns] {
        // At a lower priority (nice 5: about a third of the weight of the
        // loop's and the renderer's threads): on a machine with few cores the
        // encode yields to them, and still finishes under load (at nice 19
        // it starved behind a parallel test here).
        static_cast<void>(::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 5));
        return encode(image, frame, now_ns);
      });
      return retry_reply_now();
    }
  }
  // Each PNG reply is megabytes the loop writes to a socket (20 MB at the
  // largest panel): at most kRepliesPerS a second, the rest told to retry.
  if (const double wait = replies_.take(now_ns); wait > 0) {
    ++retries_;
    return {retry_reply("screenshots: at most " + std::to_string(int(kRepliesPerS)) + " a second", wait, "screenshot"),
            {}};
  }
  nlohmann::json j = {{"ok", true},
                      {"png_bytes", png_.bytes.size()},
                      {"frame", png_.frame},
                      {"width", png_.width},
                      {"height", png_.height}};
  j.update(extra);
  return {json_text(j), png_.bytes};
}

}  // namespace lippmann::daemon

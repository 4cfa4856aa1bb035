#include "service/daemon/screenshot_cache.h"

#include <vector>

#include "formats/image_io.h"
#include "service/daemon/status_json.h"

namespace lippmann::daemon {

ControlReply ScreenshotCache::reply(std::int64_t now_ns, std::uint64_t frame,
                                    const std::function<const render::ImageRGBA8&()>& capture,
                                    const nlohmann::json& extra) {
  if (png_.empty() || now_ns - made_ns_ >= 1'000'000'000) {
    const render::ImageRGBA8& f = capture();
    const std::vector<std::uint8_t> png = formats::encode_png(f);
    png_.assign(png.begin(), png.end());
    frame_ = frame;
    width_ = f.width;
    height_ = f.height;
    made_ns_ = now_ns;
  }
  nlohmann::json j = {
      {"ok", true}, {"png_bytes", png_.size()}, {"frame", frame_}, {"width", width_}, {"height", height_}};
  j.update(extra);
  return {json_text(j), png_};
}

}  // namespace lippmann::daemon

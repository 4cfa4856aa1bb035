#include "render/scene.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "common/format.h"

namespace lippmann::render {
namespace {
using common::format_number;
}  // namespace

int interactive_layer(const Scene& s) {
  for (std::size_t i = 0; i < s.layers.size(); ++i)
    if (s.layers[i].interactive) return int(i);
  return -1;
}

int find_layer(const Scene& s, const std::string& name) {
  for (std::size_t i = 0; i < s.layers.size(); ++i)
    if (s.layers[i].name == name) return int(i);
  return -1;
}

std::vector<ParamIssue> validate(const Scene& s) {
  std::vector<ParamIssue> out = validate(s.display);
  std::set<std::string> names;
  int interactive = 0;
  for (std::size_t i = 0; i < s.layers.size(); ++i) {
    const Layer& l = s.layers[i];
    const std::string k = "layer[" + std::to_string(i) + "].";
    if (l.name.empty()) out.push_back({k + "name", "\"\"", "must not be empty"});
    if (!names.insert(l.name).second) out.push_back({k + "name", "\"" + l.name + "\"", "is used by an earlier layer"});
    if (!l.image || l.image->empty()) out.push_back({k + "image", l.name, "has no pixels"});
    if (!std::isfinite(l.depth_mm) || std::abs(l.depth_mm) > kMaxLayerDepthMm)
      out.push_back({k + "depth_mm", format_number(l.depth_mm), "must be finite, |z| <= 10000 mm"});
    auto size_ok = [](double v) { return std::isfinite(v) && v > 0.0 && v <= 1.0e4; };
    if (!size_ok(l.width_mm))
      out.push_back({k + "size_mm[0]", format_number(l.width_mm), "must be > 0 and <= 10000 mm"});
    if (!size_ok(l.height_mm))
      out.push_back({k + "size_mm[1]", format_number(l.height_mm), "must be > 0 and <= 10000 mm"});
    auto pos_ok = [](double v) { return std::isfinite(v) && std::abs(v) <= 1.0e4; };
    if (!pos_ok(l.center_x_mm))
      out.push_back({k + "center_mm[0]", format_number(l.center_x_mm), "must be finite, |x| <= 10000 mm"});
    if (!pos_ok(l.center_y_mm))
      out.push_back({k + "center_mm[1]", format_number(l.center_y_mm), "must be finite, |y| <= 10000 mm"});
    if (l.interactive && ++interactive == 2)
      out.push_back({k + "interactive", "true", "only one layer may be interactive"});
  }
  if (s.effects.supersample < 1 || s.effects.supersample > 16)
    out.push_back({"effects.supersample", std::to_string(s.effects.supersample), "must be between 1 and 16"});
  if (s.effects.viewer_distance && !s.display.viewer_distance_mm)
    out.push_back({"effects.viewer_distance", "true", "needs display.viewer_distance_mm to be set"});
  return out;
}

void check_renderable(const Scene& scene, const Effects& effects) {
  const auto issues = validate(scene);
  if (!issues.empty()) throw std::invalid_argument("invalid scene: " + to_string(issues.front()));
  if (effects.supersample < 1 || effects.supersample > 16)
    throw std::invalid_argument("supersample must be between 1 and 16");
}

std::string move_error(int index, int count, double cx, double cy, double z) {
  if (index < 0 || index >= count) return "no layer with index " + std::to_string(index);
  auto bad = [](double v) { return !std::isfinite(v) || std::abs(v) > kMaxLayerDepthMm; };
  if (bad(cx) || bad(cy) || bad(z)) return "position must be finite with every coordinate within 10000 mm";
  return "";
}

}  // namespace lippmann::render

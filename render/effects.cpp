#include "render/effects.h"

#include "render/layer_sampling.h"

namespace lippmann::render {

std::vector<EffectNote> needed_effects(const Scene& s) {
  std::vector<EffectNote> needs;
  const int inter = interactive_layer(s);
  if (s.layers.size() >= 2 && inter >= 0) {
    needs.push_back(
        {"occlusion", "layer '" + s.layers[inter].name + "' is interactive and can move in front of another layer"});
  } else if (s.layers.size() >= 2) {
    const RayGeometry g = make_ray_geometry(s.display, 1, s.display.viewer_distance_mm.has_value());
    std::vector<LayerSampling> samples;
    for (const Layer& l : s.layers) samples.push_back(sample_layer(g, l));
    for (std::size_t a = 0; a < samples.size() && needs.empty(); ++a)
      for (std::size_t b = a + 1; b < samples.size(); ++b)
        if (footprints_intersect(g, s.layers[a], samples[a], s.layers[b], samples[b])) {
          needs.push_back(
              {"occlusion", "layers '" + s.layers[a].name + "' and '" + s.layers[b].name + "' overlap in some view"});
          break;
        }
  }
  for (const Layer& l : s.layers)
    if (l.image && l.image->has_transparency()) {
      needs.push_back({"alpha", "image of layer '" + l.name + "' has transparent pixels"});
      break;
    }
  if (s.display.viewer_distance_mm) needs.push_back({"viewer_distance", "display.viewer_distance_mm is set"});
  return needs;
}

Effects effects_from_needs(const std::vector<EffectNote>& needs) {
  Effects e;
  for (const EffectNote& n : needs) {
    if (n.effect == "occlusion") e.occlusion = true;
    if (n.effect == "alpha") e.alpha = true;
    if (n.effect == "viewer_distance") e.viewer_distance = true;
  }
  return e;
}

std::vector<EffectNote> missing_effects(const std::vector<EffectNote>& needs, const Effects& declared) {
  std::vector<EffectNote> missing;
  for (const EffectNote& n : needs) {
    const bool on = (n.effect == "occlusion" && declared.occlusion) || (n.effect == "alpha" && declared.alpha) ||
                    (n.effect == "viewer_distance" && declared.viewer_distance);
    if (!on) missing.push_back(n);
  }
  return missing;
}

}  // namespace lippmann::render

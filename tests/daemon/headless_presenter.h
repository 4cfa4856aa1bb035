#pragma once
// A presenter on headless output (memory only) and a one-layer scene, for
// the in-process tests.

#include <algorithm>
#include <memory>

#include "render/scene.h"
#include "service/daemon/presenter.h"

namespace lippmann::daemon::test {

inline void configure_headless(Presenter& p, RenderConfig::Backend backend) {
  OutputConfig headless;
  headless.kind = OutputConfig::Kind::headless;
  RenderConfig r;
  r.backend = backend;
  p.configure(headless, r, 0.5, 10, true, false);
}

// An interactive 8 x 8 mm white layer 10 mm in front of the panel.
inline render::Scene one_layer_scene() {
  render::Scene s;
  s.display = render::DisplayParams{};
  render::Layer l;
  l.name = "dot";
  auto img = std::make_shared<render::ImageRGBA8>(8, 8);
  std::fill(img->pixels.begin(), img->pixels.end(), std::uint8_t(255));
  l.image = img;
  l.depth_mm = 10;
  l.width_mm = l.height_mm = 8;
  l.interactive = true;
  s.layers.push_back(l);
  return s;
}

}  // namespace lippmann::daemon::test

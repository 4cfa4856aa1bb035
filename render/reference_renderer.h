#pragma once
// The straightforward scalar renderer: every pixel on its own, every formula
// from docs/geometry.md evaluated in place (lens by cell, display ray, layers
// front to back, 4-tap bilinear from the 8-bit image, "under" compositing). It
// is the oracle the fast renderer is tested against and the benchmark's baseline.
// Not used by the product.

#include "render/scene.h"

namespace lippmann::render {

ImageRGBA8 render_reference(const Scene& scene, const Effects& effects);

}  // namespace lippmann::render

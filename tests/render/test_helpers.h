#pragma once
// Small scene builders shared by the render tests.

#include <cstdint>
#include <memory>
#include <random>

#include "render/scene.h"

namespace lippmann::test {

/// A textured opaque image (smooth colour gradient plus a deterministic random
/// checker) so that depth and parallax measures have structure to lock onto.
inline std::shared_ptr<const render::ImageRGBA8> textured_image(int w, int h, unsigned seed) {
  auto img = std::make_shared<render::ImageRGBA8>(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> bit(0, 1);
  const int cell = 4;
  std::vector<int> cells(std::size_t((w / cell + 1) * (h / cell + 1)));
  for (int& c : cells) c = bit(rng);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      std::uint8_t* p = img->at(c, r);
      const int on = cells[std::size_t(r / cell) * std::size_t(w / cell + 1) + std::size_t(c / cell)];
      p[0] = std::uint8_t(on ? 230 : 30);
      p[1] = std::uint8_t(40 + 170 * c / std::max(1, w - 1));
      p[2] = std::uint8_t(40 + 170 * r / std::max(1, h - 1));
      p[3] = 255;
    }
  return img;
}

/// A uniformly coloured image, with alpha.
inline std::shared_ptr<const render::ImageRGBA8> solid_image(int w, int h, std::uint8_t r, std::uint8_t g,
                                                             std::uint8_t b, std::uint8_t a = 255) {
  auto img = std::make_shared<render::ImageRGBA8>(w, h);
  for (std::size_t i = 0; i < img->pixels.size(); i += 4) {
    img->pixels[i] = r;
    img->pixels[i + 1] = g;
    img->pixels[i + 2] = b;
    img->pixels[i + 3] = a;
  }
  return img;
}

inline render::Layer make_layer(std::string name, std::shared_ptr<const render::ImageRGBA8> img, double z, double w_mm,
                                double h_mm, double cx = 0, double cy = 0) {
  render::Layer l;
  l.name = std::move(name);
  l.image = std::move(img);
  l.depth_mm = z;
  l.width_mm = w_mm;
  l.height_mm = h_mm;
  l.center_x_mm = cx;
  l.center_y_mm = cy;
  return l;
}

/// Moves layer `index` of the scene `r` was made from to (x, y, z) and tells
/// whether the incrementally updated frame equals a full render of the moved
/// scene by a new renderer (every renderer's move must recompute all the
/// pixels the layer left and reached).
template <class Renderer>
bool move_equals_full_render(Renderer& r, const render::Scene& s, const render::Effects& e, int index, double x,
                             double y, double z) {
  if (!r.move_layer(index, x, y, z).ok) return false;
  render::Scene moved = s;
  moved.layers[std::size_t(index)].center_x_mm = x;
  moved.layers[std::size_t(index)].center_y_mm = y;
  moved.layers[std::size_t(index)].depth_mm = z;
  Renderer full(moved, e);
  full.render();
  return r.frame().pixels == full.frame().pixels;
}

}  // namespace lippmann::test

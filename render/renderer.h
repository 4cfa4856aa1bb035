#pragma once
// The renderer seam (docs/gpu.md, "One renderer seam"): what the daemon and
// the tools need of a renderer of elemental image arrays, whether it draws on
// the CPU (render/cpu_renderer.h) or the GPU (render/gpu/gpu_renderer.h).
// Both check a scene with check_renderable and refuse a move with move_error
// (render/scene.h), and both draw in front_to_back order.

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "common/parallel.h"
#include "render/scene.h"

namespace lippmann::render {

struct MoveResult {
  bool ok = false;
  std::string error;  // why the move was refused (the frame is unchanged)
  long long pixels_recomputed = 0;
};

/// Indices of `count` layers in draw order, front to back: depth descending,
/// file order on ties. `depth(i)` is layer i's depth.
template <class DepthOf>
std::vector<int> front_to_back(std::size_t count, DepthOf depth) {
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return depth(a) > depth(b); });
  return order;
}

class Renderer {
 public:
  virtual ~Renderer() = default;
  /// "cpu" or "gpu".
  virtual const char* backend() const = 0;
  /// Draws the whole frame; frame() holds it afterwards.
  virtual void render() = 0;
  /// Moves layer `index` to centre (cx, cy) at depth z. A non-finite or
  /// out-of-range value is refused with a reason and changes nothing. The
  /// CPU renderer updates frame() at once (the pixels concerned); the GPU
  /// renderer changes what the next draw shows.
  virtual MoveResult move_layer(int index, double center_x_mm, double center_y_mm, double depth_mm) = 0;
  /// Makes frame() show every move so far: nothing on the CPU, a draw and a
  /// read-back on the GPU.
  virtual void sync_frame() = 0;
  virtual const ImageRGBA8& frame() const = 0;
  virtual const Effects& effects() const = 0;
  virtual const Layer& layer(int index) const = 0;
  virtual int layer_count() const = 0;
  /// Later frames are drawn with `parallel` (the CPU renderer's threads; the
  /// GPU ignores it).
  virtual void set_parallel(common::ParallelFor parallel) = 0;
};

}  // namespace lippmann::render

#pragma once
// The CPU reference renderer of elemental image arrays (EIA): for every panel
// pixel, the display ray from the pixel centre through its lens centre, the
// layers it meets front to back (greatest z first), bilinear texture samples,
// alpha. Ray geometry is computed once per display; moving a layer recomputes
// only the pixels whose rays met it before or meet it now.

#include <string>
#include <vector>

#include "common/parallel.h"
#include "render/layer_sampling.h"
#include "render/ray_geometry.h"
#include "render/renderer.h"
#include "render/scene.h"

namespace lippmann::render {

/// Premultiplied RGBA in [0, 1], as one 4-lane vector (GCC/Clang vector
/// extension: one SSE or NEON register, so every colour operation is one
/// instruction on either architecture).
using RGBAf = float __attribute__((vector_size(16)));

class CpuRenderer final : public Renderer {
 public:
  /// `scene` must pass validate(scene). `effects` selects the code paths;
  /// see effects.h for what a scene needs. Throws std::invalid_argument on an
  /// invalid scene.
  CpuRenderer(const Scene& scene, const Effects& effects, common::ParallelFor parallel = {});

  const char* backend() const override { return "cpu"; }

  /// What the float copies of the layers' textures may hold together: 64
  /// MiB, 4 Mi texels (the shipped scenes need at most 1.2 Mi). Past it a
  /// layer is read from its image's bytes: 4 bytes a texel held instead of
  /// 20 (docs/scenes.md, "What a scene holds").
  static constexpr std::size_t kFloatTextureBytes = std::size_t(64) << 20;
  /// Which layers of `scene` get a float copy: in file order, while the
  /// copies fit in kFloatTextureBytes together (the rule the constructor
  /// follows, and formats::scene_bytes counts by).
  static std::vector<bool> float_copied(const Scene& scene);
  /// Bytes the float copies hold (at most kFloatTextureBytes).
  std::size_t float_texture_bytes() const;

  /// Recomputes the whole frame.
  void render() override;

  /// Runs later frames with `parallel` (a renderer made and drawn once on a
  /// loader thread is handed to the loop's thread pool).
  void set_parallel(common::ParallelFor parallel) override { parallel_ = std::move(parallel); }

  /// Moves layer `index` to centre (cx, cy) at depth z and updates the frame
  /// for the pixels concerned. A non-finite or out-of-range value is refused
  /// with a reason and changes nothing.
  MoveResult move_layer(int index, double center_x_mm, double center_y_mm, double depth_mm) override;
  /// Moves update the frame at once: nothing to do.
  void sync_frame() override {}

  const ImageRGBA8& frame() const override { return frame_; }
  const Effects& effects() const override { return effects_; }
  const RayGeometry& geometry() const { return geometry_; }
  const Layer& layer(int index) const override { return layers_.at(std::size_t(index)).layer; }
  int layer_count() const override { return int(layers_.size()); }

 private:
  /// A layer's texels: premultiplied floats while their copies stay within
  /// kFloatTextureBytes (layers in file order), else read from the image's
  /// bytes (shared with the scene: no copy) and premultiplied as they are
  /// read, 1.3 times slower a frame. Every texture copied was 16 bytes a
  /// texel more: two layers at the pixel limit held 2.7 GB (issue 26).
  struct Texture {
    int width = 0, height = 0;
    const std::uint8_t* bytes = nullptr;  // width * height * 4, row-major
    std::vector<RGBAf> texels;            // the float copy, or empty
  };
  /// One horizontal bilinear tap pair, packed: texels t0 and t0 + 1 of the
  /// filtered line (which carries one padding texel past the edge), weight w
  /// of the second. Built from the layer's AxisSampling.
  struct Tap {
    int t0;
    float w;
  };
  struct LayerState {
    Layer layer;
    Texture texture;
    LayerSampling sampling;
    std::vector<Tap> taps;  // per sub-ray column
  };
  static void update_taps(LayerState& st);

  void sort_layers();
  void render_rect(const PixelRect& rect);
  template <bool Occlusion, bool Alpha>
  void render_rows(int r0, int r1, int c0, int c1, std::vector<RGBAf>& line, std::vector<RGBAf>& acc,
                   std::vector<RGBAf>& pix);
  /// The rotated grid's path (RayGeometry::rotated): per pixel its lens from
  /// the table, per layer a per-lens plus a per-axis texel term, a full
  /// bilinear sample per ray and layer.
  template <bool Occlusion, bool Alpha, bool AnyBytes>
  void render_rows_rotated(int r0, int r1, int c0, int c1, std::vector<RGBAf>& pix, std::vector<int>& active);

  Effects effects_;
  common::ParallelFor parallel_;
  RayGeometry geometry_;
  std::vector<LayerState> layers_;
  std::vector<int> order_;  // front to back: depth descending, file order on ties
  int max_texture_width_ = 0;
  bool any_bytes_ = false;  // a layer is read from its bytes (no float copy)
  ImageRGBA8 frame_;
};

}  // namespace lippmann::render

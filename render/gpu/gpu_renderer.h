#pragma once
// The GPU renderer of elemental image arrays: the CPU reference's per-pixel
// model (render/cpu_renderer.h) as one GLES 3.0 fragment shader. The ray
// geometry is the CPU's own table (render/ray_geometry.h, computed in double)
// uploaded as two small float textures, so every pixel gets the same lens as on
// the CPU; layers live in one texture array uploaded once, and moving a layer
// changes uniforms only. The shader is generated from the effects and compiled
// once per renderer (docs/gpu.md).
//
// The same draw() feeds an offscreen framebuffer (render(): draw + readback,
// for previews and tests) and, later, the KMS display's framebuffer.
//
// Ownership: the renderer keeps a reference to its EglContext, which must
// outlive it. Every public call makes that context current on the calling
// thread, so several renderers on several contexts can live in one process.

#include <memory>
#include <string>
#include <vector>

#include "render/cpu_renderer.h"
#include "render/gpu/egl_context.h"
#include "render/gpu/gl_objects.h"
#include "render/gpu/shader_source.h"
#include "render/scene.h"

namespace lippmann::render::gpu {

class GpuRenderer final : public Renderer {
 public:
  /// `scene` must pass validate(scene) (else std::invalid_argument); GPU
  /// limits that the scene exceeds (texture size, layer count) throw GpuError.
  GpuRenderer(EglContext& context, const Scene& scene, const Effects& effects);
  ~GpuRenderer() override;
  GpuRenderer(const GpuRenderer&) = delete;
  GpuRenderer& operator=(const GpuRenderer&) = delete;

  const char* backend() const override { return "gpu"; }

  /// Draws the frame offscreen and reads it back into frame().
  void render() override;
  /// render(): a move changes uniforms only, frame() shows it after this.
  void sync_frame() override { render(); }
  /// The GPU draws in parallel by itself.
  void set_parallel(common::ParallelFor /*parallel*/) override {}

  /// Draws the frame into `framebuffer` (0 = the current surface's default
  /// framebuffer), which must be panel-sized. The display path calls this.
  void draw(unsigned framebuffer);

  /// The renderer's own panel-sized RGBA8 framebuffer, which render() draws into.
  unsigned offscreen_framebuffer() const { return fbo_.get(); }

  /// Moves layer `index` (uniforms only; the next draw shows it). Refuses
  /// non-finite or out-of-range values as CpuRenderer does.
  MoveResult move_layer(int index, double center_x_mm, double center_y_mm, double depth_mm) override;

  /// Replaces a layer's image; re-uploads that layer's texture only (the whole
  /// array when the new image is larger than the array's slices).
  void set_layer_image(int index, std::shared_ptr<const ImageRGBA8> image);

  /// A new display (a panel resize, another lens array): new ray tables and
  /// framebuffer, same compiled program, unless the lens grid changes between
  /// rotated and not (the shader variant changes: one compile).
  /// std::invalid_argument when invalid.
  void set_display(const DisplayParams& display);

  const ImageRGBA8& frame() const override { return frame_; }
  /// The context it draws with.
  EglContext& context() const { return context_; }
  const Effects& effects() const override { return effects_; }
  const Layer& layer(int index) const override { return layers_.at(std::size_t(index)); }
  int layer_count() const override { return int(layers_.size()); }
  const RayGeometry& geometry() const { return geometry_; }
  const ShaderSource& shader_source() const { return source_; }
  ShaderOpCount op_count() const;

  /// How often layer pixels were sent to the GPU (one per layer image sent)
  /// and programs compiled: for tests that upload/compile happen only once.
  int layer_uploads() const { return layer_uploads_; }
  int program_compiles() const { return program_compiles_; }

 private:
  void compile_program();
  void upload_ray_tables();
  void upload_rotated_tables();
  void allocate_layer_array();
  void upload_layer(int index);
  void make_target();
  void upload_uniforms();

  EglContext& context_;
  DisplayParams display_;
  Effects effects_;
  RayGeometry geometry_;
  std::vector<Layer> layers_;
  ShaderSpec spec_;
  ShaderSource source_;

  GlProgram program_;
  GlVertexArray vao_;
  // cols_, rows_: the separable ray tables, or for a rotated grid the
  // sub-sample offsets (N > 1); lens_: a rotated grid's per-pixel lens texture.
  GlTexture cols_, rows_, lens_, layer_array_;
  int array_w_ = 0, array_h_ = 0;
  GlFramebuffer fbo_;
  GlRenderbuffer color_;
  int loc_panel_h_ = -1, loc_rect_ = -1, loc_depth_ = -1, loc_texture_ = -1;
  bool uniforms_dirty_ = true;
  int layer_uploads_ = 0;
  int program_compiles_ = 0;
  ImageRGBA8 frame_;
};

}  // namespace lippmann::render::gpu

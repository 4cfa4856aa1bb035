#pragma once
// An image as it is, onto a GL framebuffer: what the panel shows when the GPU
// owns its framebuffer but the frame is an image (the alignment pattern, the
// calibration markers, the CPU renderer's frame after a GPU failure). The
// image goes into a texture (re-allocated only when its size changes) and is
// copied with glBlitFramebuffer, turned upright (GL's rows run bottom-up),
// centred, cropped or bordered in black as drivers/kms_output.h does.

#include "render/gpu/egl_context.h"
#include "render/gpu/gl_objects.h"
#include "render/image.h"

namespace lippmann::render::gpu {

class ImageBlit {
 public:
  /// Uses `context`, which must outlive this and is made current by draw().
  explicit ImageBlit(EglContext& context);

  /// Draws `image` into `framebuffer` (0: the current surface's default
  /// framebuffer), of `width` x `height` pixels. Throws GpuError on a GL error.
  void draw(const ImageRGBA8& image, unsigned framebuffer, int width, int height);

  int uploads() const { return uploads_; }

 private:
  EglContext& context_;
  GlTexture texture_;
  GlFramebuffer read_;
  int tex_w_ = 0, tex_h_ = 0;
  int uploads_ = 0;
};

}  // namespace lippmann::render::gpu

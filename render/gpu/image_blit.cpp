#include "render/gpu/image_blit.h"

#include <GLES3/gl3.h>

#include <algorithm>

namespace lippmann::render::gpu {

ImageBlit::ImageBlit(EglContext& context) : context_(context) {}

void ImageBlit::draw(const ImageRGBA8& image, unsigned framebuffer, int width, int height) {
  context_.make_current();
  if (!texture_.get() || tex_w_ != image.width || tex_h_ != image.height) {
    GLuint t = 0;
    glGenTextures(1, &t);
    texture_ = GlTexture(t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, image.width, image.height);
    GLuint f = 0;
    glGenFramebuffers(1, &f);
    read_ = GlFramebuffer(f);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, f);
    glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t, 0);
    tex_w_ = image.width;
    tex_h_ = image.height;
  }
  glBindTexture(GL_TEXTURE_2D, texture_.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
  ++uploads_;
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, width, height);
  glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  // Centred: the image's pixel (c, r) lands on (c + dx, r + dy), row 0 at the
  // top; cropped where it is larger than the target.
  const int dx = (width - image.width) / 2, dy = (height - image.height) / 2;
  const int c0 = std::max(0, -dx), c1 = std::min(image.width, width - dx);
  const int r0 = std::max(0, -dy), r1 = std::min(image.height, height - dy);
  if (c0 < c1 && r0 < r1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, read_.get());
    // Texture row r holds image row r; the target's GL row for image row r is
    // height - 1 - (r + dy): a blit with the source rows reversed turns it upright.
    glBlitFramebuffer(c0, r0, c1, r1, c0 + dx, height - (r0 + dy), c1 + dx, height - (r1 + dy), GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  check_gl("image blit");
}

}  // namespace lippmann::render::gpu

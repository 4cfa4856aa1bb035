// ImageBlit: an image onto a GL framebuffer as it is, upright and centred,
// cropped or bordered in black (what the panel shows of the alignment pattern
// and of a CPU frame when the GPU owns the panel's framebuffer).

#include "render/gpu/image_blit.h"

#include <GLES3/gl3.h>
#include <gtest/gtest.h>

#include <algorithm>

namespace lippmann::render::gpu {
namespace {

ImageRGBA8 gradient(int w, int h) {
  ImageRGBA8 im(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      std::uint8_t* p = im.at(c, r);
      p[0] = std::uint8_t(c * 5);
      p[1] = std::uint8_t(r * 7);
      p[2] = std::uint8_t((c + r) % 2 ? 200 : 10);
      p[3] = 255;
    }
  return im;
}

// Draws into an offscreen RGBA8 framebuffer of w x h and reads it back, row 0 at the top.
ImageRGBA8 blit(ImageBlit& b, const ImageRGBA8& image, int w, int h) {
  GLuint rb = 0, fb = 0;
  glGenRenderbuffers(1, &rb);
  glBindRenderbuffer(GL_RENDERBUFFER, rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glGenFramebuffers(1, &fb);
  glBindFramebuffer(GL_FRAMEBUFFER, fb);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
  b.draw(image, fb, w, h);
  ImageRGBA8 out(w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, fb);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, out.pixels.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fb);
  glDeleteRenderbuffers(1, &rb);
  check_gl("test read-back");
  const std::size_t stride = std::size_t(w) * 4;
  for (int a = 0, z = h - 1; a < z; ++a, --z) std::swap_ranges(out.row(a), out.row(a) + stride, out.row(z));
  return out;
}

TEST(ImageBlit, ASmallerImageIsCentredUprightInBlack) {
  auto ctx = EglContext::headless();
  ImageBlit b(*ctx);
  const ImageRGBA8 im = gradient(40, 30);
  const ImageRGBA8 out = blit(b, im, 64, 48);
  const int dx = 12, dy = 9;
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 64; ++c) {
      const bool inside = c >= dx && c < dx + 40 && r >= dy && r < dy + 30;
      for (int k = 0; k < 3; ++k) {
        const int want = inside ? im.at(c - dx, r - dy)[k] : 0;
        ASSERT_EQ(out.at(c, r)[k], want) << c << "," << r << " channel " << k;
      }
    }
}

TEST(ImageBlit, ALargerImageIsCroppedAroundItsCentreAndTheTextureIsKept) {
  auto ctx = EglContext::headless();
  ImageBlit b(*ctx);
  const ImageRGBA8 im = gradient(50, 41);
  const ImageRGBA8 out = blit(b, im, 30, 21);
  const int dx = (30 - 50) / 2, dy = (21 - 41) / 2;  // -10, -10
  for (int r = 0; r < 21; ++r)
    for (int c = 0; c < 30; ++c)
      for (int k = 0; k < 3; ++k) ASSERT_EQ(out.at(c, r)[k], im.at(c - dx, r - dy)[k]) << c << "," << r;
  // The same size again: the texture is reused, the new pixels shown.
  ImageRGBA8 im2 = im;
  im2.at(25, 20)[0] = 77;
  EXPECT_EQ(blit(b, im2, 30, 21).at(25 + dx, 20 + dy)[0], 77);
  EXPECT_EQ(b.uploads(), 2);
}

}  // namespace
}  // namespace lippmann::render::gpu

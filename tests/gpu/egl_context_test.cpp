// The EGL context layer on the machine's real EGL (Mesa llvmpipe in CI). The
// headless platforms must work here, with no display server and no EGL_PLATFORM;
// only the GBM test needs a DRM device and skips loudly without one.

#include "render/gpu/egl_context.h"

#include <GLES3/gl3.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "render/gpu/gl_objects.h"

namespace lippmann::render::gpu {
namespace {

// Clears a fresh 4x4 framebuffer of the current context to `rgb` and reads
// one pixel back: proof that the context really draws.
std::array<int, 3> clear_and_read(float r, float g, float b) {
  GlRenderbuffer rb = make_renderbuffer();
  glBindRenderbuffer(GL_RENDERBUFFER, rb.get());
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 4, 4);
  GlFramebuffer fb = make_framebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, fb.get());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb.get());
  EXPECT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
  glViewport(0, 0, 4, 4);
  glClearColor(r, g, b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  std::uint8_t px[4] = {};
  glReadPixels(1, 1, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, px);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("clear_and_read");
  return {px[0], px[1], px[2]};
}

void forget_display_servers() {
  // Whatever the environment of the test run, the headless path must not
  // need a display server or EGL_PLATFORM (each ctest test is its own process).
  // NOLINTNEXTLINE(concurrency-mt-unsafe): before any EGL call, on the test's one thread
  for (const char* v : {"DISPLAY", "WAYLAND_DISPLAY", "EGL_PLATFORM", "XDG_RUNTIME_DIR"}) unsetenv(v);
}

TEST(EglContext, HeadlessWorksWithoutDisplayServerOrEnvironment) {
  forget_display_servers();
  auto ctx = EglContext::headless();
  const EglInfo& i = ctx->info();
  std::cout << "[egl] platform " << to_string(i.platform) << ", EGL " << i.egl_version << " (" << i.egl_vendor
            << "), GL_RENDERER " << i.gl_renderer << ", " << i.gl_version << std::endl;
  EXPECT_FALSE(i.egl_vendor.empty());
  EXPECT_EQ(i.egl_version.rfind("1.", 0), 0u) << i.egl_version;
  EXPECT_FALSE(i.gl_renderer.empty());
  EXPECT_EQ(i.gl_version.rfind("OpenGL ES 3", 0), 0u) << i.gl_version;
  EXPECT_EQ(clear_and_read(1.0f, 0.0f, 0.5f), (std::array<int, 3>{255, 0, 128}));
}

TEST(EglContext, SurfacelessAndDevicePlatformsBothDraw) {
  forget_display_servers();
  for (EglPlatform p : {EglPlatform::Surfaceless, EglPlatform::Device}) {
    auto ctx = EglContext::on_platform(p);
    EXPECT_EQ(ctx->info().platform, p);
    if (p == EglPlatform::Device) {
      EXPECT_FALSE(ctx->info().device.empty());
    }
    EXPECT_EQ(clear_and_read(0.0f, 1.0f, 0.0f), (std::array<int, 3>{0, 255, 0})) << to_string(p);
  }
}

TEST(EglContext, TwoContextsInOneProcessStayIndependent) {
  forget_display_servers();
  auto a = EglContext::headless();
  auto b = EglContext::headless();  // same EGLDisplay: shares its initialisation
  a->make_current();
  GlTexture ta = make_texture();  // name in a's namespace
  b->make_current();
  EXPECT_EQ(glIsTexture(ta.get()), GL_FALSE) << "contexts must not share objects";
  EXPECT_EQ(clear_and_read(0.0f, 0.0f, 1.0f), (std::array<int, 3>{0, 0, 255}));
  a->make_current();
  EXPECT_EQ(clear_and_read(1.0f, 1.0f, 0.0f), (std::array<int, 3>{255, 255, 0}));
  ta.reset();
  // Destroying one context (and its display reference) leaves the other usable.
  a.reset();
  b->make_current();
  EXPECT_EQ(clear_and_read(0.0f, 1.0f, 1.0f), (std::array<int, 3>{0, 255, 255}));
}

TEST(EglContext, AnUnavailableGlesVersionIsAClearError) {
  forget_display_servers();
  try {
    EglContext::headless(ContextOptions{9, 0});
    FAIL() << "a GLES 9.0 context should not exist";
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("no GLES 9.0 context"), std::string::npos) << e.what();
  }
}

TEST(EglContext, GbmOnADrmDevice) {
  std::string node;
  if (std::filesystem::exists("/dev/dri"))
    for (const auto& e : std::filesystem::directory_iterator("/dev/dri")) {
      const std::string n = e.path().filename().string();
      if (n.rfind("renderD", 0) == 0 || (node.empty() && n.rfind("card", 0) == 0)) node = e.path().string();
    }
  if (node.empty())
    GTEST_SKIP() << "needs a DRM device (/dev/dri/renderD* or /dev/dri/card*) for the GBM "
                    "platform; this machine has none";
  const int fd = open(node.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(fd, 0) << "cannot open " << node;
  {
    auto ctx = EglContext::on_gbm(fd);
    EXPECT_EQ(ctx->info().platform, EglPlatform::Gbm);
    EXPECT_NE(ctx->gbm_device(), nullptr);
    EXPECT_EQ(clear_and_read(1.0f, 0.0f, 0.0f), (std::array<int, 3>{255, 0, 0}));
  }
  close(fd);
}

TEST(EglContext, GbmPlatformCodePathWithoutADrmDevice) {
  // Mesa's GBM falls back to its software driver on a file descriptor that is
  // not a DRM device; that runs our GBM path (gbm_create_device, the GBM
  // platform display, a window-capable config) on any machine. Either it
  // works and draws, or it fails with an error that names the GBM platform.
  const int fd = open("/dev/null", O_RDWR | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  try {
    auto ctx = EglContext::on_gbm(fd);
    EXPECT_EQ(ctx->info().platform, EglPlatform::Gbm);
    EXPECT_NE(ctx->gbm_device(), nullptr);
    EXPECT_EQ(clear_and_read(1.0f, 0.0f, 1.0f), (std::array<int, 3>{255, 0, 255}));
    std::cout << "[egl] gbm on /dev/null: " << ctx->info().gl_renderer << std::endl;
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("gbm"), std::string::npos) << e.what();
  }
  close(fd);
}

}  // namespace
}  // namespace lippmann::render::gpu

#pragma once
// An EGL display plus a current-able OpenGL ES 3 context, on one of three
// platforms: Mesa's surfaceless platform and EGL_EXT_platform_device (both
// headless: drawing goes to framebuffer objects), and GBM on a DRM device
// (the later KMS display path). Needs no environment variable, in particular
// not EGL_PLATFORM: the platform is chosen with eglGetPlatformDisplayEXT.
//
// This is the one piece of render/ that talks to a device (the GPU, through
// EGL); it owns every EGL/GBM handle it creates and releases them in its
// destructor.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace lippmann::render::gpu {

/// Any failure to get or use the GPU. The message names what is missing:
/// the EGL vendor library, a usable display, a GLES 3 context, a GL limit.
class GpuError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class EglPlatform {
  Surfaceless,  // EGL_PLATFORM_SURFACELESS_MESA
  Device,       // EGL_EXT_platform_device (first device that initialises)
  Gbm,          // EGL_PLATFORM_GBM_KHR on a DRM file descriptor
};
inline const char* to_string(EglPlatform p) {
  switch (p) {
    case EglPlatform::Surfaceless:
      return "surfaceless";
    case EglPlatform::Device:
      return "device";
    case EglPlatform::Gbm:
      return "gbm";
  }
  return "?";
}

/// What the context runs on, for logs, `--bench` output and bug reports.
struct EglInfo {
  EglPlatform platform = EglPlatform::Surfaceless;
  std::string egl_vendor;   // EGL_VENDOR, e.g. "Mesa Project"
  std::string egl_version;  // EGL_VERSION, e.g. "1.5"
  std::string device;       // device extensions (Device platform) or DRM fd (Gbm), else empty
  std::string gl_vendor;    // GL_VENDOR
  std::string gl_renderer;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string gl_version;   // GL_VERSION, e.g. "OpenGL ES 3.2 Mesa 22.3.6"
};

struct ContextOptions {
  int gles_major = 3;  // the renderer needs GLES 3.0; other values exist for tests
  int gles_minor = 0;
};

class EglContext {
 public:
  /// A headless context: the surfaceless platform, else the device platform.
  /// The error, when both fail, lists why each one failed.
  static std::unique_ptr<EglContext> headless(const ContextOptions& opts = {});

  /// A context on exactly this headless platform (Surfaceless or Device).
  static std::unique_ptr<EglContext> on_platform(EglPlatform p, const ContextOptions& opts = {});

  /// A context on the GBM platform of an open DRM device (card or render
  /// node). The fd stays owned by the caller and must outlive the context.
  static std::unique_ptr<EglContext> on_gbm(int drm_fd, const ContextOptions& opts = {});

  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Makes this context current on the calling thread (a no-op when it is).
  void make_current();

  const EglInfo& info() const { return info_; }

  /// The gbm_device (as void*, to keep gbm.h out of this header) on the Gbm
  /// platform, else nullptr. The KMS display creates its surfaces from it.
  void* gbm_device() const;
  /// The same, shared: a gbm_surface made on it (drivers::GbmScanout) holds
  /// this so that the device outlives the surface whatever the order of
  /// destruction (null off the Gbm platform).
  std::shared_ptr<void> shared_gbm_device() const;

  /// Makes a gbm_surface* (created on gbm_device(), GBM_FORMAT_XRGB8888) this
  /// context's window surface and makes it current: draws to framebuffer 0
  /// then go to its back buffer, and swap_buffers() hands that to GBM
  /// (gbm_surface_lock_front_buffer). The config was chosen, on the Gbm
  /// platform, for EGL_NATIVE_VISUAL_ID == GBM_FORMAT_XRGB8888. The surface
  /// owns its buffer objects; the gbm_surface must outlive it (detach first, or
  /// destroy this context first). GpuError off the Gbm platform, without such a
  /// config, or when EGL refuses the surface.
  void attach_window_surface(void* gbm_surface);
  /// Destroys the window surface (the context stays, current without it).
  void detach_window_surface();
  bool has_window_surface() const;
  /// eglSwapBuffers on the window surface; GpuError without one or on failure.
  void swap_buffers();

  struct Impl;

 private:
  explicit EglContext(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  EglInfo info_;
};

/// Throws GpuError naming `what` when a GL error is pending (drains them all).
void check_gl(const char* what);

}  // namespace lippmann::render::gpu

#include "render/gpu/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>
#include <gbm.h>

#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>

namespace lippmann::render::gpu {
namespace {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default: {
      std::ostringstream s;
      s << "EGL error 0x" << std::hex << e;
      return s.str();
    }
  }
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

template <class Fn>
Fn egl_proc(const char* name) {
  return reinterpret_cast<Fn>(eglGetProcAddress(name));
}

// EGL displays are process-wide: eglGetPlatformDisplay returns the same handle
// for the same platform and native display, and one eglTerminate ends it for
// every user. Contexts therefore share one reference-counted initialisation
// per display handle; this registry is the only global of render/ and exists
// because EGL's own display table is global.
class DisplayRef {
 public:
  explicit DisplayRef(EGLDisplay d) : display_(d) {}
  ~DisplayRef() { eglTerminate(display_); }
  DisplayRef(const DisplayRef&) = delete;
  DisplayRef& operator=(const DisplayRef&) = delete;
  EGLDisplay get() const { return display_; }
  EGLint major = 0, minor = 0;

 private:
  EGLDisplay display_;
};

std::shared_ptr<DisplayRef> acquire_display(EGLDisplay d, std::string& why) {
  static std::mutex mutex;
  static std::map<EGLDisplay, std::weak_ptr<DisplayRef>> live;
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto existing = live[d].lock()) return existing;
  auto ref = std::make_shared<DisplayRef>(d);
  if (!eglInitialize(d, &ref->major, &ref->minor)) {
    why = "eglInitialize failed (" + egl_error_name(eglGetError()) + ")";
    // Not initialised: nothing to terminate; the destructor's eglTerminate
    // on an uninitialised display is a harmless no-op.
    return nullptr;
  }
  live[d] = ref;
  return ref;
}

}  // namespace

struct EglContext::Impl {
  std::shared_ptr<DisplayRef> display;
  std::shared_ptr<::gbm_device> gbm;  // shared with the scanout's surface, which must not outlive it
  EGLConfig config = nullptr;
  EGLint native_visual = 0;  // the config's EGL_NATIVE_VISUAL_ID (a GBM format on the gbm platform)
  EGLContext context = EGL_NO_CONTEXT;
  EGLSurface surface = EGL_NO_SURFACE;  // 1x1 pbuffer only without EGL_KHR_surfaceless_context
  EGLSurface window = EGL_NO_SURFACE;   // attach_window_surface(): the scanout's gbm_surface
  EGLSurface draw_surface() const { return window != EGL_NO_SURFACE ? window : surface; }

  ~Impl() {
    if (!display) return;
    EGLDisplay d = display->get();
    if (eglGetCurrentContext() == context) eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    // The window surface owns the scanout's buffer objects: they (and the
    // framebuffers the scanout made for them) go here, before the gbm_device.
    if (window != EGL_NO_SURFACE) eglDestroySurface(d, window);
    if (surface != EGL_NO_SURFACE) eglDestroySurface(d, surface);
    if (context != EGL_NO_CONTEXT) eglDestroyContext(d, context);
  }
};

namespace {

const char* client_extensions_or_throw() {
  const char* ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!ext || !has_extension(ext, "EGL_EXT_platform_base"))
    throw GpuError(
        "EGL: no EGL implementation: libEGL found no vendor library with platform support "
        "(EGL_EXT_platform_base missing; install libegl-mesa0 and libgl1-mesa-dri)");
  return ext;
}

using GetPlatformDisplay = PFNEGLGETPLATFORMDISPLAYEXTPROC;

// Builds the context on an initialised display. Throws GpuError.
// `native_visual` (non-zero): prefer the config with that EGL_NATIVE_VISUAL_ID
// (the GBM format of a window surface), else take the first one.
std::unique_ptr<EglContext::Impl> make_context(std::shared_ptr<DisplayRef> display, EGLint surface_type,
                                               const ContextOptions& opts, const char* platform_name,
                                               EGLint native_visual = 0) {
  auto impl = std::make_unique<EglContext::Impl>();
  impl->display = std::move(display);
  EGLDisplay d = impl->display->get();
  const std::string where = std::string("EGL (") + platform_name + " platform): ";
  if (!eglBindAPI(EGL_OPENGL_ES_API))
    throw GpuError(where + "no OpenGL ES API (eglBindAPI failed: " + egl_error_name(eglGetError()) + ")");
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_ES3_BIT,
                                   EGL_SURFACE_TYPE,
                                   surface_type,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_NONE};
  EGLint count = 0;
  EGLConfig configs[64];
  if (!eglChooseConfig(d, config_attribs, configs, 64, &count) || count < 1)
    throw GpuError(where + "no GLES 3 context: no EGLConfig with EGL_OPENGL_ES3_BIT and 8-bit RGB");
  impl->config = configs[0];
  for (EGLint i = 0; native_visual && i < count; ++i) {
    EGLint visual = 0;
    if (eglGetConfigAttrib(d, configs[i], EGL_NATIVE_VISUAL_ID, &visual) && visual == native_visual) {
      impl->config = configs[i];
      break;
    }
  }
  eglGetConfigAttrib(d, impl->config, EGL_NATIVE_VISUAL_ID, &impl->native_visual);
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, opts.gles_major, EGL_CONTEXT_MINOR_VERSION,
                                    opts.gles_minor, EGL_NONE};
  impl->context = eglCreateContext(d, impl->config, EGL_NO_CONTEXT, context_attribs);
  if (impl->context == EGL_NO_CONTEXT)
    throw GpuError(where + "no GLES " + std::to_string(opts.gles_major) + "." + std::to_string(opts.gles_minor) +
                   " context (eglCreateContext failed: " + egl_error_name(eglGetError()) + ")");
  if (!has_extension(eglQueryString(d, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    // Drawing goes to framebuffer objects; a 1x1 pbuffer only makes the
    // context current where surfaceless contexts are not supported.
    const EGLint pb[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    if (surface_type & EGL_PBUFFER_BIT) impl->surface = eglCreatePbufferSurface(d, impl->config, pb);
    if (impl->surface == EGL_NO_SURFACE)
      throw GpuError(where + "neither EGL_KHR_surfaceless_context nor a pbuffer surface");
  }
  if (!eglMakeCurrent(d, impl->surface, impl->surface, impl->context))
    throw GpuError(where + "eglMakeCurrent failed (" + egl_error_name(eglGetError()) + ")");
  return impl;
}

std::unique_ptr<EglContext::Impl> try_surfaceless(const ContextOptions& opts, std::string& why) {
  const char* ext = client_extensions_or_throw();
  if (!has_extension(ext, "EGL_MESA_platform_surfaceless")) {
    why = "EGL_MESA_platform_surfaceless not supported";
    return nullptr;
  }
  auto get = egl_proc<GetPlatformDisplay>("eglGetPlatformDisplayEXT");
  EGLDisplay d = get ? get(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr) : EGL_NO_DISPLAY;
  if (d == EGL_NO_DISPLAY) {
    why = "eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA) gave no display";
    return nullptr;
  }
  auto ref = acquire_display(d, why);
  if (!ref) return nullptr;
  return make_context(std::move(ref), EGL_PBUFFER_BIT, opts, "surfaceless");
}

std::unique_ptr<EglContext::Impl> try_device(const ContextOptions& opts, std::string& why, std::string& device) {
  const char* ext = client_extensions_or_throw();
  if (!has_extension(ext, "EGL_EXT_platform_device") || !has_extension(ext, "EGL_EXT_device_enumeration")) {
    why = "EGL_EXT_platform_device or EGL_EXT_device_enumeration not supported";
    return nullptr;
  }
  auto query_devices = egl_proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  auto query_string = egl_proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  auto get = egl_proc<GetPlatformDisplay>("eglGetPlatformDisplayEXT");
  EGLint n = 0;
  EGLDeviceEXT devices[16];
  if (!query_devices || !get || !query_devices(16, devices, &n) || n == 0) {
    why = "eglQueryDevicesEXT found no EGL device";
    return nullptr;
  }
  std::string reasons;
  for (EGLint i = 0; i < n; ++i) {
    const char* dext = query_string ? query_string(devices[i], EGL_EXTENSIONS) : nullptr;
    EGLDisplay d = get(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    std::string w;
    auto ref = d == EGL_NO_DISPLAY ? nullptr : acquire_display(d, w);
    if (ref) {
      device = dext ? dext : "";
      return make_context(std::move(ref), EGL_PBUFFER_BIT, opts, "device");
    }
    reasons += " device " + std::to_string(i) + ": " + (w.empty() ? "no display" : w) + ";";
  }
  why = "no EGL device gave a usable display:" + reasons;
  return nullptr;
}

void fill_gl_info(EglInfo& info, EGLDisplay d) {
  info.egl_vendor = eglQueryString(d, EGL_VENDOR);
  info.egl_version = eglQueryString(d, EGL_VERSION);
  auto str = [](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(glGetString(e));
    return std::string(s ? s : "");
  };
  info.gl_vendor = str(GL_VENDOR);
  info.gl_renderer = str(GL_RENDERER);
  info.gl_version = str(GL_VERSION);
}

}  // namespace

EglContext::EglContext(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EglContext::~EglContext() = default;

std::unique_ptr<EglContext> EglContext::on_platform(EglPlatform p, const ContextOptions& opts) {
  std::string why, device;
  std::unique_ptr<Impl> impl;
  if (p == EglPlatform::Surfaceless)
    impl = try_surfaceless(opts, why);
  else if (p == EglPlatform::Device)
    impl = try_device(opts, why, device);
  else
    throw GpuError("EGL: the gbm platform needs a DRM device: use EglContext::on_gbm");
  if (!impl) throw GpuError(std::string("EGL: no usable display on the ") + to_string(p) + " platform: " + why);
  std::unique_ptr<EglContext> ctx(new EglContext(std::move(impl)));
  ctx->info_.platform = p;
  ctx->info_.device = device;
  fill_gl_info(ctx->info_, ctx->impl_->display->get());
  return ctx;
}

std::unique_ptr<EglContext> EglContext::headless(const ContextOptions& opts) {
  client_extensions_or_throw();  // no vendor library: no platform can help
  std::string errors;
  for (EglPlatform p : {EglPlatform::Surfaceless, EglPlatform::Device}) {
    try {
      return on_platform(p, opts);
    } catch (const GpuError& e) {
      // The other platform may still work; if not, both reasons are reported.
      errors += std::string(errors.empty() ? "" : "; ") + e.what();
    }
  }
  throw GpuError("no headless GPU context: " + errors);
}

std::unique_ptr<EglContext> EglContext::on_gbm(int drm_fd, const ContextOptions& opts) {
  const char* ext = client_extensions_or_throw();
  if (!has_extension(ext, "EGL_KHR_platform_gbm") && !has_extension(ext, "EGL_MESA_platform_gbm"))
    throw GpuError("EGL: no usable display on the gbm platform: EGL_KHR_platform_gbm not supported");
  std::shared_ptr<::gbm_device> gbm(gbm_create_device(drm_fd), [](::gbm_device* g) {
    if (g) gbm_device_destroy(g);
  });
  if (!gbm)
    throw GpuError("EGL: no usable display on the gbm platform: gbm_create_device(fd " + std::to_string(drm_fd) +
                   ") failed (not a DRM device?)");
  auto get = egl_proc<GetPlatformDisplay>("eglGetPlatformDisplayEXT");
  EGLDisplay d = get ? get(EGL_PLATFORM_GBM_KHR, gbm.get(), nullptr) : EGL_NO_DISPLAY;
  std::string why = "eglGetPlatformDisplayEXT(EGL_PLATFORM_GBM_KHR) gave no display";
  auto ref = d == EGL_NO_DISPLAY ? nullptr : acquire_display(d, why);
  if (!ref) throw GpuError("EGL: no usable display on the gbm platform: " + why);
  auto impl = make_context(std::move(ref), EGL_WINDOW_BIT, opts, "gbm", GBM_FORMAT_XRGB8888);
  impl->gbm = std::move(gbm);
  std::unique_ptr<EglContext> ctx(new EglContext(std::move(impl)));
  ctx->info_.platform = EglPlatform::Gbm;
  ctx->info_.device = "drm fd " + std::to_string(drm_fd);
  fill_gl_info(ctx->info_, ctx->impl_->display->get());
  return ctx;
}

void EglContext::make_current() {
  if (eglGetCurrentContext() == impl_->context) return;
  EGLSurface s = impl_->draw_surface();
  if (!eglMakeCurrent(impl_->display->get(), s, s, impl_->context))
    throw GpuError("EGL: eglMakeCurrent failed (" + egl_error_name(eglGetError()) + ")");
}

void* EglContext::gbm_device() const {
  return impl_->gbm.get();
}

std::shared_ptr<void> EglContext::shared_gbm_device() const {
  return impl_->gbm;
}

void EglContext::attach_window_surface(void* gbm_surface) {
  const std::string where = "EGL (gbm platform): ";
  if (info_.platform != EglPlatform::Gbm || !impl_->gbm)
    throw GpuError(std::string("EGL: a window surface needs the gbm platform, not ") + to_string(info_.platform));
  if (!gbm_surface) throw GpuError(where + "no gbm_surface to attach");
  if (impl_->window != EGL_NO_SURFACE) throw GpuError(where + "a window surface is attached already");
  if (impl_->native_visual != GBM_FORMAT_XRGB8888)
    throw GpuError(where + "no EGLConfig with EGL_NATIVE_VISUAL_ID XRGB8888 (the scanout format)");
  EGLDisplay d = impl_->display->get();
  impl_->window = eglCreateWindowSurface(d, impl_->config, reinterpret_cast<EGLNativeWindowType>(gbm_surface), nullptr);
  if (impl_->window == EGL_NO_SURFACE)
    throw GpuError(where + "eglCreateWindowSurface on the gbm_surface failed (" + egl_error_name(eglGetError()) + ")");
  if (!eglMakeCurrent(d, impl_->window, impl_->window, impl_->context)) {
    const EGLint e = eglGetError();
    eglDestroySurface(d, std::exchange(impl_->window, EGL_NO_SURFACE));
    throw GpuError(where + "eglMakeCurrent on the window surface failed (" + egl_error_name(e) + ")");
  }
}

void EglContext::detach_window_surface() {
  if (impl_->window == EGL_NO_SURFACE) return;
  EGLDisplay d = impl_->display->get();
  const bool current = eglGetCurrentContext() == impl_->context;
  if (current) eglMakeCurrent(d, impl_->surface, impl_->surface, impl_->context);
  eglDestroySurface(d, std::exchange(impl_->window, EGL_NO_SURFACE));
}

bool EglContext::has_window_surface() const {
  return impl_->window != EGL_NO_SURFACE;
}

void EglContext::swap_buffers() {
  if (impl_->window == EGL_NO_SURFACE) throw GpuError("EGL: swap_buffers without a window surface");
  make_current();
  if (!eglSwapBuffers(impl_->display->get(), impl_->window))
    throw GpuError("EGL: eglSwapBuffers failed (" + egl_error_name(eglGetError()) + ")");
}

void check_gl(const char* what) {
  GLenum e = glGetError();
  if (e == GL_NO_ERROR) return;
  std::ostringstream s;
  s << "GL error during " << what << ":";
  for (int guard = 0; e != GL_NO_ERROR && guard < 16; e = glGetError(), ++guard) s << " 0x" << std::hex << e;
  throw GpuError(s.str());
}

}  // namespace lippmann::render::gpu

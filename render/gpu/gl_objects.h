#pragma once
// Owning handles for GL object names (textures, framebuffers, renderbuffers,
// vertex arrays, shaders, programs). Each deletes its name on destruction;
// the context that created it must be current then (GpuRenderer makes sure).

#include <GLES3/gl3.h>

#include <utility>

namespace lippmann::render::gpu {

template <void (*Delete)(GLuint)>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint name) : name_(name) {}
  ~GlName() { reset(); }
  GlName(GlName&& o) noexcept : name_(std::exchange(o.name_, 0)) {}
  GlName& operator=(GlName&& o) noexcept {
    if (this != &o) {
      reset();
      name_ = std::exchange(o.name_, 0);
    }
    return *this;
  }
  GlName(const GlName&) = delete;
  GlName& operator=(const GlName&) = delete;

  GLuint get() const { return name_; }
  explicit operator bool() const { return name_ != 0; }
  void reset() {
    if (name_) Delete(name_);
    name_ = 0;
  }

 private:
  GLuint name_ = 0;
};

namespace detail {
inline void delete_texture(GLuint n) { glDeleteTextures(1, &n); }
inline void delete_framebuffer(GLuint n) { glDeleteFramebuffers(1, &n); }
inline void delete_renderbuffer(GLuint n) { glDeleteRenderbuffers(1, &n); }
inline void delete_vertex_array(GLuint n) { glDeleteVertexArrays(1, &n); }
inline void delete_shader(GLuint n) { glDeleteShader(n); }
inline void delete_program(GLuint n) { glDeleteProgram(n); }
}  // namespace detail

using GlTexture = GlName<detail::delete_texture>;
using GlFramebuffer = GlName<detail::delete_framebuffer>;
using GlRenderbuffer = GlName<detail::delete_renderbuffer>;
using GlVertexArray = GlName<detail::delete_vertex_array>;
using GlShader = GlName<detail::delete_shader>;
using GlProgram = GlName<detail::delete_program>;

inline GlTexture make_texture() {
  GLuint n = 0;
  glGenTextures(1, &n);
  return GlTexture(n);
}
inline GlFramebuffer make_framebuffer() {
  GLuint n = 0;
  glGenFramebuffers(1, &n);
  return GlFramebuffer(n);
}
inline GlRenderbuffer make_renderbuffer() {
  GLuint n = 0;
  glGenRenderbuffers(1, &n);
  return GlRenderbuffer(n);
}
inline GlVertexArray make_vertex_array() {
  GLuint n = 0;
  glGenVertexArrays(1, &n);
  return GlVertexArray(n);
}

}  // namespace lippmann::render::gpu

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
inline void delete_texture(GLuint n) {
  glDeleteTextures(1, &n);
}
inline void delete_framebuffer(GLuint n) {
  glDeleteFramebuffers(1, &n);
}
inline void delete_renderbuffer(GLuint n) {
  glDeleteRenderbuffers(1, &n);
}
inline void delete_vertex_array(GLuint n) {
  glDeleteVertexArrays(1, &n);
}
inline void delete_shader(GLuint n) {
  glDeleteShader(n);
}
inline void delete_program(GLuint n) {
  glDeleteProgram(n);
}
}  // namespace detail

using GlTexture = GlName<detail::delete_texture>;
using GlFramebuffer = GlName<detail::delete_framebuffer>;
using GlRenderbuffer = GlName<detail::delete_renderbuffer>;
using GlVertexArray = GlName<detail::delete_vertex_array>;
using GlShader = GlName<detail::delete_shader>;
using GlProgram = GlName<detail::delete_program>;

/// A new name from a glGen* function, owned.
template <class Handle>
Handle generate(void (*gen)(GLsizei, GLuint*)) {
  GLuint n = 0;
  gen(1, &n);
  return Handle(n);
}
inline GlTexture make_texture() {
  return generate<GlTexture>(glGenTextures);
}
inline GlFramebuffer make_framebuffer() {
  return generate<GlFramebuffer>(glGenFramebuffers);
}
inline GlRenderbuffer make_renderbuffer() {
  return generate<GlRenderbuffer>(glGenRenderbuffers);
}
inline GlVertexArray make_vertex_array() {
  return generate<GlVertexArray>(glGenVertexArrays);
}

}  // namespace lippmann::render::gpu

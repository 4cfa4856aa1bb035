#include "render/gpu/gpu_renderer.h"

#include <GLES3/gl3.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace lippmann::render::gpu {
namespace {

// Texture units of the samplers (a rotated grid's sub-sample offsets use the
// column and row units).
constexpr GLint kUnitCols = 0, kUnitRows = 1, kUnitLayers = 2, kUnitLens = 3;

GLint get_int(GLenum e) {
  GLint v = 0;
  glGetIntegerv(e, &v);
  return v;
}

using GetIv = void (*)(GLuint, GLenum, GLint*);
using GetLog = void (*)(GLuint, GLsizei, GLsizei*, GLchar*);

bool status(GLuint object, GLenum what, GetIv get) {
  GLint ok = 0;
  get(object, what, &ok);
  return ok != 0;
}

std::string info_log(GLuint object, GetIv get, GetLog get_log) {
  GLint len = 0;
  get(object, GL_INFO_LOG_LENGTH, &len);
  std::string log(std::size_t(std::max(len, 1)), '\0');
  get_log(object, len, nullptr, log.data());
  return log;
}

GlShader compile(GLenum type, const std::string& src) {
  GlShader sh(glCreateShader(type));
  const char* text = src.c_str();
  glShaderSource(sh.get(), 1, &text, nullptr);
  glCompileShader(sh.get());
  if (!status(sh.get(), GL_COMPILE_STATUS, glGetShaderiv))
    throw GpuError(std::string("GLSL: the ") + (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                   " shader does not compile: " + info_log(sh.get(), glGetShaderiv, glGetShaderInfoLog));
  return sh;
}

GlProgram link(const ShaderSource& s) {
  const GlShader vs = compile(GL_VERTEX_SHADER, s.vertex);
  const GlShader fs = compile(GL_FRAGMENT_SHADER, s.fragment);
  GlProgram p(glCreateProgram());
  glAttachShader(p.get(), vs.get());
  glAttachShader(p.get(), fs.get());
  glLinkProgram(p.get());
  if (!status(p.get(), GL_LINK_STATUS, glGetProgramiv))
    throw GpuError("GLSL: the program does not link: " + info_log(p.get(), glGetProgramiv, glGetProgramInfoLog));
  return p;
}

void set_nearest(GLenum target) {
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

// One axis of the ray table as a (pixels x N) RGBA32F texture.
GlTexture upload_axis(const RayAxis& a, int pixels, int n) {
  std::vector<float> data(std::size_t(pixels) * std::size_t(n) * 4, 0.0f);
  for (int p = 0; p < pixels; ++p) {
    for (int s = 0; s < n; ++s) {
      const std::size_t k = std::size_t(p) * std::size_t(n) + std::size_t(s);
      float* t = &data[(std::size_t(s) * std::size_t(pixels) + std::size_t(p)) * 4];
      t[0] = float(a.lens_mm[k]);
      t[1] = float(a.slope[k]);
      t[2] = a.valid(int(k)) ? 1.0f : 0.0f;
    }
  }
  GlTexture tex = make_texture();
  glBindTexture(GL_TEXTURE_2D, tex.get());
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, pixels, n);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, pixels, n, GL_RGBA, GL_FLOAT, data.data());
  set_nearest(GL_TEXTURE_2D);
  return tex;
}

// A (width x height) float texture of `channels` (1: R32F, 4: RGBA32F), rows
// bottom-up as given.
GlTexture upload_float_texture(const std::vector<float>& data, int width, int height, int channels) {
  GlTexture tex = make_texture();
  glBindTexture(GL_TEXTURE_2D, tex.get());
  glTexStorage2D(GL_TEXTURE_2D, 1, channels == 1 ? GL_R32F : GL_RGBA32F, width, height);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width, height, channels == 1 ? GL_RED : GL_RGBA, GL_FLOAT, data.data());
  set_nearest(GL_TEXTURE_2D);
  return tex;
}

// A rotated grid's sub-sample offsets along one axis, (pixel centre - sub-sample) / g,
// as a (pixels x N) R32F texture; `sample` holds pixels * N positions, and
// `center(p)` is pixel p's centre (sub-sample positions and centres in double).
template <class Center>
GlTexture upload_sub_offsets(const std::vector<double>& sample, int pixels, int n, double gap_mm, Center center) {
  std::vector<float> data(std::size_t(pixels) * std::size_t(n), 0.0f);
  for (int p = 0; p < pixels; ++p) {
    const double c = center(p);
    for (int s = 0; s < n; ++s)
      data[std::size_t(s) * std::size_t(pixels) + std::size_t(p)] =
          float((c - sample[std::size_t(p) * std::size_t(n) + std::size_t(s)]) / gap_mm);
  }
  return upload_float_texture(data, pixels, n, 1);
}

void check_layer_fits(const Layer& l, int max_size) {
  if (l.image->width > max_size || l.image->height > max_size)
    throw GpuError("GPU: layer '" + l.name + "' image " + std::to_string(l.image->width) + " x " +
                   std::to_string(l.image->height) + " exceeds GL_MAX_TEXTURE_SIZE " + std::to_string(max_size));
}

}  // namespace

GpuRenderer::GpuRenderer(EglContext& context, const Scene& scene, const Effects& effects)
    : context_(context), display_(scene.display), effects_(effects), layers_(scene.layers) {
  check_renderable(scene, effects);
  if (layers_.empty()) throw std::invalid_argument("invalid scene: it has no layers");
  context_.make_current();

  geometry_ = make_ray_geometry(display_, effects_.supersample, effects_.viewer_distance);
  spec_ = {int(layers_.size()), effects.occlusion, effects.alpha, effects.supersample, geometry_.rotated != nullptr};
  // Every layer takes three uniform vectors (rect, depth, texture).
  const int vectors_needed = 3 * spec_.layers + 4;
  if (vectors_needed > get_int(GL_MAX_FRAGMENT_UNIFORM_VECTORS))
    throw GpuError("GPU: " + std::to_string(spec_.layers) +
                   " layers need more fragment uniforms than GL_MAX_FRAGMENT_UNIFORM_VECTORS = " +
                   std::to_string(get_int(GL_MAX_FRAGMENT_UNIFORM_VECTORS)));
  if (spec_.layers > get_int(GL_MAX_ARRAY_TEXTURE_LAYERS))
    throw GpuError("GPU: " + std::to_string(spec_.layers) + " layers exceed GL_MAX_ARRAY_TEXTURE_LAYERS");
  compile_program();
  vao_ = make_vertex_array();

  upload_ray_tables();
  allocate_layer_array();
  make_target();
  check_gl("GpuRenderer setup");
}

GpuRenderer::~GpuRenderer() {
  // GL names are deleted by their handles, in the context that made them.
  try {
    context_.make_current();
  } catch (const GpuError&) {
    // The context is gone: the driver has freed its objects with it.
  }
}

void GpuRenderer::compile_program() {
  source_ = generate_shaders(spec_);
  program_ = link(source_);
  ++program_compiles_;
  loc_panel_h_ = glGetUniformLocation(program_.get(), names::kPanelH);
  loc_rect_ = glGetUniformLocation(program_.get(), names::kRect);
  loc_depth_ = glGetUniformLocation(program_.get(), names::kDepth);
  loc_texture_ = glGetUniformLocation(program_.get(), names::kTexture);
  glUseProgram(program_.get());
  if (spec_.rotated) {
    glUniform1i(glGetUniformLocation(program_.get(), names::kLens), kUnitLens);
    if (spec_.supersample > 1) {
      glUniform1i(glGetUniformLocation(program_.get(), names::kSubCols), kUnitCols);
      glUniform1i(glGetUniformLocation(program_.get(), names::kSubRows), kUnitRows);
    }
  } else {
    glUniform1i(glGetUniformLocation(program_.get(), names::kCols), kUnitCols);
    glUniform1i(glGetUniformLocation(program_.get(), names::kRows), kUnitRows);
  }
  glUniform1i(glGetUniformLocation(program_.get(), names::kLayers), kUnitLayers);
  uniforms_dirty_ = true;  // a new program has none of the layer uniforms
}

void GpuRenderer::upload_ray_tables() {
  const int max_size = get_int(GL_MAX_TEXTURE_SIZE);
  const int n = geometry_.supersample;
  if (geometry_.width > max_size || geometry_.height > max_size || n > max_size)
    throw GpuError("GPU: panel " + std::to_string(geometry_.width) + " x " + std::to_string(geometry_.height) +
                   " exceeds GL_MAX_TEXTURE_SIZE " + std::to_string(max_size));
  if (geometry_.rotated) {
    upload_rotated_tables();
    return;
  }
  lens_.reset();
  cols_ = upload_axis(geometry_.cols, geometry_.width, n);
  rows_ = upload_axis(geometry_.rows, geometry_.height, n);
}

// The rotated grid's per-pixel lens texture (W x H RGBA32F, texel row = panel
// row): lens centre x, y in mm and (lens centre - pixel centre) / g, all from
// the CPU's double-precision tables; and for N > 1 the sub-sample offsets.
// Splitting the slope into a per-pixel and a per-sub-sample part keeps both
// small numbers: the float sum carries no cancellation of panel-sized positions.
void GpuRenderer::upload_rotated_tables() {
  const RotatedGeometry& r = *geometry_.rotated;
  const int w = geometry_.width, h = geometry_.height, n = geometry_.supersample;
  auto center_x = [&](int col) { return pixel_center_x_mm(display_, col); };
  auto center_y = [&](int row) { return pixel_center_y_mm(display_, row); };
  std::vector<float> lens(std::size_t(w) * std::size_t(h) * 4, 0.0f);
  for (int row = 0; row < h; ++row) {
    const double y = center_y(row);
    for (int col = 0; col < w; ++col) {
      const std::size_t k = std::size_t(row) * std::size_t(w) + std::size_t(col);
      float* t = &lens[k * 4];
      const int l = r.lens[k];
      if (l < 0) {
        t[0] = names::kOutsideArray;
        continue;
      }
      const PointMm c = r.centers[std::size_t(l)];
      t[0] = float(c.x);
      t[1] = float(c.y);
      t[2] = float((c.x - center_x(col)) / r.gap_mm);
      t[3] = float((c.y - y) / r.gap_mm);
    }
  }
  lens_ = upload_float_texture(lens, w, h, 4);
  if (n > 1) {
    cols_ = upload_sub_offsets(r.sample_x, w, n, r.gap_mm, center_x);
    rows_ = upload_sub_offsets(r.sample_y, h, n, r.gap_mm, center_y);
  } else {
    cols_.reset();
    rows_.reset();
  }
}

void GpuRenderer::allocate_layer_array() {
  const int max_size = get_int(GL_MAX_TEXTURE_SIZE);
  array_w_ = array_h_ = 1;
  for (const Layer& l : layers_) {
    check_layer_fits(l, max_size);
    array_w_ = std::max(array_w_, l.image->width);
    array_h_ = std::max(array_h_, l.image->height);
  }
  layer_array_ = make_texture();
  glBindTexture(GL_TEXTURE_2D_ARRAY, layer_array_.get());
  glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_RGBA8, array_w_, array_h_, GLsizei(layers_.size()));
  set_nearest(GL_TEXTURE_2D_ARRAY);
  for (int i = 0; i < layer_count(); ++i) upload_layer(i);
}

void GpuRenderer::upload_layer(int index) {
  const ImageRGBA8& im = *layers_[std::size_t(index)].image;
  glBindTexture(GL_TEXTURE_2D_ARRAY, layer_array_.get());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, index, im.width, im.height, 1, GL_RGBA, GL_UNSIGNED_BYTE,
                  im.pixels.data());
  ++layer_uploads_;
}

void GpuRenderer::make_target() {
  const int w = display_.panel_w_px, h = display_.panel_h_px;
  const int max_rb = get_int(GL_MAX_RENDERBUFFER_SIZE);
  if (w > max_rb || h > max_rb)
    throw GpuError("GPU: panel " + std::to_string(w) + " x " + std::to_string(h) +
                   " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(max_rb));
  color_ = make_renderbuffer();
  glBindRenderbuffer(GL_RENDERBUFFER, color_.get());
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  fbo_ = make_framebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_.get());
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_.get());
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw GpuError("GPU: the RGBA8 offscreen framebuffer is incomplete (status " + std::to_string(status) + ")");
  frame_ = ImageRGBA8(w, h);
  uniforms_dirty_ = true;
}

void GpuRenderer::upload_uniforms() {
  // Draw order: front to back, as the CPU draws (render/renderer.h).
  const std::vector<int> order = front_to_back(layers_.size(), [&](int i) { return layers_[std::size_t(i)].depth_mm; });
  std::vector<float> rect, depth;
  std::vector<int> texture;
  for (int i : order) {
    const Layer& l = layers_[std::size_t(i)];
    rect.push_back(float(l.center_x_mm - 0.5 * l.width_mm));
    rect.push_back(float(l.center_y_mm + 0.5 * l.height_mm));
    rect.push_back(float(l.image->width / l.width_mm));
    rect.push_back(float(l.image->height / l.height_mm));
    depth.push_back(float(l.depth_mm));
    texture.insert(texture.end(), {i, l.image->width, l.image->height});
  }
  const auto n = GLsizei(order.size());
  glUniform1i(loc_panel_h_, display_.panel_h_px);
  glUniform4fv(loc_rect_, n, rect.data());
  glUniform1fv(loc_depth_, n, depth.data());
  glUniform3iv(loc_texture_, n, texture.data());
  uniforms_dirty_ = false;
}

void GpuRenderer::draw(unsigned framebuffer) {
  context_.make_current();
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, display_.panel_w_px, display_.panel_h_px);
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glUseProgram(program_.get());
  if (uniforms_dirty_) upload_uniforms();
  glActiveTexture(GL_TEXTURE0 + kUnitCols);
  glBindTexture(GL_TEXTURE_2D, cols_.get());
  glActiveTexture(GL_TEXTURE0 + kUnitRows);
  glBindTexture(GL_TEXTURE_2D, rows_.get());
  glActiveTexture(GL_TEXTURE0 + kUnitLayers);
  glBindTexture(GL_TEXTURE_2D_ARRAY, layer_array_.get());
  if (spec_.rotated) {
    glActiveTexture(GL_TEXTURE0 + kUnitLens);
    glBindTexture(GL_TEXTURE_2D, lens_.get());
  }
  glBindVertexArray(vao_.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void GpuRenderer::render() {
  draw(fbo_.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, frame_.width, frame_.height, GL_RGBA, GL_UNSIGNED_BYTE, frame_.pixels.data());
  check_gl("draw and glReadPixels");
  // GL's rows run bottom-up; the panel's row 0 is the top one.
  const std::size_t stride = std::size_t(frame_.width) * 4;
  for (int a = 0, b = frame_.height - 1; a < b; ++a, --b)
    std::swap_ranges(frame_.row(a), frame_.row(a) + stride, frame_.row(b));
}

MoveResult GpuRenderer::move_layer(int index, double cx, double cy, double z) {
  MoveResult r;
  r.error = move_error(index, layer_count(), cx, cy, z);
  if (!r.error.empty()) return r;
  Layer& l = layers_[std::size_t(index)];
  l.center_x_mm = cx;
  l.center_y_mm = cy;
  l.depth_mm = z;
  uniforms_dirty_ = true;
  r.ok = true;
  r.pixels_recomputed = static_cast<long long>(frame_.width) * frame_.height;  // one full draw
  return r;
}

void GpuRenderer::set_layer_image(int index, std::shared_ptr<const ImageRGBA8> image) {
  if (index < 0 || index >= layer_count()) throw std::invalid_argument("no layer with index " + std::to_string(index));
  if (!image || image->empty() || image->pixels.size() != std::size_t(image->width) * std::size_t(image->height) * 4)
    throw std::invalid_argument("layer image must be a non-empty RGBA8 image");
  context_.make_current();
  layers_[std::size_t(index)].image = std::move(image);
  const ImageRGBA8& im = *layers_[std::size_t(index)].image;
  if (im.width > array_w_ || im.height > array_h_)
    allocate_layer_array();
  else
    upload_layer(index);
  uniforms_dirty_ = true;
  check_gl("layer upload");
}

void GpuRenderer::set_display(const DisplayParams& display) {
  const auto issues = validate(display);
  if (!issues.empty()) throw std::invalid_argument("invalid display: " + to_string(issues.front()));
  context_.make_current();
  display_ = display;
  geometry_ = make_ray_geometry(display_, effects_.supersample, effects_.viewer_distance);
  ShaderSpec spec = spec_;
  spec.rotated = geometry_.rotated != nullptr;
  if (spec != spec_) {  // rotated <-> not: the other shader variant
    spec_ = spec;
    compile_program();
  }
  upload_ray_tables();
  make_target();
  check_gl("display change");
}

ShaderOpCount GpuRenderer::op_count() const {
  return count_ops(source_.fragment, spec_.layers, spec_.supersample);
}

}  // namespace lippmann::render::gpu

#pragma once
// GLSL ES 3.00 source of the elemental-image shader, generated from what the
// scene needs: the number of layers, occlusion, alpha and the supersampling
// factor are compiled in; an effect that is off leaves no code behind. The
// per-pixel geometry (lens, ray) comes from the CPU's ray tables, uploaded as
// textures, so that lens assignment matches the CPU renderer exactly: the
// separable column/row tables, or for a rotated lens grid (`rotated`) the
// per-pixel lens table and the per-sub-sample offsets (docs/gpu.md).

#include <string>

namespace lippmann::render::gpu {

struct ShaderSpec {
  int layers = 1;  // >= 1
  bool occlusion = false;
  bool alpha = false;
  int supersample = 1;  // N: N x N rays per pixel, 1..16
  /// The lens grid is rotated (RayGeometry::rotated): the ray comes from the
  /// per-pixel lens texture instead of the separable column/row tables.
  bool rotated = false;

  bool operator==(const ShaderSpec&) const = default;
};

struct ShaderSource {
  std::string vertex;
  std::string fragment;
};

/// Uniform and sampler names shared by the generator and the renderer.
namespace names {
inline constexpr const char* kCols = "u_cols";
inline constexpr const char* kRows = "u_rows";
inline constexpr const char* kLayers = "u_layers";
inline constexpr const char* kPanelH = "u_panel_h";
inline constexpr const char* kRect = "u_rect";
inline constexpr const char* kDepth = "u_depth";
inline constexpr const char* kTexture = "u_texture";
// Rotated grid only: per pixel lens centre and (lens - pixel centre) / g; per
// sub-sample column / row (pixel centre - sub-sample) / g (N > 1 only).
inline constexpr const char* kLens = "u_lens";
inline constexpr const char* kSubCols = "u_sub_cols";
inline constexpr const char* kSubRows = "u_sub_rows";
/// The lens texture's x for a pixel outside the lens array (no lens centre is
/// anywhere near; the shader tests > 1e29).
inline constexpr float kOutsideArray = 1.0e30f;
}  // namespace names

ShaderSource generate_shaders(const ShaderSpec& spec);

/// Operations in one section of the generated fragment shader, counted from
/// its text: GLSL operators and built-in calls (a vec4 add counts as one
/// operation, as it does on a vector GPU), and texture fetches separately.
struct OpCount {
  int alu = 0;
  int fetches = 0;
  OpCount& operator+=(const OpCount& o) {
    alu += o.alu;
    fetches += o.fetches;
    return *this;
  }
};

/// The fragment shader's cost, split the way it scales: once per pixel, once
/// per sub-ray row (N per pixel), once per sub-ray (N x N per pixel), once per
/// layer on each sub-ray.
struct ShaderOpCount {
  OpCount per_pixel, per_row, per_ray, per_layer;
  int layers = 1;
  int supersample = 1;
  /// A pixel inside the lens array whose rays hit every layer (no early exit).
  OpCount worst_pixel() const;
};

/// Counts the sections the generator marks with `// [ops:NAME]` ... `// [ops:end]`
/// (`pixel`, `row`, `ray`, `layer`, and `texel` for the texel helper, whose count is
/// added at each call).
ShaderOpCount count_ops(const std::string& fragment, int layers, int supersample);

}  // namespace lippmann::render::gpu

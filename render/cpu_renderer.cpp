#include "render/cpu_renderer.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace lippmann::render {
namespace {

constexpr int kRowsPerTask = 8;

inline RGBAf lerp(const RGBAf& a, const RGBAf& b, float w) {
  return {a.r + (b.r - a.r) * w, a.g + (b.g - a.g) * w, a.b + (b.b - a.b) * w,
          a.a + (b.a - a.a) * w};
}

inline std::uint8_t to_byte(float v) {
  const float s = v * 255.0f + 0.5f;
  return std::uint8_t(s <= 0.0f ? 0.0f : (s >= 255.0f ? 255.0f : s));
}

}  // namespace

CpuRenderer::CpuRenderer(const Scene& scene, const Effects& effects, ParallelFor parallel)
    : effects_(effects), parallel_(std::move(parallel)) {
  const auto issues = validate(scene);
  if (!issues.empty())
    throw std::invalid_argument("invalid scene: " + issues.front().key + " = " +
                                issues.front().value + ": " + issues.front().message);
  if (effects.supersample < 1 || effects.supersample > 16)
    throw std::invalid_argument("supersample must be between 1 and 16");
  geometry_ = make_ray_geometry(scene.display, effects.supersample, effects.viewer_distance);
  for (const Layer& l : scene.layers) {
    LayerState st;
    st.layer = l;
    st.texture.width = l.image->width;
    st.texture.height = l.image->height;
    st.texture.texels.resize(l.image->pixels.size() / 4);
    const std::uint8_t* p = l.image->pixels.data();
    for (std::size_t i = 0; i < st.texture.texels.size(); ++i, p += 4) {
      // Without the alpha effect every layer is opaque over its rectangle.
      const float a = effects.alpha ? float(p[3]) / 255.0f : 1.0f;
      st.texture.texels[i] = {float(p[0]) / 255.0f * a, float(p[1]) / 255.0f * a,
                              float(p[2]) / 255.0f * a, a};
    }
    st.sampling = sample_layer(geometry_, st.layer);
    max_texture_width_ = std::max(max_texture_width_, st.texture.width);
    layers_.push_back(std::move(st));
  }
  sort_layers();
  frame_ = ImageRGBA8(scene.display.panel_w_px, scene.display.panel_h_px);
}

void CpuRenderer::sort_layers() {
  order_.resize(layers_.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) {
    return layers_[a].layer.depth_mm > layers_[b].layer.depth_mm;
  });
}

void CpuRenderer::render() { render_rect({0, frame_.width, 0, frame_.height}); }

MoveResult CpuRenderer::move_layer(int index, double cx, double cy, double z) {
  MoveResult r;
  if (index < 0 || index >= int(layers_.size())) {
    r.error = "no layer with index " + std::to_string(index);
    return r;
  }
  auto bad = [](double v) { return !std::isfinite(v) || std::abs(v) > kMaxLayerDepthMm; };
  if (bad(cx) || bad(cy) || bad(z)) {
    r.error = "position must be finite with every coordinate within 10000 mm";
    return r;
  }
  LayerState& st = layers_[index];
  const PixelRect before = footprint(st.sampling, geometry_.supersample);
  const bool reorder = z != st.layer.depth_mm;
  st.layer.center_x_mm = cx;
  st.layer.center_y_mm = cy;
  st.layer.depth_mm = z;
  st.sampling = sample_layer(geometry_, st.layer);
  if (reorder) sort_layers();
  const PixelRect after = footprint(st.sampling, geometry_.supersample);
  // Pixels outside both rectangles never met the layer: their rays are unchanged.
  for (const PixelRect& rect : {before, after}) {
    if (rect.empty()) continue;
    render_rect(rect);
    r.pixels_recomputed += static_cast<long long>(rect.c1 - rect.c0) * (rect.r1 - rect.r0);
  }
  r.ok = true;
  return r;
}

void CpuRenderer::render_rect(const PixelRect& rect) {
  if (rect.empty()) return;
  const int tasks = (rect.r1 - rect.r0 + kRowsPerTask - 1) / kRowsPerTask;
  run_parallel(parallel_, tasks, [&](int t0, int t1) {
    // Scratch per task: one vertically filtered texture line, one line of
    // sub-ray accumulators, one line of pixel sums.
    std::vector<RGBAf> line(std::size_t(std::max(1, max_texture_width_)));
    std::vector<RGBAf> acc, pix;
    const int r0 = rect.r0 + t0 * kRowsPerTask;
    const int r1 = std::min(rect.r1, rect.r0 + t1 * kRowsPerTask);
    if (effects_.occlusion)
      render_rows<true>(r0, r1, rect.c0, rect.c1, line, acc, pix);
    else
      render_rows<false>(r0, r1, rect.c0, rect.c1, line, acc, pix);
  });
}

template <bool Occlusion>
void CpuRenderer::render_rows(int r0, int r1, int c0, int c1, std::vector<RGBAf>& line,
                              std::vector<RGBAf>& acc, std::vector<RGBAf>& pix) {
  const int n = geometry_.supersample;
  const int v0 = c0 * n, v1 = c1 * n;  // sub-ray columns of this rectangle
  acc.assign(std::size_t(v1 - v0), RGBAf{});
  pix.assign(std::size_t(c1 - c0), RGBAf{});
  RGBAf* A = acc.data() - v0;  // indexed by sub-ray column
  const float scale = 1.0f / float(n * n);

  for (int row = r0; row < r1; ++row) {
    if (n > 1) std::fill(pix.begin(), pix.end(), RGBAf{});
    for (int sy = 0; sy < n; ++sy) {
      const int vr = row * n + sy;
      std::fill(acc.begin(), acc.end(), RGBAf{});
      for (int li : order_) {
        const LayerState& L = layers_[li];
        const AxisSampling& rs = L.sampling.rows;
        if (!rs.inside[vr]) continue;
        const AxisSampling& cs = L.sampling.cols;
        // Vertical half of the bilinear filter, once per texel of this line.
        const RGBAf* ta = L.texture.texels.data() + std::size_t(rs.t0[vr]) * L.texture.width;
        const RGBAf* tb = L.texture.texels.data() + std::size_t(rs.t1[vr]) * L.texture.width;
        const float wv = rs.weight[vr];
        RGBAf* I = line.data();
        for (int t = cs.texel_min; t <= cs.texel_max; ++t) I[t] = lerp(ta[t], tb[t], wv);
        // Horizontal half, per sub-ray column, composited front to back.
        const int* t0 = cs.t0.data();
        const int* t1 = cs.t1.data();
        const float* wu = cs.weight.data();
        for (const auto& [rb, re] : cs.runs) {
          const int b = std::max(rb, v0), e = std::min(re, v1);
          for (int k = b; k < e; ++k) {
            RGBAf& a = A[k];
            if constexpr (Occlusion) {
              if (a.a >= 1.0f) continue;  // an opaque nearer layer hides this one
              const RGBAf c = lerp(I[t0[k]], I[t1[k]], wu[k]);
              const float tr = 1.0f - a.a;  // transmittance of the nearer layers
              a.r += tr * c.r;
              a.g += tr * c.g;
              a.b += tr * c.b;
              a.a += tr * c.a;
            } else {
              const RGBAf c = lerp(I[t0[k]], I[t1[k]], wu[k]);
              a.r += c.r;
              a.g += c.g;
              a.b += c.b;
              a.a += c.a;
            }
          }
        }
      }
      if (n > 1) {
        for (int c = c0; c < c1; ++c) {
          RGBAf& p = pix[c - c0];
          for (int sx = 0; sx < n; ++sx) {
            const RGBAf& a = A[c * n + sx];
            p.r += a.r;
            p.g += a.g;
            p.b += a.b;
          }
        }
      }
    }
    const RGBAf* src = n > 1 ? pix.data() : acc.data();
    const float s = n > 1 ? scale : 1.0f;
    std::uint8_t* out = frame_.at(c0, row);
    for (int c = 0; c < c1 - c0; ++c, out += 4) {
      out[0] = to_byte(src[c].r * s);
      out[1] = to_byte(src[c].g * s);
      out[2] = to_byte(src[c].b * s);
      out[3] = 255;
    }
  }
}

}  // namespace lippmann::render

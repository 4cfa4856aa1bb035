#include "render/cpu_renderer.h"

#include <algorithm>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON) && defined(__aarch64__)
#include <arm_neon.h>
#endif
#include <cmath>
#include <numeric>

#include "render/store_row.h"

namespace lippmann::render {

namespace detail {

#if defined(__SSE2__)
const char* const kStoreRowPath = "sse2";
#elif defined(__ARM_NEON) && defined(__aarch64__)
const char* const kStoreRowPath = "neon";
#else
const char* const kStoreRowPath = "portable";
#endif

// A row of premultiplied colours to RGBA bytes: v * 255 + 0.5 truncated (=
// rounded; colours are never negative), clamped at 255, alpha forced opaque.
// The product and the sum are rounded apart in every path (the project builds
// with -ffp-contract=off: no fused multiply-add on aarch64 either), so that
// the paths agree to the bit.
void store_row_portable(const RGBAf* src, int pixels, float scale, std::uint8_t* out) {
  const float k = 255.0f * scale;
  for (int c = 0; c < pixels; ++c)
    for (int ch = 0; ch < 4; ++ch) {
      const float v = ch == 3 ? 255.0f : std::min(src[c][ch] * k + 0.5f, 255.0f);
      out[4 * c + ch] = std::uint8_t(int(v));
    }
}

void store_row(const RGBAf* src, int pixels, float scale, std::uint8_t* out) {
  const float k = 255.0f * scale;
  int c = 0;
#if defined(__SSE2__)
  // 4 pixels at a time; the saturating packs clamp to [0, 255] for free.
  const __m128i opaque = _mm_set1_epi32(int(0xff000000u));
  for (; c + 4 <= pixels; c += 4) {
    const __m128i p0 = _mm_cvttps_epi32(_mm_load_ps(reinterpret_cast<const float*>(src + c)) * k + 0.5f);
    const __m128i p1 = _mm_cvttps_epi32(_mm_load_ps(reinterpret_cast<const float*>(src + c + 1)) * k + 0.5f);
    const __m128i p2 = _mm_cvttps_epi32(_mm_load_ps(reinterpret_cast<const float*>(src + c + 2)) * k + 0.5f);
    const __m128i p3 = _mm_cvttps_epi32(_mm_load_ps(reinterpret_cast<const float*>(src + c + 3)) * k + 0.5f);
    const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(p0, p1), _mm_packs_epi32(p2, p3));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 4 * std::ptrdiff_t(c)), _mm_or_si128(bytes, opaque));
  }
#elif defined(__ARM_NEON) && defined(__aarch64__)
  // 4 pixels at a time: the unsigned convert truncates (like int(v)) and
  // saturates, the saturating narrows clamp to [0, 255] (like the min with
  // 255), the alpha bytes are or-ed to 255.
  const float32x4_t kk = vdupq_n_f32(k), half = vdupq_n_f32(0.5f);
  const uint8x16_t opaque = vreinterpretq_u8_u32(vdupq_n_u32(0xff000000u));
  for (; c + 4 <= pixels; c += 4) {
    const float* f = reinterpret_cast<const float*>(src + c);
    const uint32x4_t p0 = vcvtq_u32_f32(vaddq_f32(vmulq_f32(vld1q_f32(f), kk), half));
    const uint32x4_t p1 = vcvtq_u32_f32(vaddq_f32(vmulq_f32(vld1q_f32(f + 4), kk), half));
    const uint32x4_t p2 = vcvtq_u32_f32(vaddq_f32(vmulq_f32(vld1q_f32(f + 8), kk), half));
    const uint32x4_t p3 = vcvtq_u32_f32(vaddq_f32(vmulq_f32(vld1q_f32(f + 12), kk), half));
    const uint16x8_t h01 = vcombine_u16(vqmovn_u32(p0), vqmovn_u32(p1));
    const uint16x8_t h23 = vcombine_u16(vqmovn_u32(p2), vqmovn_u32(p3));
    const uint8x16_t bytes = vcombine_u8(vqmovn_u16(h01), vqmovn_u16(h23));
    vst1q_u8(out + 4 * std::ptrdiff_t(c), vorrq_u8(bytes, opaque));
  }
#endif
  store_row_portable(src + c, pixels - c, scale, out + 4 * std::ptrdiff_t(c));  // the tail
}

}  // namespace detail

namespace {

constexpr int kRowsPerTask = 8;

inline RGBAf lerp(RGBAf a, RGBAf b, float w) {
  return a + (b - a) * w;
}

// Zeroes the accumulators of [v0, v1) outside the runs of the nearest layer,
// which stores (not adds) its samples inside them.
void zero_gaps(const std::vector<std::pair<int, int>>& runs, int v0, int v1, RGBAf* A) {
  int k = v0;
  for (const auto& [rb, re] : runs) {
    if (rb >= v1) break;
    for (; k < rb; ++k) A[k] = RGBAf{};
    k = std::max(k, re);
  }
  for (; k < v1; ++k) A[k] = RGBAf{};
}

// Texel i of a layer, premultiplied: (c / 255) * a per colour, a = alpha /
// 255, or 1 without the alpha effect (every layer opaque over its
// rectangle). Read from the image's bytes as they are: a float copy of each
// texture is 16 bytes a texel more (issue 26). One 4-byte load, one
// conversion and two multiplies, in one vector register: read this way a
// frame takes 1.3 times as long as from the float copy (render_bench,
// BM_FullFrame; by division by 255 it was 1.7 times, by a table of the 256
// values 1.4). The reciprocal differs from the division by at most an ulp,
// far below a level of the output.
template <bool Alpha>
[[gnu::always_inline]] inline RGBAf texel(const std::uint8_t* bytes, std::size_t i) {
#if defined(__SSE2__)
  int word;
  std::memcpy(&word, bytes + 4 * i, sizeof word);
  const __m128i zero = _mm_setzero_si128();
  const __m128i x = _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(word), zero), zero);
  RGBAf v = RGBAf(_mm_cvtepi32_ps(x)) * (1.0f / 255.0f);
#else
  using Bytes4 = std::uint8_t __attribute__((vector_size(4)));
  Bytes4 b;
  std::memcpy(&b, bytes + 4 * i, sizeof b);
  RGBAf v = __builtin_convertvector(b, RGBAf) * (1.0f / 255.0f);
#endif
  if constexpr (Alpha) {
    v *= __builtin_shufflevector(v, RGBAf{1.0f, 1.0f, 1.0f, 1.0f}, 3, 3, 3, 4);
  } else {
    v[3] = 1.0f;
  }
  return v;
}

}  // namespace

CpuRenderer::CpuRenderer(const Scene& scene, const Effects& effects, common::ParallelFor parallel)
    : effects_(effects), parallel_(std::move(parallel)) {
  check_renderable(scene, effects);
  geometry_ = make_ray_geometry(scene.display, effects.supersample, effects.viewer_distance);
  const std::vector<bool> copied = float_copied(scene);
  for (std::size_t i = 0; i < scene.layers.size(); ++i) {
    const Layer& l = scene.layers[i];
    LayerState st;
    st.layer = l;
    st.texture.width = l.image->width;
    st.texture.height = l.image->height;
    st.texture.bytes = l.image->pixels.data();  // st.layer.image keeps it alive
    const std::size_t texels = std::size_t(st.texture.width) * std::size_t(st.texture.height);
    if (copied[i]) {
      st.texture.texels.resize(texels);
      for (std::size_t k = 0; k < texels; ++k)
        st.texture.texels[k] = effects.alpha ? texel<true>(st.texture.bytes, k) : texel<false>(st.texture.bytes, k);
    } else {
      any_bytes_ = true;
    }
    st.sampling = sample_layer(geometry_, st.layer);
    update_taps(st);
    max_texture_width_ = std::max(max_texture_width_, st.texture.width);
    layers_.push_back(std::move(st));
  }
  sort_layers();
  frame_ = ImageRGBA8(scene.display.panel_w_px, scene.display.panel_h_px);
}

std::vector<bool> CpuRenderer::float_copied(const Scene& scene) {
  std::vector<bool> copied;
  std::size_t left = kFloatTextureBytes;
  for (const Layer& l : scene.layers) {
    const std::size_t bytes = l.image ? std::size_t(l.image->width) * std::size_t(l.image->height) * sizeof(RGBAf) : 0;
    copied.push_back(bytes <= left);
    if (copied.back()) left -= bytes;
  }
  return copied;
}

std::size_t CpuRenderer::float_texture_bytes() const {
  std::size_t n = 0;
  for (const LayerState& st : layers_) n += st.texture.texels.size() * sizeof(RGBAf);
  return n;
}

void CpuRenderer::update_taps(LayerState& st) {
  const AxisSampling& cs = st.sampling.cols;
  st.taps.resize(cs.t0.size());
  for (std::size_t k = 0; k < cs.t0.size(); ++k)
    // At a clamped edge both taps are the same texel: weight 0 on t0 + 1 is equal.
    st.taps[k] = cs.t0[k] == cs.t1[k] ? Tap{cs.t0[k], 0.0f} : Tap{cs.t0[k], cs.weight[k]};
}

void CpuRenderer::sort_layers() {
  order_ = front_to_back(layers_.size(), [&](int i) { return layers_[std::size_t(i)].layer.depth_mm; });
}

void CpuRenderer::render() {
  render_rect({0, frame_.width, 0, frame_.height});
}

MoveResult CpuRenderer::move_layer(int index, double cx, double cy, double z) {
  MoveResult r;
  r.error = move_error(index, int(layers_.size()), cx, cy, z);
  if (!r.error.empty()) return r;
  LayerState& st = layers_[index];
  const PixelRect before = footprint(st.sampling, geometry_.supersample);
  const bool reorder = z != st.layer.depth_mm;
  st.layer.center_x_mm = cx;
  st.layer.center_y_mm = cy;
  st.layer.depth_mm = z;
  st.sampling = sample_layer(geometry_, st.layer);
  update_taps(st);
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
  common::run_parallel(parallel_, tasks, [&](int t0, int t1) {
    // Scratch per task: one vertically filtered texture line, one line of
    // sub-ray accumulators, one line of pixel sums.
    std::vector<RGBAf> line(std::size_t(max_texture_width_) + 1);  // + padding texel
    std::vector<RGBAf> acc, pix;
    const int r0 = rect.r0 + t0 * kRowsPerTask;
    const int r1 = std::min(rect.r1, rect.r0 + t1 * kRowsPerTask);
    // The effects as template arguments: an effect that is off costs no
    // test in the inner loops.
    const auto rows = [&]<bool Occlusion, bool Alpha>() {
      if (geometry_.rotated) {
        std::vector<int> active;
        if (any_bytes_)
          render_rows_rotated<Occlusion, Alpha, true>(r0, r1, rect.c0, rect.c1, pix, active);
        else
          render_rows_rotated<Occlusion, Alpha, false>(r0, r1, rect.c0, rect.c1, pix, active);
      } else {
        render_rows<Occlusion, Alpha>(r0, r1, rect.c0, rect.c1, line, acc, pix);
      }
    };
    if (effects_.occlusion)
      effects_.alpha ? rows.template operator()<true, true>() : rows.template operator()<true, false>();
    else
      effects_.alpha ? rows.template operator()<false, true>() : rows.template operator()<false, false>();
  });
}

template <bool Occlusion, bool Alpha>
void CpuRenderer::render_rows(int r0, int r1, int c0, int c1, std::vector<RGBAf>& line, std::vector<RGBAf>& acc,
                              std::vector<RGBAf>& pix) {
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
      bool first = true;  // no nearer layer yet on this sub-row: plain stores
      for (int li : order_) {
        const LayerState& L = layers_[li];
        const AxisSampling& rs = L.sampling.rows;
        const AxisSampling& cs = L.sampling.cols;
        if (!rs.inside[vr] || !cs.any()) continue;  // no ray of this sub-row meets the layer
        // Vertical half of the bilinear filter, once per texel of this line.
        const std::size_t row_a = std::size_t(rs.t0[vr]) * std::size_t(L.texture.width);
        const std::size_t row_b = std::size_t(rs.t1[vr]) * std::size_t(L.texture.width);
        const float wv = rs.weight[vr];
        RGBAf* I = line.data();
        if (!L.texture.texels.empty()) {
          const RGBAf* ta = L.texture.texels.data() + row_a;
          const RGBAf* tb = L.texture.texels.data() + row_b;
          for (int t = cs.texel_min; t <= cs.texel_max; ++t) I[t] = lerp(ta[t], tb[t], wv);
        } else {
          for (int t = cs.texel_min; t <= cs.texel_max; ++t)
            I[t] = lerp(texel<Alpha>(L.texture.bytes, row_a + std::size_t(t)),
                        texel<Alpha>(L.texture.bytes, row_b + std::size_t(t)), wv);
        }
        I[cs.texel_max + 1] = I[cs.texel_max];
        // Horizontal half, per sub-ray column, composited front to back.
        const Tap* taps = L.taps.data();
        if (first) zero_gaps(cs.runs, v0, v1, A);
        for (const auto& [rb, re] : cs.runs) {
          const int b = std::max(rb, v0), e = std::min(re, v1);
          if (first) {
            for (int k = b; k < e; ++k) A[k] = lerp(I[taps[k].t0], I[taps[k].t0 + 1], taps[k].w);
            continue;
          }
          for (int k = b; k < e; ++k) {
            RGBAf& a = A[k];
            const Tap tp = taps[k];
            if constexpr (Occlusion) {
              if (a[3] >= 1.0f) continue;                               // an opaque nearer layer hides this one
              a += (1.0f - a[3]) * lerp(I[tp.t0], I[tp.t0 + 1], tp.w);  // "under"
            } else {
              a += lerp(I[tp.t0], I[tp.t0 + 1], tp.w);
            }
          }
        }
        first = false;
      }
      if (first) std::fill(acc.begin(), acc.end(), RGBAf{});  // no layer on this sub-row
      if (n > 1) {
        for (int c = c0; c < c1; ++c)
          for (int sx = 0; sx < n; ++sx) pix[c - c0] += A[c * n + sx];
      }
    }
    detail::store_row(n > 1 ? pix.data() : acc.data(), c1 - c0, n > 1 ? scale : 1.0f, frame_.at(c0, row));
  }
}

template <bool Occlusion, bool Alpha, bool AnyBytes>
void CpuRenderer::render_rows_rotated(int r0, int r1, int c0, int c1, std::vector<RGBAf>& pix,
                                      std::vector<int>& active) {
  const RotatedGeometry& G = *geometry_.rotated;
  const int n = geometry_.supersample;
  const float scale = 1.0f / float(n * n);
  pix.assign(std::size_t(c1 - c0), RGBAf{});
  for (int row = r0; row < r1; ++row) {
    // The layers whose footprint holds this row and meets [c0, c1), front to back.
    active.clear();
    for (int li : order_) {
      const PixelRect& fr = layers_[li].sampling.rotated.rect;
      if (row >= fr.r0 && row < fr.r1 && fr.c0 < c1 && fr.c1 > c0) active.push_back(li);
    }
    const int* lens_row = G.lens.data() + std::size_t(row) * std::size_t(geometry_.width);
    for (int col = c0; col < c1; ++col) {
      RGBAf sum{};
      const int lens = lens_row[col];
      if (lens >= 0 && !active.empty()) {
        for (int sy = 0; sy < n; ++sy) {
          const std::size_t kr = std::size_t(row) * std::size_t(n) + std::size_t(sy);
          for (int sx = 0; sx < n; ++sx) {
            const std::size_t kc = std::size_t(col) * std::size_t(n) + std::size_t(sx);
            RGBAf a{};
            for (int li : active) {
              if constexpr (Occlusion) {
                if (a[3] >= 1.0f) break;  // an opaque nearer layer hides the rest
              }
              const LayerState& L = layers_[li];
              const RotatedSampling& rs = L.sampling.rotated;
              int i0, i1, j0, j1;
              float wu, wv;
              if (!bilinear_taps(rs.lens_tx[std::size_t(lens)] + rs.col_tx[kc], L.texture.width, i0, i1, wu) ||
                  !bilinear_taps(rs.lens_ty[std::size_t(lens)] + rs.row_ty[kr], L.texture.height, j0, j1, wv))
                continue;
              const std::size_t ra = std::size_t(j0) * std::size_t(L.texture.width);
              const std::size_t rb = std::size_t(j1) * std::size_t(L.texture.width);
              const auto at = [&](std::size_t row_start, int i) {
                const std::size_t k = row_start + std::size_t(i);
                if constexpr (AnyBytes)
                  if (L.texture.texels.empty()) return texel<Alpha>(L.texture.bytes, k);
                return L.texture.texels[k];
              };
              // Vertical half first, as the separable path filters.
              const RGBAf c = lerp(lerp(at(ra, i0), at(rb, i0), wv), lerp(at(ra, i1), at(rb, i1), wv), wu);
              if constexpr (Occlusion)
                a += (1.0f - a[3]) * c;  // "under"
              else
                a += c;
            }
            sum += a;
          }
        }
      }
      pix[std::size_t(col - c0)] = sum;
    }
    detail::store_row(pix.data(), c1 - c0, n > 1 ? scale : 1.0f, frame_.at(c0, row));
  }
}

}  // namespace lippmann::render

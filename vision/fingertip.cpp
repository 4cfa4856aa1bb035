#include "vision/fingertip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace lippmann::vision {
namespace {

std::size_t wrap(long long i, std::size_t n) {
  const auto m = static_cast<long long>(n);
  return std::size_t(((i % m) + m) % m);
}

// Chroma (Cb, Cr) at a sub-pixel position, bilinear between the sites of
// the samples: pixel centres in BGR; in YUYV the centre of each pixel pair,
// whose one chroma sample is that of the pair's mean colour (bgr_to_yuyv; a
// camera's 4:2:2 filter sits it about there too). Interpolating per pixel
// instead would hold the chroma flat across each pair and move every edge
// found on it toward the pairs' borders.
bool chroma_at(const ImageView& img, Vec2 p, double& cb, double& cr) {
  if (!(p.x >= 0 && p.y >= 0 && p.x <= img.width - 1 && p.y <= img.height - 1)) return false;
  const bool yuyv = img.format != PixelFormat::bgr8;
  const int sites = yuyv ? img.width / 2 : img.width;
  if (sites < 1) return false;
  const double sx = std::clamp(yuyv ? 0.5 * (p.x - 0.5) : p.x, 0.0, double(sites - 1));
  const int x0 = std::min(int(sx), std::max(0, sites - 2));
  const int y0 = std::min(int(p.y), std::max(0, img.height - 2));
  const double fx = sx - x0, fy = p.y - y0;
  cb = cr = 0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int x = std::min(x0 + i, sites - 1), y = std::min(y0 + j, img.height - 1);
      const double w = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
      const std::uint8_t* row = img.row(y);
      double b, r;
      if (!yuyv) {
        const std::uint8_t* q = row + 3 * std::ptrdiff_t(x);
        b = chroma_cb(q[2], q[1], q[0]);
        r = chroma_cr(q[2], q[1], q[0]);
      } else {
        const std::uint8_t* q = row + 4 * std::ptrdiff_t(x);
        b = q[1];
        r = q[3];
      }
      cb += w * b;
      cr += w * r;
    }
  return true;
}

}  // namespace

void contour_candidates(const std::vector<Vec2>& contour, int window_w, int window_h, Vec2 centroid, long long area_px,
                        const FingertipParams& params, std::vector<TipCandidate>& out, Vec2& reference,
                        bool& touches_border, std::vector<double>& dist, std::vector<std::uint8_t>& cut) {
  out.clear();
  touches_border = false;
  reference = centroid;
  const std::size_t n = contour.size();
  if (n < 8) return;
  const double m = params.border_margin_px;
  cut.assign(n, 0);
  std::size_t cut_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = contour[i];
    cut[i] = std::uint8_t(p.x <= m || p.y <= m || p.x >= window_w - 1 - m || p.y >= window_h - 1 - m);
    cut_count += cut[i];
  }
  if (cut_count == n) return;  // the component fills the window: nothing sticks out
  if (cut_count > 0) {
    // The hand is cut by the window edge (an arm, or the ROI edge at the wrist).
    // Measure extremities from where it enters (the middle of the longest cut
    // stretch): the far side of the hand from the arm. The centroid would sit
    // in the arm and make the contour beside the cut the farthest point.
    touches_border = true;
    std::size_t start = 0;
    while (cut[start]) ++start;  // a non-cut point, so stretches do not wrap around it
    std::size_t best_len = 0, best_begin = 0, len = 0, begin = 0;
    for (std::size_t k = 1; k <= n; ++k) {
      const std::size_t i = (start + k) % n;
      if (cut[i]) {
        if (len == 0) begin = i;
        ++len;
      } else if (len > 0) {
        if (len > best_len) {
          best_len = len;
          best_begin = begin;
        }
        len = 0;
      }
    }
    Vec2 sum{0, 0};
    for (std::size_t k = 0; k < best_len; ++k) sum = sum + contour[(best_begin + k) % n];
    reference = (1.0 / double(best_len)) * sum;
    for (std::size_t k = 0; k < best_len; ++k) cut[(best_begin + k) % n] = 2;  // where it enters
  }
  dist.resize(n);
  for (std::size_t i = 0; i < n; ++i) dist[i] = norm(contour[i] - reference);
  // The component also leaves the window elsewhere, farther from where it
  // enters than an extremity: what points may be out of view (a fingertip
  // 1-6 px from the image border is cut, and the nearer extremity is the
  // thumb or a knuckle, 88 mm from the tip). Only extremities farther than
  // every such cut are candidates.
  double far_cut = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (cut[i] == 1) far_cut = std::max(far_cut, dist[i]);

  const double root_area = std::sqrt(double(std::max<long long>(area_px, 1)));
  const long long w = std::max<long long>(4, static_cast<long long>(0.1 * root_area));
  const long long wide = std::max<long long>(w, static_cast<long long>(n / 4));
  const double min_prom = params.min_prominence_frac * root_area;
  for (std::size_t i = 0; i < n; ++i) {
    if (cut[i]) continue;
    bool peak = true;
    for (long long k = -w; k <= w && peak; ++k) {
      if (k == 0) continue;
      const std::size_t j = wrap(static_cast<long long>(i) + k, n);
      // A maximum next to a cut is where the contour runs into the border, not a tip.
      if (cut[j] || dist[j] > dist[i] || (k < 0 && dist[j] == dist[i])) peak = false;
    }
    if (!peak) continue;
    double left_min = dist[i], right_min = dist[i];
    for (long long k = 1; k <= wide; ++k) {
      left_min = std::min(left_min, dist[wrap(static_cast<long long>(i) - k, n)]);
      right_min = std::min(right_min, dist[wrap(static_cast<long long>(i) + k, n)]);
    }
    const double prominence = dist[i] - std::max(left_min, right_min);
    if (prominence < min_prom || dist[i] <= far_cut) continue;
    out.push_back({contour[i], 0.0, dist[i], prominence, i});
  }
  std::sort(out.begin(), out.end(),
            [](const TipCandidate& a, const TipCandidate& b) { return a.distance_px > b.distance_px; });
  if (out.size() > std::size_t(std::max(1, params.max_candidates)))
    out.resize(std::size_t(std::max(1, params.max_candidates)));
  const double best = out.empty() ? 0.0 : out.front().distance_px;
  for (TipCandidate& c : out) c.score = best > 0 ? c.distance_px / best : 0.0;
}

std::size_t axis_apex(const std::vector<Vec2>& contour, std::size_t index, double step_px, Vec2* axis) {
  const std::size_t n = contour.size();
  if (n < 8) return index;
  // The point farthest from the centroid sits on the side of the rounded tip
  // that faces away from the centroid, not on the finger's axis. The axis goes
  // through the midpoints of the finger's two sides at two depths below the
  // tip (8 and 20 px, measured along the current axis); the apex is the middle
  // of the contour points most advanced along it. Repeated until the apex stays put.
  const long long reach = std::max<long long>(8, std::lround(60.0 / step_px));
  if (2 * reach + 1 >= static_cast<long long>(n)) return index;
  auto at = [&](long long k) { return contour[wrap(static_cast<long long>(index) + k, n)]; };
  // First guess of the axis: from the midpoint of the contour ~24 px of arc down both sides.
  const long long arc = std::max<long long>(4, std::lround(24.0 / step_px));
  Vec2 u = at(0) - 0.5 * (at(-arc) + at(arc));
  if (!(norm(u) > 1e-9)) return index;
  u = (1.0 / norm(u)) * u;
  for (int round = 0; round < 6; ++round) {
    // The side points at depth h below the current apex, walking each way.
    auto side_mid = [&](double h, Vec2& mid) {
      Vec2 side[2];
      for (int dir = 0; dir < 2; ++dir) {
        long long k = 1;
        while (k <= reach && dot(at(0) - at(dir ? k : -k), u) < h) ++k;
        if (k > reach) return false;
        side[dir] = at(dir ? k : -k);
      }
      mid = 0.5 * (side[0] + side[1]);
      return true;
    };
    Vec2 near_mid, far_mid;
    if (!side_mid(8.0, near_mid) || !side_mid(20.0, far_mid)) break;
    Vec2 d = near_mid - far_mid;
    if (!(norm(d) > 1e-9)) break;
    u = (1.0 / norm(d)) * d;
    // The apex is the middle of the points within half a pixel of the most
    // advanced one: a flat or pixel-stepped tip has a plateau.
    const long long span = std::max<long long>(2, std::lround(16.0 / step_px));
    double best = -1e300;
    for (long long k = -span; k <= span; ++k) best = std::max(best, dot(at(k), u));
    long long k_lo = span, k_hi = -span;
    for (long long k = -span; k <= span; ++k)
      if (dot(at(k), u) >= best - 0.5) {
        k_lo = std::min(k_lo, k);
        k_hi = std::max(k_hi, k);
      }
    const std::size_t next = wrap(static_cast<long long>(index) + (k_lo + k_hi) / 2, n);
    if (next == index) break;
    index = next;
  }
  if (axis) *axis = u;
  return index;
}

double finger_width_px(const std::vector<Vec2>& contour, std::size_t apex, Vec2 u) {
  const std::size_t n = contour.size();
  if (n < 8 || !(norm(u) > 0.5)) return 0;
  const Vec2 v{-u.y, u.x};
  const Vec2 a = contour[apex];
  double h = 4.0, width = 0;
  for (int round = 0; round < 8; ++round) {
    // Both ways along the contour from the apex while within depth h.
    double lo = 0, hi = 0;
    for (int dir = -1; dir <= 1; dir += 2) {
      for (std::size_t k = 1; k < n / 2; ++k) {
        const Vec2 p = contour[wrap(static_cast<long long>(apex) + dir * static_cast<long long>(k), n)];
        if (dot(a - p, u) > h) break;
        const double l = dot(p - a, v);
        lo = std::min(lo, l);
        hi = std::max(hi, l);
      }
    }
    width = hi - lo;
    const double next = std::max(h, 0.5 * width);
    if (next <= h + 0.5) break;
    h = next;
  }
  return width;
}

namespace {

// Luma at a sub-pixel position, bilinear between pixel centres: BT.601 of
// each pixel in BGR (luma_y), the pixel's own Y sample in YUYV. Luma comes
// at full resolution from every camera format; chroma does not (one sample
// per pixel pair in YUYV, per 2 x 2 block in a 4:2:0 MJPEG, whose chroma
// planes the decoder interpolates and whose 8 x 8 blocks smear it further).
bool luma_at(const ImageView& img, Vec2 p, double& y) {
  if (!(p.x >= 0 && p.y >= 0 && p.x <= img.width - 1 && p.y <= img.height - 1)) return false;
  const bool yuyv = img.format != PixelFormat::bgr8;
  const int x0 = std::min(int(p.x), std::max(0, img.width - 2));
  const int y0 = std::min(int(p.y), std::max(0, img.height - 2));
  const double fx = p.x - x0, fy = p.y - y0;
  y = 0;
  for (int j = 0; j < 2; ++j) {
    const std::uint8_t* row = img.row(std::min(y0 + j, img.height - 1));
    for (int i = 0; i < 2; ++i) {
      const int x = std::min(x0 + i, img.width - 1);
      const double w = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);
      if (yuyv) {
        y += w * row[2 * std::ptrdiff_t(x)];
      } else {
        const std::uint8_t* q = row + 3 * std::ptrdiff_t(x);
        y += w * luma_y(q[2], q[1], q[0]);
      }
    }
  }
  return true;
}

// A colour sample for the edge search: luma and chroma.
struct Ycc {
  double y = 0, cb = 0, cr = 0;
};

// The colour averaged over three points across `dir` (0.75 px apart), at
// `p + s dir`: one noisy pixel does not move an edge. Luma only when asked.
bool colour_across(const ImageView& image, Vec2 p, Vec2 dir, double s, bool with_luma, Ycc& out) {
  const Vec2 across{-dir.y, dir.x};
  out = {};
  int got = 0;
  for (int l = -1; l <= 1; ++l) {
    const Vec2 q = p + s * dir + double(l) * 0.75 * across;
    double y = 0, b, r;
    if (!chroma_at(image, q, b, r) || (with_luma && !luma_at(image, q, y))) continue;
    out.y += y;
    out.cb += b;
    out.cr += r;
    ++got;
  }
  if (got == 0) return false;
  out.y /= got;
  out.cb /= got;
  out.cr /= got;
  return true;
}

// Where the colour along `dir` from `p` crosses halfway from skin (at -span)
// to background (at +span): with t = the colour's position between the two
// (0 inside, 1 outside), linear in the blend of an anti-aliased edge, the
// edge is where t = 1/2. In quarter-pixel steps, interpolated between them.
// A motion-blurred edge is a ramp as long as the blur, and t = 1/2 is its
// middle (where the edge was at mid-exposure) while the ramp fits in the
// span. t is measured on chroma (Cb, Cr projected on their difference
// between the two sides) or, with EdgeSignal::luma, on luma where the two
// sides' luma differs by at least kMinLumaStep (else on chroma). Chroma
// decides in both what is skin: nothing when the inside is not skin or
// the two sides hardly differ in chroma (a skin-coloured background beside
// the finger: no edge to find).
constexpr double kMinLumaStep = 12;  // 8-bit levels

std::optional<double> colour_edge(const ImageView& image, const SkinParams& skin, Vec2 p, Vec2 dir, double span,
                                  EdgeSignal signal) {
  const bool want_luma = signal == EdgeSignal::luma;
  Ycc in, out;
  if (!colour_across(image, p, dir, -span, want_luma, in) || !colour_across(image, p, dir, span, want_luma, out))
    return std::nullopt;
  const bool in_skin = in.cb >= skin.cb_min && in.cb <= skin.cb_max && in.cr >= skin.cr_min && in.cr <= skin.cr_max;
  const double dy = out.y - in.y, dcb = out.cb - in.cb, dcr = out.cr - in.cr, contrast2 = dcb * dcb + dcr * dcr;
  if (!in_skin || contrast2 < 64) return std::nullopt;
  const bool on_luma = want_luma && std::abs(dy) >= kMinLumaStep;
  double prev_s = -span, prev_t = 0;
  for (int k = 1; - span + 0.25 * k <= span + 1e-9; ++k) {
    const double s = -span + 0.25 * k;
    Ycc c;
    if (!colour_across(image, p, dir, s, on_luma, c)) return std::nullopt;
    const double t = on_luma ? (c.y - in.y) / dy : ((c.cb - in.cb) * dcb + (c.cr - in.cr) * dcr) / contrast2;
    if (t >= 0.5) return t > prev_t ? prev_s + (s - prev_s) * (0.5 - prev_t) / (t - prev_t) : s;
    prev_s = s;
    prev_t = t;
  }
  return std::nullopt;
}

// The finger's midline from the colour edges of its sides: chords across the
// axis `u` at depths behind `origin`, each side's edge found on the colour
// image from the contour's point at that depth, and the line through the
// chords' midpoints (lateral offset m0 at the origin, and its slope against
// depth). The chords run from half the cap's radius (nearer the apex the
// edge grazes the chord) to twice it (the straight sides), `chords` of them
// evenly spaced (at most 15 px apart in depth from the first). Nothing when
// fewer than three chords have both edges.
struct Midline {
  double m0 = 0, slope = 0;
};

std::optional<Midline> chord_midline(const ImageView& image, const SkinParams& skin, const std::vector<Vec2>& contour,
                                     std::size_t apex, Vec2 origin, Vec2 u, double radius, double step_px, int chords,
                                     EdgeSignal signal) {
  const std::size_t n = contour.size();
  const Vec2 v{-u.y, u.x};
  const double d_lo = std::max(1.0, 0.5 * radius), d_hi = std::min(2.0 * radius, d_lo + 15.0);
  const double gap = chords > 1 ? (d_hi - d_lo) / double(chords - 1) : 0.0;
  // The contour's side points per chord depth: the nearest in depth each way.
  const auto reach = static_cast<long long>(std::min<std::size_t>(n / 2, std::size_t(8.0 * radius / step_px) + 4));
  // At most kMaxChords chords (FingertipParams::edge_chords): fixed arrays, nothing allocated per candidate.
  constexpr int kMaxChords = 16;
  chords = std::min(chords, kMaxChords);
  std::array<double, kMaxChords> depth{}, mid{};
  std::size_t count = 0;
  for (int i = 0; i < chords; ++i) {
    const double d = d_lo + gap * double(i);
    std::array<std::optional<double>, 2> edge;
    for (int side = 0; side < 2; ++side) {
      const long long dir = side ? 1 : -1;
      double best = step_px, lateral = 0;
      bool found = false;
      for (long long k = 1; k <= reach; ++k) {
        const Vec2 p = contour[wrap(static_cast<long long>(apex) + dir * k, n)];
        const double off = std::abs(dot(origin - p, u) - d);
        if (off <= best) {
          best = off;
          lateral = dot(p - origin, v);
          found = true;
        }
        if (dot(origin - p, u) > d + 2.0 * step_px) break;  // past this depth
      }
      if (!found) continue;
      const double sign = lateral >= 0 ? 1.0 : -1.0;
      const std::optional<double> e =
          colour_edge(image, skin, origin - d * u + lateral * v, sign * v, 3.0 * step_px, signal);
      if (e) edge[std::size_t(side)] = lateral + sign * *e;
    }
    if (!edge[0] || !edge[1] || (*edge[0] >= 0) == (*edge[1] >= 0)) continue;  // both sides, opposite
    depth[count] = d;
    mid[count] = 0.5 * (*edge[0] + *edge[1]);
    ++count;
  }
  Midline line;
  const auto fit = [&] {
    const auto k = double(count);
    double sd = 0, sm = 0, sdd = 0, sdm = 0;
    for (std::size_t i = 0; i < count; ++i) {
      sd += depth[i];
      sm += mid[i];
      sdd += depth[i] * depth[i];
      sdm += depth[i] * mid[i];
    }
    const double det = k * sdd - sd * sd;
    line.slope = det > 1e-9 ? (k * sdm - sd * sm) / det : 0.0;
    line.m0 = (sm - line.slope * sd) / k;
  };
  if (count < 3) return std::nullopt;
  fit();
  // A chord whose edge met something else (a knuckle, a shadow) is dropped once.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count; ++i)
    if (std::abs(mid[i] - (line.m0 + line.slope * depth[i])) <= 0.75) {
      depth[kept] = depth[i];
      mid[kept] = mid[i];
      ++kept;
    }
  count = kept;
  if (count < 3) return std::nullopt;
  fit();
  if (!std::isfinite(line.m0) || !std::isfinite(line.slope)) return std::nullopt;
  return line;
}

// Across the finger: the point on its colour midline at the apex, and the
// midline's direction. The contour's points are whole pixels of a
// median-filtered mask, so their mean jumps by half a pixel as one pixel
// flips, and a still finger's disparity (its depth) with it; the colour
// edges move continuously. The contour's axis can be a few degrees off
// (which plateau point the apex search settles on), and chords across a
// tilted axis meet the round cap unevenly: the chords are laid again across
// the midline the first ones found, so that the answer does not depend on
// where the search started (a region of interest and the full frame agree).
struct Centre {
  Vec2 point, axis;
};

std::optional<Centre> colour_centre(const ImageView& image, const SkinParams& skin, const std::vector<Vec2>& contour,
                                    std::size_t apex, Vec2 u, double step_px, int chords, EdgeSignal signal) {
  const double radius = 0.5 * finger_width_px(contour, apex, u);
  if (!(radius >= 2.0)) return std::nullopt;
  Vec2 origin = contour[apex];
  std::optional<Midline> line;
  for (int pass = 0; pass < 2; ++pass) {
    const std::optional<Midline> next =
        chord_midline(image, skin, contour, apex, origin, u, radius, step_px, chords, signal);
    if (!next) break;
    line = next;
    if (pass == 1 || std::abs(line->slope) > 0.25) break;  // more than 14 degrees off: no finger's axis
    const Vec2 v{-u.y, u.x}, turned = u - line->slope * v;
    origin = origin + line->m0 * v;
    u = (1.0 / norm(turned)) * turned;
  }
  if (!line) return std::nullopt;
  const Vec2 v{-u.y, u.x};
  return Centre{origin + line->m0 * v, u};
}

}  // namespace

EdgeSignal edge_signal_for(EdgeSignal signal, const ImageView& image) {
  if (signal != EdgeSignal::automatic) return signal;
  // MJPEG's 4:2:0 chroma in 8 x 8 blocks moves a chroma edge by a pixel and
  // more, where luma keeps every pixel; on exact colour (a BGR camera, or
  // YUYV's 4:2:2) chroma's edge, blind to the finger's shading, is the better.
  return image.chroma == common::ChromaFidelity::lossy ? EdgeSignal::luma : EdgeSignal::chroma;
}

Vec2 refine_tip(const ImageView& image, const SkinParams& skin, const std::vector<Vec2>& contour, std::size_t tip_index,
                double step_px, int edge_chords, EdgeSignal signal) {
  signal = edge_signal_for(signal, image);
  const std::size_t n = contour.size();
  const Vec2 tip = contour[tip_index];
  if (n < 8) return tip;
  Vec2 u{0, 0};
  const std::size_t apex = axis_apex(contour, tip_index, step_px, &u);
  if (!(norm(u) > 0.5)) return tip;
  const Vec2 v{-u.y, u.x};
  // Across the finger: the mean lateral position of the contour points on
  // the cap (within ~2 px of the apex along the axis), symmetric about the
  // axis; then on the colour edges of its sides (colour_centre), unless
  // those say something else than a sub-pixel correction of it (a knuckle or
  // a fist edge is no finger with two sides).
  const long long arc = std::max<long long>(3, std::lround(12.0 / step_px));
  double lateral = 0;
  int count = 0;
  for (long long k = -arc; k <= arc; ++k) {
    const Vec2 p = contour[wrap(static_cast<long long>(apex) + k, n)];
    if (dot(contour[apex] - p, u) <= 2.0 * step_px) {
      lateral += dot(p - contour[apex], v);
      ++count;
    }
  }
  if (count > 0) lateral /= count;
  Vec2 centre = contour[apex] + lateral * v;
  const std::optional<Centre> colour =
      edge_chords >= 3 ? colour_centre(image, skin, contour, apex, u, step_px, edge_chords, signal) : std::nullopt;
  if (colour && std::abs(dot(colour->point - centre, v)) <= 1.5 * step_px) {
    centre = colour->point;
    u = colour->axis;
  }
  // Along the axis: where the colour crosses from skin to background.
  const std::optional<double> edge = colour_edge(image, skin, centre, u, 3.0 * step_px, signal);
  return edge ? centre + *edge * u : centre;
}

ViewResult FingertipFinder::find_in(const ImageView& image, PixelRect window, const SkinParams& skin,
                                    const FingertipParams& params, const BackgroundModel* background) {
  ViewResult res;
  window = clamp_rect(window, image);
  const int step = params.half_resolution ? 2 : 1;
  if (image.format == PixelFormat::yuyv) {
    window.x0 &= ~1;
    window.x1 = std::min((window.x1 + 1) & ~1, image.width & ~1);
  }
  if (step == 2) {
    window.x0 &= ~1;
    window.y0 &= ~1;
  }
  res.searched = window;
  if (image.empty() || window.empty()) return res;
  int median = skin.median_px;
  if (step == 2) {
    classify_skin_half(image, window, skin, raw_);
    median = median <= 1 ? 1 : (((median + 1) / 2) | 1);
  } else {
    classify_skin(image, window, skin, raw_);
  }
  if (background) {
    // Skin AND foreground, per pixel: the wooden table, the poster's face,
    // the cat on the sofa are skin-coloured but were there before the hand.
    background->keep_differing(image, window.x0, window.y0, step, raw_);
  }
  median_binary(raw_, median, filtered_, median_scratch_);
  const long long min_area = std::max<long long>(1, skin.min_area_px / (step * step));
  largest_components(filtered_, min_area, std::max(1, params.max_components), blobs_, components_);
  if (components_.empty()) return res;
  res.components = int(components_.size());
  if (contours_.size() < components_.size()) contours_.resize(components_.size());
  const Vec2 origin{double(window.x0), double(window.y0)};
  for (std::size_t k = 0; k < components_.size(); ++k) {
    const Blob& blob = components_[k];
    std::vector<Vec2>& contour_ = contours_[k];
    trace_outer_contour(filtered_, int(blob.start.x), int(blob.start.y), contour_);
    Vec2 reference;
    bool touches = false;
    contour_candidates(contour_, filtered_.width, filtered_.height, blob.centroid, blob.area_px, params, local_,
                       reference, touches, dist_, cut_);
    if (k == 0) {
      res.area_px = blob.area_px;
      res.centroid = origin + double(step) * blob.centroid;
      res.reference = origin + double(step) * reference;
      res.touches_border = touches;
    }
    if (local_.empty()) continue;
    for (Vec2& p : contour_) p = origin + double(step) * p;
    for (TipCandidate& cand : local_) {
      Vec2 axis{0, 0};
      cand.contour_index = axis_apex(contour_, cand.contour_index, double(step), &axis);
      if (!(norm(axis) > 0.5)) {
        // A contour too short for the axis fit (a small fragment): the
        // direction from the reference point is the axis its width is measured across.
        const Vec2 d = contour_[cand.contour_index] - (origin + double(step) * reference);
        if (norm(d) > 1e-9) axis = (1.0 / norm(d)) * d;
      }
      cand.width_px = finger_width_px(contour_, cand.contour_index, axis);
      // The chosen candidate (the first) at once; the others now or, deferred, when the pairing asks.
      cand.refined = params.subpixel && (!defer_ || res.candidates.empty());
      cand.px = cand.refined ? refine_tip(image, skin, contour_, cand.contour_index, double(step), params.edge_chords,
                                          params.edge_signal)
                             : contour_[cand.contour_index];
      cand.distance_px *= step;
      cand.prominence_px *= step;
      cand.component = int(k);
      res.candidates.push_back(cand);
    }
  }
  if (res.candidates.empty()) {
    res.status = ViewStatus::no_tip;
    return res;
  }
  res.tip = res.candidates.front().px;
  res.status = ViewStatus::found;
  return res;
}

void FingertipFinder::refine(const ImageView& image, const SkinParams& skin, const FingertipParams& params,
                             ViewResult& res, std::size_t i) const {
  if (!params.subpixel || i >= res.candidates.size()) return;
  TipCandidate& c = res.candidates[i];
  const auto k = std::size_t(c.component);
  if (c.refined || k >= contours_.size() || c.contour_index >= contours_[k].size()) return;
  c.refined = true;
  c.px = refine_tip(image, skin, contours_[k], c.contour_index, params.half_resolution ? 2.0 : 1.0, params.edge_chords,
                    params.edge_signal);
  if (i == 0) res.tip = c.px;
}

ViewResult FingertipFinder::find(const ImageView& image, const SkinParams& skin, const FingertipParams& params,
                                 std::optional<Vec2> hint, std::optional<PixelRect> bounds,
                                 const BackgroundModel* background) {
  if (params.use_roi && hint && std::isfinite(hint->x) && std::isfinite(hint->y)) {
    const int cx = int(std::lround(hint->x)), cy = int(std::lround(hint->y));
    const PixelRect roi{cx - params.roi_half_px, cy - params.roi_half_px, cx + params.roi_half_px + 1,
                        cy + params.roi_half_px + 1};
    ViewResult r = find_in(image, roi, skin, params, background);
    // The window also cuts the hand, so its pointing extremity can be another
    // finger; a tip that jumped more than half the window from the last one is
    // not trusted and the full frame decides.
    if (r.status == ViewStatus::found && norm(r.tip - *hint) <= 0.5 * params.roi_half_px) {
      r.used_roi = true;
      return r;
    }
  }
  return find_in(image, bounds.value_or(PixelRect{0, 0, image.width, image.height}), skin, params, background);
}

}  // namespace lippmann::vision

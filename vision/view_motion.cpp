#include "vision/view_motion.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace lippmann::vision {

namespace {

double determinant(const Mat3& a) {
  return a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) - a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0)) +
         a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
}

}  // namespace

ViewMotion::ViewMotion(ViewMotionParams params) : params_(params) {
  params_.history = std::max(params_.history, params_.model == ViewMotionParams::Model::acceleration ? 3 : 2);
}

void ViewMotion::observe(std::int64_t t_ns, Vec2 px) {
  if (!std::isfinite(px.x) || !std::isfinite(px.y)) return;
  if (!samples_.empty()) {
    const std::int64_t last = samples_.back().first;
    if (t_ns <= last || double(t_ns - last) * 1e-9 > params_.max_gap_s) samples_.clear();
  }
  samples_.emplace_back(t_ns, px);
  while (samples_.size() > std::size_t(params_.history)) samples_.pop_front();
}

std::optional<ViewMotion::Fit> ViewMotion::fit(std::int64_t at_ns) const {
  const bool quadratic = params_.model == ViewMotionParams::Model::acceleration;
  if (params_.model == ViewMotionParams::Model::off || samples_.empty()) return std::nullopt;
  // Only the tips inside the window, and only a history that is recent.
  const std::int64_t newest = samples_.back().first;
  if (std::abs(double(at_ns - newest)) * 1e-9 > params_.max_gap_s) return std::nullopt;
  double s[5] = {0, 0, 0, 0, 0};  // sums of dt^k
  Vec2 r[3];                      // sums of p dt^k
  int n = 0;
  for (const auto& [t, p] : samples_) {
    const double dt = double(t - newest) * 1e-9;
    if (-dt > params_.window_s) continue;
    double w = 1;
    for (double& sk : s) {
      sk += w;
      w *= dt;
    }
    w = 1;
    for (auto& rk : r) {
      rk = rk + w * p;
      w *= dt;
    }
    ++n;
  }
  Fit f;
  f.t0_ns = newest;
  if (!quadratic) {
    if (n < 2) return std::nullopt;
    const double det = s[0] * s[2] - s[1] * s[1];
    if (std::abs(det) < 1e-12) return std::nullopt;  // all at one instant
    f.c1 = (1.0 / det) * (s[0] * r[1] - s[1] * r[0]);
    f.c0 = (1.0 / s[0]) * (r[0] - s[1] * f.c1);
    return f;
  }
  if (n < 3) return std::nullopt;
  // Normal equations of the parabola, solved by Cramer's rule.
  const Mat3 a{{s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]}};
  const double det = determinant(a);
  if (std::abs(det) < 1e-18) return std::nullopt;
  auto solve = [&](double r0, double r1, double r2) {
    double c[3];
    for (int k = 0; k < 3; ++k) {
      Mat3 m = a;
      m(0, k) = r0;
      m(1, k) = r1;
      m(2, k) = r2;
      c[k] = determinant(m) / det;
    }
    return std::array<double, 3>{c[0], c[1], c[2]};
  };
  const auto cx = solve(r[0].x, r[1].x, r[2].x), cy = solve(r[0].y, r[1].y, r[2].y);
  f.c0 = {cx[0], cy[0]};
  f.c1 = {cx[1], cy[1]};
  f.c2 = {cx[2], cy[2]};
  return f;
}

std::optional<Vec2> ViewMotion::shift(std::int64_t from_ns, Vec2 seen_px, std::int64_t to_ns) const {
  if (!std::isfinite(seen_px.x) || !std::isfinite(seen_px.y)) return std::nullopt;
  // The tip seen now joins a copy of the history by observe()'s rules: a time
  // that does not advance, or a gap, leaves it alone there, no motion, and
  // the tip is used as it is.
  ViewMotion with = *this;
  with.observe(from_ns, seen_px);
  return with.shift(from_ns, to_ns);
}

std::optional<Vec2> ViewMotion::shift(std::int64_t from_ns, std::int64_t to_ns) const {
  const std::optional<Fit> f = fit(from_ns);
  if (!f) return std::nullopt;
  const double limit = params_.max_shift_s;
  const double span = std::clamp(double(to_ns - from_ns) * 1e-9, -limit, limit);
  const double a = double(from_ns - f->t0_ns) * 1e-9, b = a + span;
  const Vec2 d = span * f->c1 + (b * b - a * a) * f->c2;
  if (!std::isfinite(d.x) || !std::isfinite(d.y)) return std::nullopt;
  return d;
}

std::optional<Vec2> ViewMotion::velocity_px_s() const {
  if (samples_.empty()) return std::nullopt;
  const std::optional<Fit> f = fit(samples_.back().first);
  if (!f) return std::nullopt;
  return f->c1;
}

}  // namespace lippmann::vision

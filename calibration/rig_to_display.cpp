#include "calibration/rig_to_display.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <sstream>

#include "common/format.h"

namespace lippmann::calibration {

using vision::Mat3;
using vision::Vec3;

RigToDisplay default_rig_to_display() {
  RigToDisplay t;
  t.rotation = vision::from_rows({1, 0, 0}, {0, 0, 1}, {0, -1, 0});
  t.translation_mm = {-50, -40, 468};
  return t;
}

Mat3 rotation_from_degrees(double rx_deg, double ry_deg, double rz_deg) {
  const double a = vision::deg_to_rad(rx_deg), b = vision::deg_to_rad(ry_deg), c = vision::deg_to_rad(rz_deg);
  const Mat3 rx = vision::from_rows({1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)});
  const Mat3 ry = vision::from_rows({std::cos(b), 0, std::sin(b)}, {0, 1, 0}, {-std::sin(b), 0, std::cos(b)});
  const Mat3 rz = vision::from_rows({std::cos(c), -std::sin(c), 0}, {std::sin(c), std::cos(c), 0}, {0, 0, 1});
  return rz * (ry * rx);
}

double rotation_angle_deg(const Mat3& a, const Mat3& b) {
  const Mat3 d = vision::transpose(a) * b;
  const double c = std::clamp((d(0, 0) + d(1, 1) + d(2, 2) - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / vision::kPi;
}

std::string rotation_problem(const Mat3& r, double tolerance) {
  for (double v : r.m)
    if (!std::isfinite(v)) return "has a non-finite entry";
  const Mat3 rtr = vision::transpose(r) * r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(rtr(i, j) - (i == j ? 1.0 : 0.0)) > tolerance) return "is not orthonormal";
  const double det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) -
                     r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                     r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
  if (det < 0) return "is a reflection (determinant -1)";
  return "";
}

std::string to_string(FitStatus s) {
  switch (s) {
    case FitStatus::ok:
      return "ok";
    case FitStatus::too_few_points:
      return "too_few_points";
    case FitStatus::degenerate:
      return "degenerate";
    case FitStatus::scale_mismatch:
      return "scale_mismatch";
    case FitStatus::poor_fit:
      return "poor_fit";
    case FitStatus::not_finite:
      return "not_finite";
  }
  return "unknown";
}

namespace {

std::string fmt(double v) {
  return common::format_number(v, 3);
}

}  // namespace

FitResult fit_rig_to_display(const std::vector<Vec3>& rig_mm, const std::vector<Vec3>& display_mm,
                             const FitLimits& limits) {
  FitResult r;
  const std::size_t n = std::min(rig_mm.size(), display_mm.size());
  if (n < 4 || rig_mm.size() != display_mm.size()) {
    r.status = FitStatus::too_few_points;
    r.message = "calibration needs at least 4 touched points, got " + std::to_string(n);
    return r;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!vision::finite(rig_mm[i]) || !vision::finite(display_mm[i])) {
      r.status = FitStatus::not_finite;
      r.message = "calibration point " + std::to_string(i) + " is not finite";
      return r;
    }
  const Vec3 mr = mean_of(rig_mm), md = mean_of(display_mm);
  // Cross-covariance of the centred sets, and the rig points' own covariance
  // (its eigenvalues tell whether the touches span a volume).
  cv::Matx33d cov = cv::Matx33d::zeros(), own = cv::Matx33d::zeros();
  double var_rig = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = rig_mm[i] - mr, b = display_mm[i] - md;
    const double av[3] = {a.x, a.y, a.z}, bv[3] = {b.x, b.y, b.z};
    for (int u = 0; u < 3; ++u)
      for (int v = 0; v < 3; ++v) {
        cov(u, v) += bv[u] * av[v];
        own(u, v) += av[u] * av[v];
      }
    var_rig += vision::dot(a, a);
  }
  cov *= 1.0 / double(n);
  own *= 1.0 / double(n);
  var_rig /= double(n);

  cv::Matx31d eig;
  cv::Matx33d eigvec;
  cv::eigen(own, eig, eigvec);
  r.spread_mm = std::sqrt(std::max(0.0, eig(2)));
  if (r.spread_mm < limits.min_spread_mm) {
    r.status = FitStatus::degenerate;
    r.message = "the touched points lie within " + fmt(r.spread_mm) + " mm of a plane or a line (need " +
                fmt(limits.min_spread_mm) + "): the fingertip was not seen at the markers";
    return r;
  }

  cv::Matx33d u, vt;
  cv::Matx31d sv;
  cv::SVD::compute(cov, sv, u, vt);
  const double det = cv::determinant(u) * cv::determinant(vt);
  cv::Matx33d s = cv::Matx33d::eye();
  if (det < 0) s(2, 2) = -1;  // exclude reflections (Umeyama 1991, eq. 39)
  const cv::Matx33d rot = u * s * vt;
  r.scale = (sv(0) + sv(1) + s(2, 2) * sv(2)) / var_rig;

  RigToDisplay t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.rotation(i, j) = rot(i, j);
  t.translation_mm = md - t.rotation * mr;

  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = vision::norm(t.apply(rig_mm[i]) - display_mm[i]);
    sum2 += e * e;
    r.max_error_mm = std::max(r.max_error_mm, e);
  }
  r.rms_mm = std::sqrt(sum2 / double(n));
  if (!std::isfinite(r.rms_mm) || !std::isfinite(r.scale) || !rotation_problem(t.rotation, 1e-6).empty()) {
    r.status = FitStatus::not_finite;
    r.message = "the fit did not give a finite rotation";
    return r;
  }
  // A scale far from 1 whose similarity fit is good means the rig model is
  // off by a factor; when even the similarity fit is poor, it is just a poor fit.
  double sim2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = md + r.scale * (t.rotation * (rig_mm[i] - mr));
    sim2 += std::pow(vision::norm(p - display_mm[i]), 2);
  }
  const double rms_similarity_mm = std::sqrt(sim2 / double(n));
  if (std::abs(r.scale - 1.0) > limits.scale_tolerance && rms_similarity_mm <= limits.max_rms_mm) {
    r.status = FitStatus::scale_mismatch;
    r.message = "the touches are " + fmt(r.scale) + " times the markers' size (tolerance " +
                fmt(limits.scale_tolerance) + "): the rig file's baseline or focal length does not match the cameras";
    return r;
  }
  if (r.rms_mm > limits.max_rms_mm) {
    r.status = FitStatus::poor_fit;
    r.message = "residual " + fmt(r.rms_mm) + " mm rms (max " + fmt(r.max_error_mm) + " mm) is above " +
                fmt(limits.max_rms_mm) + " mm: touch each marker again";
    return r;
  }
  r.status = FitStatus::ok;
  r.transform = t;
  r.message = "fitted from " + std::to_string(n) + " points, residual " + fmt(r.rms_mm) + " mm rms";
  return r;
}

}  // namespace lippmann::calibration

#include "render/display.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "common/format.h"

namespace lippmann::render {
namespace {

constexpr double kMaxLengthMm = 1.0e4;  // 10 m: no lens, panel or gap is larger
// The largest display anything renders (docs/scenes.md, "Limits"): 8192 a
// side and 8192 x 5120 in all covers 8K UHD (7680 x 4320) and the 16:10 and
// portrait panels around it; a frame at the limit is 160 MiB of RGBA. The
// limit that was here, 16384 x 16384 with 8192 x 8192 lenses, took 8 s and
// 2.2 GB to render one frame. A lens narrower than two pixels shows no
// parallax, so a useful array has at most half the panel's pixels an axis.
constexpr int kMaxPanelPx = 8192;
constexpr long long kMaxPanelPixels = 8192LL * 5120;
constexpr int kMaxLenses = 4096;
// A grid turned by more than 45 degrees is the same grid turned the other way
// with its axes swapped; a real sheet sits within a degree or two.
constexpr double kMaxRotationDeg = 45.0;
constexpr double kMinLensPitchPx = 1.0;

using common::format_number;

void check_length(std::vector<ParamIssue>& out, const char* key, double v, bool allow_zero, bool allow_negative) {
  if (!std::isfinite(v)) {
    out.push_back({key, format_number(v), "must be a finite number"});
  } else if (!allow_negative && (v < 0.0 || (!allow_zero && v == 0.0))) {
    out.push_back({key, format_number(v), allow_zero ? "must not be negative" : "must be greater than 0"});
  } else if (std::abs(v) > kMaxLengthMm) {
    out.push_back({key, format_number(v), "magnitude must be at most 10000 mm"});
  }
}

void check_count(std::vector<ParamIssue>& out, const char* key, int v, int max) {
  if (v < 1 || v > max) out.push_back({key, std::to_string(v), "must be between 1 and " + std::to_string(max)});
}

int cell_index(double pos_mm, double pitch_mm, int count) {
  // Index counted from the array's first cell; floor makes cells half-open.
  const double t = pos_mm / pitch_mm + 0.5 * count;
  if (!(t >= 0.0 && t < double(count))) return -1;  // also rejects NaN
  return int(std::floor(t));
}

}  // namespace

std::string to_string(const ParamIssue& issue) {
  return issue.key + " = " + issue.value + ": " + issue.message;
}

std::vector<ParamIssue> validate(const DisplayParams& d) {
  std::vector<ParamIssue> out;
  check_count(out, "display.panel_px[0]", d.panel_w_px, kMaxPanelPx);
  check_count(out, "display.panel_px[1]", d.panel_h_px, kMaxPanelPx);
  check_count(out, "display.lens_count[0]", d.lens_nx, kMaxLenses);
  check_count(out, "display.lens_count[1]", d.lens_ny, kMaxLenses);
  const long long panel_pixels = static_cast<long long>(d.panel_w_px) * d.panel_h_px;
  if (out.empty() && panel_pixels > kMaxPanelPixels)
    out.push_back({"display.panel_px",
                   std::string("[")
                       .append(std::to_string(d.panel_w_px))
                       .append(", ")
                       .append(std::to_string(d.panel_h_px))
                       .append("]"),
                   "has " + std::to_string(panel_pixels) + " pixels, more than the limit of " +
                       std::to_string(kMaxPanelPixels) + " (8192 x 5120)"});
  check_length(out, "display.pixel_pitch_mm", d.pixel_pitch_mm, false, false);
  check_length(out, "display.lens_pitch_mm", d.lens_pitch_mm, false, false);
  check_length(out, "display.focal_mm", d.focal_mm, false, false);
  check_length(out, "display.gap_mm", d.gap_mm, false, false);
  check_length(out, "display.panel_offset_mm[0]", d.panel_offset_x_mm, true, true);
  check_length(out, "display.panel_offset_mm[1]", d.panel_offset_y_mm, true, true);
  if (d.viewer_distance_mm) check_length(out, "display.viewer_distance_mm", *d.viewer_distance_mm, false, false);
  if (!std::isfinite(d.rotation_deg))
    out.push_back({"display.rotation_deg", format_number(d.rotation_deg), "must be a finite number"});
  else if (std::abs(d.rotation_deg) > kMaxRotationDeg)
    out.push_back({"display.rotation_deg", format_number(d.rotation_deg),
                   "must be between -45 and 45 degrees (a grid turned further is the same grid turned the "
                   "other way with its axes swapped)"});
  if (d.lens_pitch_px) {
    for (int k = 0; k < 2; ++k) {
      const double v = (*d.lens_pitch_px)[std::size_t(k)];
      const std::string key = std::string("display.lens_pitch_px[") + char('0' + k) + "]";
      if (!std::isfinite(v))
        out.push_back({key, format_number(v), "must be a finite number"});
      else if (v < kMinLensPitchPx || v > kMaxPanelPx)
        out.push_back({key, format_number(v), "must be between 1 and 8192 pixels"});
    }
  }
  if (out.empty() && d.pixel_pitch_mm < 1e-6 * d.lens_pitch_mm)
    out.push_back({"display.pixel_pitch_mm", format_number(d.pixel_pitch_mm),
                   "is more than a million times smaller than the lens pitch"});
  return out;
}

const char* to_string(IntegralMode m) {
  return m == IntegralMode::DPII ? "DPII" : "RPII";
}

IntegralMode integral_mode(const DisplayParams& d) {
  return std::abs(d.gap_mm - d.focal_mm) <= 1e-9 * std::max(d.gap_mm, d.focal_mm) ? IntegralMode::DPII
                                                                                  : IntegralMode::RPII;
}

double inverse_central_depth_per_mm(const DisplayParams& d) {
  if (integral_mode(d) == IntegralMode::DPII) return 0.0;
  return (d.gap_mm - d.focal_mm) / (d.focal_mm * d.gap_mm);
}

namespace {
// A lens pitch p as the elemental images' pitch on the panel: p (D + g) / D
// for a finite viewer.
double elemental(const DisplayParams& d, double pitch_mm, bool use_viewer_distance) {
  if (use_viewer_distance && d.viewer_distance_mm) {
    const double D = *d.viewer_distance_mm;
    return pitch_mm * (D + d.gap_mm) / D;
  }
  return pitch_mm;
}
}  // namespace

double elemental_pitch_mm(const DisplayParams& d, bool use_viewer_distance) {
  return elemental(d, d.lens_pitch_mm, use_viewer_distance);
}

double lens_pitch_x_mm(const DisplayParams& d) {
  return d.lens_pitch_px ? (*d.lens_pitch_px)[0] * d.pixel_pitch_mm : d.lens_pitch_mm;
}
double lens_pitch_y_mm(const DisplayParams& d) {
  return d.lens_pitch_px ? (*d.lens_pitch_px)[1] * d.pixel_pitch_mm : d.lens_pitch_mm;
}
double elemental_pitch_x_mm(const DisplayParams& d, bool use_viewer_distance) {
  return elemental(d, lens_pitch_x_mm(d), use_viewer_distance);
}
double elemental_pitch_y_mm(const DisplayParams& d, bool use_viewer_distance) {
  return elemental(d, lens_pitch_y_mm(d), use_viewer_distance);
}

bool is_rotated(const DisplayParams& d) {
  return d.rotation_deg != 0.0;
}

LensGrid::LensGrid(const DisplayParams& d, bool vd)
    : pitch_x_(lens_pitch_x_mm(d)),
      pitch_y_(lens_pitch_y_mm(d)),
      cell_x_(elemental_pitch_x_mm(d, vd)),
      cell_y_(elemental_pitch_y_mm(d, vd)),
      nx_(d.lens_nx),
      ny_(d.lens_ny) {
  if (is_rotated(d)) {
    const double t = d.rotation_deg * (M_PI / 180.0);
    cos_ = std::cos(t);
    sin_ = std::sin(t);
  }
}

LensCell LensGrid::cell(double x, double y) const {
  const double a = x * cos_ + y * sin_;
  const double b = y * cos_ - x * sin_;
  const int i = cell_index(a, cell_x_, nx_);
  const int j = cell_index(-b, cell_y_, ny_);  // rows count downward
  if (i < 0 || j < 0) return {};
  return {i, j};
}

PointMm LensGrid::cell_center(int i, int j) const {
  const double a = (i + 0.5 - 0.5 * nx_) * cell_x_;
  const double b = (0.5 * ny_ - j - 0.5) * cell_y_;
  return {a * cos_ - b * sin_, a * sin_ + b * cos_};
}

PointMm LensGrid::center(int i, int j) const {
  const double a = (i + 0.5 - 0.5 * nx_) * pitch_x_;
  const double b = (0.5 * ny_ - j - 0.5) * pitch_y_;
  return {a * cos_ - b * sin_, a * sin_ + b * cos_};
}

double pixels_per_lens(const DisplayParams& d, bool use_viewer_distance) {
  return elemental_pitch_mm(d, use_viewer_distance) / d.pixel_pitch_mm;
}

double viewing_angle_rad(const DisplayParams& d) {
  return 2.0 * std::atan(d.lens_pitch_mm / (2.0 * d.gap_mm));
}

double pixel_center_x_mm(const DisplayParams& d, double col) {
  return (col + 0.5 - 0.5 * d.panel_w_px) * d.pixel_pitch_mm + d.panel_offset_x_mm;
}
double pixel_center_y_mm(const DisplayParams& d, double row) {
  return (0.5 * d.panel_h_px - row - 0.5) * d.pixel_pitch_mm + d.panel_offset_y_mm;
}
double panel_col_of_x_mm(const DisplayParams& d, double x) {
  return (x - d.panel_offset_x_mm) / d.pixel_pitch_mm + 0.5 * d.panel_w_px;
}
double panel_row_of_y_mm(const DisplayParams& d, double y) {
  return 0.5 * d.panel_h_px - (y - d.panel_offset_y_mm) / d.pixel_pitch_mm;
}

double lens_center_x_mm(const DisplayParams& d, int i) {
  return (i + 0.5 - 0.5 * d.lens_nx) * lens_pitch_x_mm(d);
}
double lens_center_y_mm(const DisplayParams& d, int j) {
  return (0.5 * d.lens_ny - j - 0.5) * lens_pitch_y_mm(d);
}

int lens_index_x(const DisplayParams& d, double x_mm, bool use_viewer_distance) {
  return cell_index(x_mm, elemental_pitch_x_mm(d, use_viewer_distance), d.lens_nx);
}
int lens_index_y(const DisplayParams& d, double y_mm, bool use_viewer_distance) {
  // Rows count downward: negate y so that the same half-open rule applies.
  return cell_index(-y_mm, elemental_pitch_y_mm(d, use_viewer_distance), d.lens_ny);
}

}  // namespace lippmann::render

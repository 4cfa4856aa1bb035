#include "render/registration.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/format.h"

namespace lippmann::render {

using common::format_number;

void apply(const Registration& r, DisplayParams& d) {
  d.rotation_deg = r.rotation_deg;
  d.lens_pitch_px = r.lens_pitch_px;
  d.panel_offset_x_mm = r.offset_x_mm;
  d.panel_offset_y_mm = r.offset_y_mm;
}

DisplayParams registered(DisplayParams d, const Registration& r) {
  apply(r, d);
  return d;
}

Registration registration_of(const DisplayParams& d) {
  return {.rotation_deg = d.rotation_deg,
          .lens_pitch_px = d.lens_pitch_px,
          .offset_x_mm = d.panel_offset_x_mm,
          .offset_y_mm = d.panel_offset_y_mm};
}

std::array<double, 2> lens_pitch_px_of(const DisplayParams& d) {
  if (d.lens_pitch_px) return *d.lens_pitch_px;
  const double p = d.lens_pitch_mm / d.pixel_pitch_mm;
  return {p, p};
}

namespace {

using Point = std::array<double, 2>;

// The part of a convex polygon on the side of the line x[axis] = bound that
// `keep_below` says (Sutherland-Hodgman, one edge of the panel).
std::vector<Point> clip(const std::vector<Point>& poly, int axis, double bound, bool keep_below) {
  std::vector<Point> out;
  const auto inside = [&](const Point& p) { return keep_below ? p[axis] <= bound : p[axis] >= bound; };
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (bound - a[axis]) / (b[axis] - a[axis]);  // b[axis] != a[axis]: they lie on both sides
      out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
    }
  }
  return out;
}

double area(const std::vector<Point>& poly) {
  double twice = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    twice += a[0] * b[1] - b[0] * a[1];
  }
  return 0.5 * std::abs(twice);
}

}  // namespace

double panel_grid_overlap(const DisplayParams& d) {
  const double hw = 0.5 * d.lens_nx * lens_pitch_x_mm(d), hh = 0.5 * d.lens_ny * lens_pitch_y_mm(d);
  const double c = std::cos(d.rotation_deg * std::numbers::pi / 180),
               s = std::sin(d.rotation_deg * std::numbers::pi / 180);
  std::vector<Point> grid;
  for (const Point& corner : {Point{-hw, -hh}, Point{hw, -hh}, Point{hw, hh}, Point{-hw, hh}})
    grid.push_back({c * corner[0] - s * corner[1], s * corner[0] + c * corner[1]});
  const double pw = 0.5 * d.panel_w_px * d.pixel_pitch_mm, ph = 0.5 * d.panel_h_px * d.pixel_pitch_mm;
  std::vector<Point> both = clip(grid, 0, d.panel_offset_x_mm - pw, false);
  both = clip(both, 0, d.panel_offset_x_mm + pw, true);
  both = clip(both, 1, d.panel_offset_y_mm - ph, false);
  both = clip(both, 1, d.panel_offset_y_mm + ph, true);
  const double smaller = std::min(4 * hw * hh, 4 * pw * ph);
  if (!(smaller > 0) || both.size() < 3) return 0;
  const double f = area(both) / smaller;
  return std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : 0.0;
}

std::vector<ParamIssue> validate_registration(const Registration& r, const DisplayParams& d,
                                              const std::string& prefix) {
  std::vector<ParamIssue> out;
  const std::string display = "display.";
  for (ParamIssue& issue : validate(registered(d, r))) {
    if (issue.key.rfind(display, 0) != 0) continue;
    const std::string name = issue.key.substr(display.size());
    if (name.rfind("rotation_deg", 0) == 0 || name.rfind("lens_pitch_px", 0) == 0 ||
        name.rfind("panel_offset_mm", 0) == 0) {
      issue.key = prefix + name;
      out.push_back(std::move(issue));
    }
  }
  // Only a registration whose values are usable can be placed on the panel.
  if (out.empty() && validate(registered(d, r)).empty()) {
    const double overlap = panel_grid_overlap(registered(d, r));
    if (overlap < kMinPanelGridOverlap) {
      // Built by append: GCC 12's -Wrestrict misfires on chains of operator+.
      std::string value = "[";
      value.append(format_number(r.offset_x_mm)).append(", ").append(format_number(r.offset_y_mm)).append("]");
      std::string message = "the lens grid (rotated ";
      message.append(format_number(r.rotation_deg))
          .append(" degrees) covers ")
          .append(format_number(std::round(overlap * 1000) / 10))
          .append(" % of the panel, less than the 50 % a registration must (a grid beside the panel draws nothing)");
      out.push_back({prefix + "panel_offset_mm", std::move(value), std::move(message)});
    }
  }
  return out;
}

}  // namespace lippmann::render

#include "formats/rig_file.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "common/format.h"
#include "formats/errors.h"
#include "formats/toml_reader.h"

namespace lippmann::formats {
namespace {

// Plausible bounds (a value beyond is a corrupt file, not a rig): a
// baseline, a translation or a depth of more than 10 m, a focal length of
// more than a million pixels.
constexpr double kMaxLengthMm = 10000;
constexpr double kMaxFocalPx = 1e6;

double positive(TomlReader& t, const std::string& key, double value, double max) {
  if (!(value > 0) || !(value <= max))  // also NaN
    t.fail(key, "must be a positive number up to " + common::format_number(max));
  return value;
}

std::array<double, 2> pair_of(TomlReader& t, const std::string& key, std::array<double, 2> fallback) {
  const auto v = t.numbers(key, 2, 2);
  if (!v) return fallback;
  for (double x : *v)
    if (!std::isfinite(x)) t.fail(key, "must be finite numbers");
  return {(*v)[0], (*v)[1]};
}

void read_image_size(TomlReader& t, vision::Rig& rig) {
  if (const auto s = t.integer_pair("image_px")) {
    if ((*s)[0] < 2 || (*s)[1] < 2 || (*s)[0] > 16384 || (*s)[1] > 16384)
      t.fail("image_px", "must be [width, height] between 2 and 16384 pixels");
    rig.width_px = int((*s)[0]);
    rig.height_px = int((*s)[1]);
  }
}

void check_principal(TomlReader& t, const vision::Rig& rig, double cx, double cy) {
  // Written so that NaN fails too.
  if (!(cx >= 0 && cy >= 0 && cx <= rig.width_px - 1 && cy <= rig.height_px - 1))
    t.fail("principal_px", "must lie inside the image (image_px)");
}

vision::CameraIntrinsics read_camera(TomlReader& t, const vision::Rig& rig) {
  vision::CameraIntrinsics k;
  const auto f = t.numbers("focal_px", 2, 2);
  if (!f) t.fail("focal_px", "is required: [fx, fy] in pixels");
  for (double v : *f)
    if (!(v > 0 && v <= kMaxFocalPx)) t.fail("focal_px", "must be positive, up to 1e6 pixels");
  k.fx_px = (*f)[0];
  k.fy_px = (*f)[1];
  const auto c = t.numbers("principal_px", 2, 2);
  if (!c) t.fail("principal_px", "is required: [cx, cy] in pixels");
  k.cx_px = (*c)[0];
  k.cy_px = (*c)[1];
  check_principal(t, rig, k.cx_px, k.cy_px);
  if (const auto d = t.numbers("distortion", 5, 5)) {
    for (int i = 0; i < 5; ++i) {
      if (!std::isfinite((*d)[std::size_t(i)]) || std::abs((*d)[std::size_t(i)]) > 100)
        t.fail("distortion", "must be 5 finite numbers k1, k2, p1, p2, k3 (OpenCV's model)");
      k.distortion[std::size_t(i)] = (*d)[std::size_t(i)];
    }
  }
  t.reject_unknown();
  return k;
}

void read_rig(TomlReader& t, vision::Rig& rig) {
  const std::string model = t.string("model").value_or("convergent");
  read_image_size(t, rig);
  if (model == "convergent") {
    rig.model = vision::Rig::Model::convergent;
    if (auto b = t.number("baseline_mm")) rig.baseline_mm = positive(t, "baseline_mm", *b, kMaxLengthMm);
    if (auto f = t.number("focal_px")) rig.focal_px = positive(t, "focal_px", *f, kMaxFocalPx);
    const auto c = pair_of(t, "principal_px", {(rig.width_px - 1) / 2.0, (rig.height_px - 1) / 2.0});
    rig.cx_px = c[0];
    rig.cy_px = c[1];
    if (t.text("principal_px").empty()) {
      rig.cx_px = (rig.width_px - 1) / 2.0;
      rig.cy_px = (rig.height_px - 1) / 2.0;
    } else {
      check_principal(t, rig, rig.cx_px, rig.cy_px);
    }
    const auto th = pair_of(t, "converge_deg", {5, 5});
    for (double a : th)
      if (!(a > -45 && a < 45)) t.fail("converge_deg", "must be two angles in (-45, 45) degrees");
    rig.theta1_rad = vision::deg_to_rad(th[0]);
    rig.theta2_rad = vision::deg_to_rad(th[1]);
  } else if (model == "calibrated") {
    rig.model = vision::Rig::Model::calibrated;
    auto left = t.table("left");
    auto right = t.table("right");
    if (!left) t.fail("left", "is required for model = \"calibrated\" (a [rig.left] table)");
    if (!right) t.fail("right", "is required for model = \"calibrated\" (a [rig.right] table)");
    rig.camera[0] = read_camera(*left, rig);
    rig.camera[1] = read_camera(*right, rig);
    const auto r = t.numbers("rotation", 9, 9);
    if (!r) t.fail("rotation", "is required: 9 numbers, row-major, x_right = R x_left + T");
    for (int i = 0; i < 9; ++i) rig.rotation.m[std::size_t(i)] = (*r)[std::size_t(i)];
    const vision::Mat3 rtr = vision::transpose(rig.rotation) * rig.rotation;
    double off = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) off = std::max(off, std::abs(rtr(i, j) - (i == j ? 1.0 : 0.0)));
    const vision::Mat3& m = rig.rotation;
    const double det = m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) -
                       m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
                       m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
    if (!(off < 1e-5) || !(det > 0)) t.fail("rotation", "must be a rotation matrix (orthonormal, determinant +1)");
    const auto tr = t.numbers("translation_mm", 3, 3);
    if (!tr) t.fail("translation_mm", "is required: [tx, ty, tz] in mm");
    rig.translation_mm = {(*tr)[0], (*tr)[1], (*tr)[2]};
    if (!(vision::norm(rig.translation_mm) > 1e-6) || !vision::finite(rig.translation_mm) ||
        !(vision::norm(rig.translation_mm) <= kMaxLengthMm))
      t.fail("translation_mm", "must be a finite, nonzero baseline up to 10000 mm");
  } else {
    t.fail("model", R"(must be "convergent" or "calibrated")");
  }
  t.reject_unknown();
}

void read_skin(TomlReader& t, vision::SkinParams& s) {
  read_skin_box(t, s);
  if (auto m = t.integer("median_px")) {
    if (*m < 1 || *m > 15 || *m % 2 == 0) t.fail("median_px", "must be an odd integer 1..15 (1 = no filter)");
    s.median_px = int(*m);
  }
  if (auto a = t.integer("min_area_px")) {
    if (*a < 1 || *a > 100000000) t.fail("min_area_px", "must be a positive integer");
    s.min_area_px = int(*a);
  }
  t.reject_unknown();
}

void read_tracking(TomlReader& t, vision::TrackerConfig& c) {
  if (const auto d = t.numbers("depth_range_mm", 2, 2)) {
    if (!((*d)[0] > 0) || !((*d)[1] > (*d)[0]) || !((*d)[1] <= kMaxLengthMm))
      t.fail("depth_range_mm", "must be [min, max] with 0 < min < max <= 10000 mm");
    c.limits.min_depth_mm = (*d)[0];
    c.limits.max_depth_mm = (*d)[1];
  }
  if (auto v = t.number("max_lateral_mm")) c.limits.max_lateral_mm = positive(t, "max_lateral_mm", *v, kMaxLengthMm);
  if (auto v = t.number("epipolar_gate_px")) c.limits.gate_px = positive(t, "epipolar_gate_px", *v, 16384);
  if (auto v = t.boolean("roi")) c.tip.use_roi = *v;
  if (auto v = t.integer("roi_half_px")) {
    if (*v < 16 || *v > 4096) t.fail("roi_half_px", "must be an integer 16..4096");
    c.tip.roi_half_px = int(*v);
  }
  if (auto v = t.boolean("subpixel")) c.tip.subpixel = *v;
  if (auto v = t.integer("edge_chords")) {
    if (*v != 0 && (*v < 3 || *v > 16)) t.fail("edge_chords", "must be 0 (the contour's centre) or an integer 3..16");
    c.tip.edge_chords = int(*v);
  }
  if (auto v = t.boolean("half_resolution")) c.tip.half_resolution = *v;
  if (auto v = t.integer("max_candidates")) {
    if (*v < 1 || *v > 5) t.fail("max_candidates", "must be an integer 1..5");
    c.tip.max_candidates = int(*v);
  }
  t.reject_unknown();
}

using common::toml_float;

}  // namespace

void read_skin_box(TomlReader& t, vision::SkinParams& s) {
  auto range = [&](const std::string& key, int& lo, int& hi) {
    const auto v = t.numbers(key, 2, 2);
    if (!v) return;
    const double a = (*v)[0], b = (*v)[1];
    if (a != std::floor(a) || b != std::floor(b) || a < 0 || b > 255 || a > b)
      t.fail(key, "must be [min, max], integers 0..255 with min <= max");
    lo = int(a);
    hi = int(b);
  };
  range("cb", s.cb_min, s.cb_max);
  range("cr", s.cr_min, s.cr_max);
}

RigFile load_rig_file(const std::filesystem::path& file) {
  const toml::table table = parse_toml_file(file);
  TomlReader root(table, file);
  RigFile out;
  auto rig = root.table("rig");
  if (!rig) root.fail("rig", R"(is required: a [rig] table (model = "convergent" or "calibrated"))");
  read_rig(*rig, out.rig);
  if (auto skin = root.table("skin")) read_skin(*skin, out.tracker.skin);
  if (auto tracking = root.table("tracking")) read_tracking(*tracking, out.tracker);
  root.reject_unknown();
  return out;
}

std::string rig_file_text(const vision::Rig& rig, const std::string& comment, const vision::TrackerConfig* tracker) {
  std::ostringstream s;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) s << "# " << line << "\n";
  s << "[rig]\n";
  if (rig.model == vision::Rig::Model::convergent) {
    s << "model = \"convergent\"\n"
      << "baseline_mm = " << toml_float(rig.baseline_mm) << "\n"
      << "focal_px = " << toml_float(rig.focal_px) << "\n"
      << "principal_px = [" << toml_float(rig.cx_px) << ", " << toml_float(rig.cy_px) << "]\n"
      << "converge_deg = [" << toml_float(rig.theta1_rad * 180 / vision::kPi) << ", "
      << toml_float(rig.theta2_rad * 180 / vision::kPi) << "]\n"
      << "image_px = [" << rig.width_px << ", " << rig.height_px << "]\n";
  } else {
    s << "model = \"calibrated\"\n"
      << "image_px = [" << rig.width_px << ", " << rig.height_px << "]\n"
      << "# x_right = rotation * x_left + translation_mm (OpenCV camera axes: x right, y down, z forward)\n"
      << "rotation = [";
    for (int i = 0; i < 9; ++i) s << (i ? ", " : "") << toml_float(rig.rotation.m[std::size_t(i)]);
    s << "]\ntranslation_mm = [" << toml_float(rig.translation_mm.x) << ", " << toml_float(rig.translation_mm.y) << ", "
      << toml_float(rig.translation_mm.z) << "]\n";
    const char* names[2] = {"left", "right"};
    for (int c = 0; c < 2; ++c) {
      const vision::CameraIntrinsics& k = rig.camera[std::size_t(c)];
      s << "\n[rig." << names[c] << "]\n"
        << "focal_px = [" << toml_float(k.fx_px) << ", " << toml_float(k.fy_px) << "]\n"
        << "principal_px = [" << toml_float(k.cx_px) << ", " << toml_float(k.cy_px) << "]\n"
        << "distortion = [";
      for (int i = 0; i < 5; ++i) s << (i ? ", " : "") << toml_float(k.distortion[std::size_t(i)]);
      s << "]  # k1, k2, p1, p2, k3\n";
    }
  }
  if (tracker) {
    const vision::SkinParams& k = tracker->skin;
    s << "\n[skin]\ncb = [" << k.cb_min << ", " << k.cb_max << "]\ncr = [" << k.cr_min << ", " << k.cr_max
      << "]\nmedian_px = " << k.median_px << "\nmin_area_px = " << k.min_area_px << "\n";
  }
  return s.str();
}

void save_rig_file(const std::filesystem::path& file, const vision::Rig& rig, const std::string& comment) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file);
  out << rig_file_text(rig, comment);
  if (!out) throw std::runtime_error(file.string() + ": cannot write the rig file");
}

}  // namespace lippmann::formats

// Triangulation: known points projected and triangulated back, and the hard
// cases of the issue (parallel rigs, strong convergence, near the baseline,
// very far, x1 ~ x2, wrong-sign disparities): a number or a status, never NaN.

#include "vision/triangulate.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

using namespace lippmann::vision;

namespace {

Rig convergent(double b, double f, double t1_deg, double t2_deg) {
  Rig r;
  r.baseline_mm = b;
  r.focal_px = f;
  r.theta1_rad = deg_to_rad(t1_deg);
  r.theta2_rad = deg_to_rad(t2_deg);
  return r;
}

void expect_sane(const Triangulation& t) {
  EXPECT_TRUE(std::isfinite(t.epipolar_error_px));
  EXPECT_TRUE(std::isfinite(t.depth1_mm));
  EXPECT_TRUE(std::isfinite(t.depth2_mm));
  EXPECT_EQ(t.point_mm.has_value(), t.status == TriangulationStatus::ok);
  if (t.point_mm) {
    EXPECT_TRUE(finite(*t.point_mm));
  }
}

TriangulationLimits wide_open() {
  TriangulationLimits l;
  l.min_depth_mm = 1e-3;
  l.max_depth_mm = 1e9;
  l.max_lateral_mm = 1e9;
  return l;
}

}  // namespace

TEST(Triangulate, ParallelRigReducesToTheTextbookForm) {
  // docs/geometry.md's check: at t1 = t2 = 0, X = b x1/(x1-x2), Y = b f/(x1-x2), Z = b z1/(x1-x2).
  const Rig rig = convergent(100, 554, 0, 0);
  const double x1 = 80, x2 = -60, z = 25;
  const Triangulation t = triangulate_convergent(rig, {x1 + rig.cx_px, rig.cy_px - z}, {x2 + rig.cx_px, rig.cy_px - z});
  ASSERT_EQ(t.status, TriangulationStatus::ok);
  EXPECT_NEAR(t.point_mm->x, 100 * x1 / (x1 - x2), 1e-9);
  EXPECT_NEAR(t.point_mm->y, 100 * 554 / (x1 - x2), 1e-9);
  EXPECT_NEAR(t.point_mm->z, 100 * z / (x1 - x2), 1e-9);
}

TEST(Triangulate, PrintedEquationsThreeAndFourFailTheParallelCheck) {
  // The paper's printed eq. 4: Y = b(-x1 cos t1 + f sin t1)(x2 cos t2 + f sin t2)/T, at t = 0:
  // Y = -b x1 x2 / (f (x1 - x2)), not b f / (x1 - x2). Kept as a record of why the forms were re-derived.
  const double b = 100, f = 554, x1 = 80, x2 = -60;
  const double T = f * (x1 - x2);
  const double printed_y = b * (-x1) * x2 / T;
  const double correct_y = b * f / (x1 - x2);
  EXPECT_GT(std::abs(printed_y - correct_y), 100.0);
  const Rig rig = convergent(b, f, 0, 0);
  const auto t = triangulate_convergent(rig, {x1 + rig.cx_px, rig.cy_px}, {x2 + rig.cx_px, rig.cy_px});
  EXPECT_NEAR(t.point_mm->y, correct_y, 1e-9);
}

RC_GTEST_PROP(Triangulate, RandomPointsAndRigsComeBack, ()) {
  const double b = *rc::gen::inRange(20, 400);
  const double f = *rc::gen::inRange(200, 2000);
  const double t1 = *rc::gen::inRange(-5, 31), t2 = *rc::gen::inRange(-5, 31);  // up to strong convergence
  const Rig rig = convergent(b, f, t1, t2);
  const Vec3 p{*rc::gen::inRange(-300, 400) * 1.0, *rc::gen::inRange(100, 3000) * 1.0,
               *rc::gen::inRange(-300, 300) * 1.0};
  const auto a = project(rig, 0, p), c = project(rig, 1, p);
  RC_PRE(a.has_value() && c.has_value());
  for (const Triangulation& t :
       {triangulate_convergent(rig, *a, *c, wide_open()), triangulate_rays(rig, *a, *c, wide_open()),
        triangulate_rays(to_calibrated(rig), *a, *c, wide_open())}) {
    RC_ASSERT(t.status == TriangulationStatus::ok);
    RC_ASSERT(norm(*t.point_mm - p) < 1e-6);
  }
}

RC_GTEST_PROP(Triangulate, CalibratedWithDistortionComesBack, ()) {
  const Rig base = convergent(*rc::gen::inRange(40, 200), *rc::gen::inRange(400, 900), *rc::gen::inRange(0, 15),
                              *rc::gen::inRange(0, 15));
  const Rig rig = to_calibrated(base, {*rc::gen::inRange(-20, 20) / 100.0, *rc::gen::inRange(-5, 5) / 100.0,
                                       *rc::gen::inRange(-10, 10) / 10000.0, *rc::gen::inRange(-10, 10) / 10000.0, 0});
  const Vec3 p{*rc::gen::inRange(-100, 200) * 1.0, *rc::gen::inRange(250, 1500) * 1.0,
               *rc::gen::inRange(-150, 150) * 1.0};
  const auto a = project(rig, 0, p), c = project(rig, 1, p);
  RC_PRE(a.has_value() && c.has_value());
  RC_PRE(a->x > 0 && a->x < 640 && a->y > 0 && a->y < 480 && c->x > 0 && c->x < 640 && c->y > 0 && c->y < 480);
  const Triangulation t = triangulate(rig, *a, *c, wide_open());
  RC_ASSERT(t.status == TriangulationStatus::ok);
  RC_ASSERT(norm(*t.point_mm - p) < 1e-6);
}

RC_GTEST_PROP(Triangulate, AnyPixelsGiveANumberOrAStatus, ()) {
  // Random pixels anywhere (including x1 ~ x2, wrong-sign disparity, far off
  // the image) on random rigs from parallel to strongly convergent.
  const Rig rig = convergent(*rc::gen::inRange(1, 500), *rc::gen::inRange(50, 3000), *rc::gen::inRange(0, 31),
                             *rc::gen::inRange(0, 31));
  const double x1 = *rc::gen::inRange(-100000, 100000) / 10.0;
  const double dx = *rc::gen::element(0.0, 1e-12, -1e-9, 1e-6, 0.5, -0.5, 3.0, -40.0, 1e5);
  const double y1 = *rc::gen::inRange(-5000, 5000) / 10.0, y2 = *rc::gen::inRange(-5000, 5000) / 10.0;
  for (const Rig& r : {rig, to_calibrated(rig)})
    for (const Triangulation& t :
         {triangulate(r, {x1, y1}, {x1 + dx, y2}), triangulate_rays(r, {x1, y1}, {x1 + dx, y2})}) {
      RC_ASSERT(std::isfinite(t.epipolar_error_px));
      RC_ASSERT(std::isfinite(t.depth1_mm) && std::isfinite(t.depth2_mm));
      RC_ASSERT(t.point_mm.has_value() == (t.status == TriangulationStatus::ok));
      if (t.point_mm) RC_ASSERT(finite(*t.point_mm));
    }
}

TEST(Triangulate, ParallelRigAndEqualColumnsAreParallelRays) {
  const Rig rig = convergent(100, 554, 0, 0);
  const auto t = triangulate_convergent(rig, {300, 200}, {300, 200});
  EXPECT_EQ(t.status, TriangulationStatus::parallel_rays);
  expect_sane(t);
  EXPECT_EQ(triangulate_rays(rig, {300, 200}, {300, 200}).status, TriangulationStatus::parallel_rays);
}

TEST(Triangulate, WrongSignDisparityIsBehindTheCamera) {
  const Rig rig = convergent(100, 554, 0, 0);
  const auto t = triangulate_convergent(rig, {300, 200}, {340, 200});  // x1 < x2 on a parallel rig
  EXPECT_EQ(t.status, TriangulationStatus::behind_camera);
  expect_sane(t);
  EXPECT_EQ(triangulate_rays(rig, {300, 200}, {340, 200}).status, TriangulationStatus::behind_camera);
}

TEST(Triangulate, StrongConvergenceBehindTheCrossing) {
  // 30 degrees each: the optical axes cross at Y = 50 / tan 30 = 86.6 mm.
  const Rig rig = convergent(100, 554, 30, 30);
  for (const Vec3 p : {Vec3{50, 86.6, 0}, Vec3{50, 60, 10}, Vec3{-20, 300, -40}, Vec3{50, 2500, 0}}) {
    const auto a = project(rig, 0, p), c = project(rig, 1, p);
    ASSERT_TRUE(a && c);
    const auto t = triangulate_convergent(rig, *a, *c, wide_open());
    ASSERT_EQ(t.status, TriangulationStatus::ok);
    EXPECT_LT(norm(*t.point_mm - p), 1e-6);
  }
}

TEST(Triangulate, NearTheBaselineAndVeryFar) {
  const Rig rig = convergent(100, 554, 5, 5);
  for (const Vec3 p : {Vec3{50, 1.0, 0}, Vec3{50, 1e-3, 0}, Vec3{30, 0.5, 0.1}, Vec3{50, 1e7, 10}, Vec3{50, 1e12, 0}}) {
    const auto a = project(rig, 0, p), c = project(rig, 1, p);
    ASSERT_TRUE(a && c);
    const auto t = triangulate_convergent(rig, *a, *c, wide_open());
    expect_sane(t);
    if (t.status == TriangulationStatus::ok) {
      EXPECT_LT(norm(*t.point_mm - p) / norm(p), 1e-6);
    }
  }
  // The default working volume rejects the far point with a status.
  const auto a = project(rig, 0, {50, 1e7, 0}), c = project(rig, 1, {50, 1e7, 0});
  EXPECT_EQ(triangulate_convergent(rig, *a, *c).status, TriangulationStatus::outside_volume);
}

TEST(Triangulate, EpipolarGateRejectsRowMismatch) {
  const Rig rig = convergent(100, 554, 5, 5);
  const Vec3 p{40, 450, 30};
  auto a = *project(rig, 0, p), c = *project(rig, 1, p);
  EXPECT_EQ(triangulate(rig, a, c).status, TriangulationStatus::ok);
  c.y += 30;  // 30 rows apart: not the same point
  const auto t = triangulate(rig, a, c);
  EXPECT_EQ(t.status, TriangulationStatus::epipolar_mismatch);
  EXPECT_GT(t.epipolar_error_px, 20);
  EXPECT_EQ(triangulate_rays(rig, a, c).status, TriangulationStatus::epipolar_mismatch);
}

TEST(Triangulate, NonFiniteInputIsInvalid) {
  const Rig rig;
  const double nan = std::nan("");
  EXPECT_EQ(triangulate(rig, {nan, 1}, {2, 3}).status, TriangulationStatus::invalid_input);
  EXPECT_EQ(triangulate_rays(rig, {1, 1}, {INFINITY, 3}).status, TriangulationStatus::invalid_input);
}

TEST(Rig, CalibratedDescriptionProjectsLikeTheConvergentOne) {
  const Rig rig = convergent(100, 554, 5, 5);
  const Rig cal = to_calibrated(rig);
  for (const Vec3 p : {Vec3{0, 400, 0}, Vec3{120, 300, -50}, Vec3{-80, 900, 100}})
    for (int c = 0; c < 2; ++c) {
      const auto a = project(rig, c, p), b = project(cal, c, p);
      ASSERT_TRUE(a && b);
      EXPECT_NEAR(a->x, b->x, 1e-9);
      EXPECT_NEAR(a->y, b->y, 1e-9);
    }
}

TEST(Rig, ProjectionMatchesGeometryNotes) {
  // docs/geometry.md: x = col - cx = f (Q.right)/(Q.forward), z = cy - row = f (Q.up)/(Q.forward).
  const Rig rig = convergent(100, 554, 5, 7);
  const Vec3 p{30, 500, 40};
  const double t2 = deg_to_rad(7);
  const Vec3 q = p - Vec3{100, 0, 0};
  const Vec3 right{std::cos(t2), std::sin(t2), 0}, fwd{-std::sin(t2), std::cos(t2), 0};
  const auto px = project(rig, 1, p);
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x - rig.cx_px, 554 * dot(q, right) / dot(q, fwd), 1e-9);
  EXPECT_NEAR(rig.cy_px - px->y, 554 * q.z / dot(q, fwd), 1e-9);
}

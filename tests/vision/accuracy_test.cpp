// Accuracy on synthetic stereo sets with exact ground truth (the same data as
// `lippmann synth --set S --path random --frames 40 --seed 11`). Thresholds
// come from what was measured (docs/vision.md) and from the depth-error
// formula dZ = Z^2 / (f b) * d(disparity).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

#include "service/thread_pool.h"
#include "synth/sets.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

struct Stats {
  int frames = 0, ok = 0;
  std::vector<double> err3, err2, residual3, residual2;
  Vec3 bias_mm{0, 0, 0};        // mean of (silhouette tip - 3D tip)
  Vec3 mean_error_mm{0, 0, 0};  // mean of (tracked - 3D tip)
};

double pct(std::vector<double> v, double q) {
  if (v.empty()) return 1e9;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(std::lround(q * double(v.size() - 1))))];
}

// What a silhouette tracker can see. Each camera sees the finger's round end
// (a sphere of radius r about E = tip - r d) from its own side: the extremity
// of its silhouette is the projection of a point on the sphere's rim for that
// camera, not of the 3D tip. Triangulating the two rim extremities gives the
// "silhouette tip"; its offset from the 3D tip is the systematic bias. Found
// numerically: sample each camera's rim circle, keep the point farthest along
// the finger's image direction, triangulate.
std::optional<Vec3> silhouette_tip(const Rig& rig, const synth::HandPose& pose, Vec2 apex_px[2]) {
  const Vec3 d = normalized(pose.direction);
  const double r = pose.finger_radius_mm;
  const Vec3 centre = pose.tip_mm - r * d;
  for (int c = 0; c < 2; ++c) {
    const CameraPose cam = camera_pose(rig, c);
    const Vec3 to = centre - cam.center_mm;
    const double dist2 = dot(to, to);
    const Vec3 rim_centre = cam.center_mm + (1 - r * r / dist2) * to;
    const double rim_radius = r * std::sqrt(1 - r * r / dist2);
    const Vec3 w = normalized(to);
    const Vec3 a = normalized(cross(w, std::abs(w.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0})), b = cross(w, a);
    const auto pc = project(cam, centre), pk = project(cam, centre - 30.0 * d);
    if (!pc || !pk) return std::nullopt;
    const Vec2 u = (1.0 / norm(*pc - *pk)) * (*pc - *pk);
    double best = -1e300;
    for (int i = 0; i < 3600; ++i) {
      const double phi = 2 * kPi * i / 3600;
      const auto px = project(cam, rim_centre + rim_radius * (std::cos(phi) * a + std::sin(phi) * b));
      if (px && dot(*px - *pc, u) > best) {
        best = dot(*px - *pc, u);
        apex_px[c] = *px;
      }
    }
  }
  return triangulate(rig, apex_px[0], apex_px[1]).point_mm;
}

Stats run_set(const Rig& rig, synth::SynthSet set, synth::SynthPath path, bool roi, lippmann::service::ThreadPool& pool,
              int frames = 40) {
  // The camera sees the room for a few frames before the hand comes (the
  // background model learns it, TrackStatus::learning); those are not counted.
  TrackerConfig cfg;
  synth::RoomOptions room;
  room.hand_free_frames = cfg.background.min_learned_frames;
  const auto seq = synth::synth_sequence(rig, set, path, frames + room.hand_free_frames, 11, room);
  cfg.tip.use_roi = roi;
  StereoTracker tracker(rig, cfg);
  Stats s;
  for (const synth::SynthSample& sample : seq) {
    const synth::StereoFrame f = synth::render_stereo(rig, sample.pose, sample.effects, pool.parallel_for());
    const StereoResult r = tracker.track(f.image[0].view(), f.image[1].view());
    if (!f.hand) continue;
    ++s.frames;
    if (r.status != TrackStatus::ok) continue;
    ++s.ok;
    const Vec3 e = *r.tip_mm - f.tip_mm;
    s.err3.push_back(norm(e));
    s.err2.push_back(norm(*r.left_px - *f.tip_px[0]));
    s.err2.push_back(norm(*r.right_px - *f.tip_px[1]));
    Vec2 apex[2];
    const auto sil = silhouette_tip(rig, sample.pose, apex);
    if (sil) {
      s.residual3.push_back(norm(*r.tip_mm - *sil));
      s.residual2.push_back(norm(*r.left_px - apex[0]));
      s.residual2.push_back(norm(*r.right_px - apex[1]));
      s.bias_mm = s.bias_mm + (*sil - f.tip_mm);
    }
    s.mean_error_mm = s.mean_error_mm + e;
  }
  s.bias_mm = (1.0 / double(std::max<std::size_t>(1, s.residual3.size()))) * s.bias_mm;
  s.mean_error_mm = (1.0 / std::max(1, s.ok)) * s.mean_error_mm;
  return s;
}

void check(const char* name, const Stats& s, const Rig& rig) {
  const double rate = double(s.ok) / s.frames;
  const double m3 = pct(s.err3, 0.5), p3 = pct(s.err3, 0.9), m2 = pct(s.err2, 0.5), p2 = pct(s.err2, 0.9);
  std::cout << name << ": detection " << rate << ", 3D median " << m3 << " p90 " << p3 << " mm, 2D median " << m2
            << " p90 " << p2 << " px\n  against the silhouette tip: 3D median " << pct(s.residual3, 0.5) << " p90 "
            << pct(s.residual3, 0.9) << " mm, 2D median " << pct(s.residual2, 0.5) << " p90 " << pct(s.residual2, 0.9)
            << " px\n  mean error (X, Y, Z) " << s.mean_error_mm.x << " " << s.mean_error_mm.y << " "
            << s.mean_error_mm.z << " mm; silhouette bias " << s.bias_mm.x << " " << s.bias_mm.y << " " << s.bias_mm.z
            << " mm\n";
  // Measured (docs/vision.md): detection 1.0, 2D median ~0.5 px, p90 ~1.0 px; 3D median ~1.8 mm, p90 ~3.6 mm.
  EXPECT_GE(rate, 0.95) << name;
  EXPECT_LE(m2, 0.8) << name;
  EXPECT_LE(p2, 1.6) << name;
  // A disparity error of one p90 2D bound at the far end of the sets (Z = 560 mm):
  // dZ = Z^2 / (f b) * 1.6 px = 9.1 mm. The median must do much better.
  const double z_max = 560, dz = z_max * z_max / (rig.focal_px * rig.baseline_mm) * 1.6;
  EXPECT_LE(p3, dz) << name;
  EXPECT_LE(m3, 3.0) << name;
}

}  // namespace

class Accuracy : public ::testing::Test {
 protected:
  static lippmann::service::ThreadPool& pool() {
    static lippmann::service::ThreadPool p(2);
    return p;
  }
  Rig rig;
};

TEST_F(Accuracy, EasyAndTheSilhouetteBias) {
  const Stats s = run_set(rig, synth::SynthSet::easy, synth::SynthPath::random, false, pool());
  check("easy", s, rig);
  // The tracker's mean error is the silhouette bias (within 1 mm per axis):
  // what is left is detection noise, not a modelling error.
  ASSERT_GE(s.residual3.size(), 36u);
  EXPECT_LT(std::abs(s.mean_error_mm.x - s.bias_mm.x), 1.0);
  EXPECT_LT(std::abs(s.mean_error_mm.y - s.bias_mm.y), 1.0);
  EXPECT_LT(std::abs(s.mean_error_mm.z - s.bias_mm.z), 1.0);
}
TEST_F(Accuracy, Arm) {
  check("arm", run_set(rig, synth::SynthSet::arm, synth::SynthPath::random, false, pool()), rig);
}
TEST_F(Accuracy, Hard) {
  check("hard", run_set(rig, synth::SynthSet::hard, synth::SynthPath::random, false, pool()), rig);
}

TEST_F(Accuracy, RoiOnASweepIsAsAccurate) {
  // A moving hand (20 frames), searched around the last tip.
  const Stats roi = run_set(rig, synth::SynthSet::arm, synth::SynthPath::sweep, true, pool(), 20);
  check("arm sweep, ROI", roi, rig);
}

// The simulated cameras' timing (service/daemon/simulated_timing.h) and the
// two cameras in-process (simulated_stereo.h): stamps that give back the
// exposure's midpoint, the skew and the rates seen by the pairer, a timestamp
// that goes backwards, the truth at a frame's instant where its image shows it.

#include <gtest/gtest.h>
#include <poll.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "common/clock.h"
#include "drivers/stereo_pairer.h"
#include "service/daemon/simulated_stereo.h"
#include "service/daemon/simulated_timing.h"

namespace lippmann::daemon {
namespace {

using vision::Vec3;

constexpr std::int64_t kMs = 1'000'000;

/// A quarter-size rig (160 x 120): the timing tests need frames, not detail,
/// and must keep up on a loaded machine.
vision::Rig small_rig() {
  vision::Rig r;
  r.width_px = 160;
  r.height_px = 120;
  r.focal_px /= 4;
  r.cx_px = 79.5;
  r.cy_px = 59.5;
  return r;
}

/// The simulated user there from the start: every frame shows the hand.
SimulationConfig user_present() {
  SimulationConfig sim;
  sim.arrive_s = 0;
  return sim;
}

/// What a test keeps of a pair (the frames themselves are large).
struct Seen {
  std::uint64_t left_sequence = 0, right_sequence = 0;
  std::int64_t left_mid_ns = 0, right_mid_ns = 0;
  std::int64_t left_period_ns = 0;
  std::uint64_t superseded = 0;
  std::array<SimulatedStereo::ViewTruth, 2> views;
  std::optional<Vec3> truth_mm;
};

/// Polls the source as the loop would until `pairs` pairs (or 10 s).
std::vector<Seen> take_pairs(SimulatedStereo& s, std::size_t pairs) {
  std::vector<Seen> seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (seen.size() < pairs && std::chrono::steady_clock::now() < deadline) {
    pollfd p{s.poll_fds().at(0), POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const SourceEvent ev = s.poll();
    if (ev.kind != SourceEvent::Kind::pair) continue;
    seen.push_back({ev.pair.left.sequence, ev.pair.right.sequence, ev.pair.left.exposure_mid_ns(),
                    ev.pair.right.exposure_mid_ns(), ev.pair.left.frame_period_ns, ev.superseded, s.last_pair_views(),
                    s.truth_display_mm()});
  }
  return seen;
}

// ------------------------------------------------------------------ timing (pure)

TEST(SimulatedTiming, EndOfFrameAndStartOfExposureStampsGiveTheSameMidpoint) {
  for (const double fps : {30.0, 29.97, 15.0, 0.0}) {
    SimulationConfig sim;
    sim.fps = fps;
    const CameraClock soe = camera_timings(sim, 1'000 * kMs)[0];
    CameraClock eof = soe;
    eof.stamps = drivers::TimestampSource::end_of_frame;
    for (std::uint64_t k = 0; k < 5; ++k) {
      const std::int64_t start_ns = fps > 0 ? soe.exposure_start_ns(k) : 1'000 * kMs + std::int64_t(k) * 40 * kMs;
      const FrameTimes a = soe.frame_times(start_ns), b = eof.frame_times(start_ns);
      drivers::Frame fa, fb;
      soe.stamp(fa, a, 0);
      eof.stamp(fb, b, 0);
      EXPECT_EQ(fa.exposure_mid_ns(), a.exposure_mid_ns) << fps << " " << k;
      EXPECT_EQ(fb.exposure_mid_ns(), fa.exposure_mid_ns()) << fps << " " << k;
      EXPECT_EQ(a.exposure_mid_ns, start_ns + 5 * kMs);
      EXPECT_EQ(fa.timestamp_ns, start_ns);                   // UVC: the start of the exposure
      EXPECT_GE(fb.timestamp_ns, a.exposure_end_ns);          // the last row: after the middle one
      EXPECT_EQ(a.arrival_ns, a.exposure_end_ns + 15 * kMs);  // exposure end + transfer
      EXPECT_GE(b.arrival_ns, b.stamp_ns);                    // never handed over before its stamp
      // A stamp's jitter moves the midpoint the frame reports, not the image.
      drivers::Frame fj;
      soe.stamp(fj, a, 300'000);
      EXPECT_EQ(fj.exposure_mid_ns(), a.exposure_mid_ns + 300'000);
      EXPECT_EQ(fa.frame_period_ns, fps > 0 ? std::llround(1e9 / fps) : 0);
    }
  }
}

TEST(SimulatedTiming, EachCameraKeepsItsOwnClockWithoutDrift) {
  SimulationConfig sim;
  sim.fps = 30;
  sim.fps_right = 29.97;
  sim.skew_ms = 15;
  const auto t = camera_timings(sim, 0);
  EXPECT_EQ(t[0].exposure_start_ns(30), 1000 * kMs);
  EXPECT_EQ(t[1].exposure_start_ns(0), 15 * kMs);
  // 29.97 fps: frame 2997 starts exactly 100 s after frame 0, not drifted by rounding.
  EXPECT_EQ(t[1].exposure_start_ns(2997), 15 * kMs + 100'000 * kMs);
  // The newest frame whose exposure ended: frame 2 ends at 66.7 + 10 ms.
  EXPECT_FALSE(t[0].newest_exposed(9 * kMs));
  EXPECT_EQ(t[0].newest_exposed(10 * kMs), 0u);
  EXPECT_EQ(t[0].newest_exposed(76 * kMs), 1u);
  EXPECT_EQ(t[0].newest_exposed(77 * kMs), 2u);
  EXPECT_EQ(t[0].nearest_frame(-5 * kMs), 0u);
  EXPECT_EQ(t[0].nearest_frame(16 * kMs), 0u);
  EXPECT_EQ(t[0].nearest_frame(17 * kMs), 1u);
  EXPECT_EQ(t[1].nearest_frame(15 * kMs + 100'000 * kMs), 2997u);
}

TEST(SimulatedTiming, ATimestampThatGoesBackwardsGivesABoundedAnswer) {
  // A driver restarted mid-run: the right camera's stamps jump back by 5 s
  // for 20 frames (another epoch), then once by 100 ms (a glitch). The
  // pairer pairs nothing across the jump, holds a bounded queue, counts what
  // it dropped, and pairs again as soon as the stamps agree.
  SimulationConfig sim;
  const auto t = camera_timings(sim, 0);
  drivers::StereoPairer pairer(20 * kMs);
  std::vector<drivers::StereoPair> pairs;
  for (std::uint64_t k = 0; k < 100; ++k) {
    std::int64_t right_jump_ns = 0;
    if (k >= 40 && k < 60) right_jump_ns = -5'000 * kMs;
    if (k == 75) right_jump_ns = -100 * kMs;
    for (int c = 0; c < 2; ++c) {
      const FrameTimes ft = t[std::size_t(c)].frame_times(t[std::size_t(c)].exposure_start_ns(k));
      drivers::Frame f;
      f.sequence = k;
      t[std::size_t(c)].stamp(f, ft, c == 1 ? right_jump_ns : 0);
      if (c == 0)
        pairer.push_left(std::move(f));
      else
        pairer.push_right(std::move(f));
    }
    while (auto p = pairer.pop()) pairs.push_back(std::move(*p));
  }
  const drivers::PairingStats s = pairer.stats();
  EXPECT_LE(s.max_abs_skew_ns, 20 * kMs);
  for (const auto& p : pairs) {
    EXPECT_LE(std::llabs(p.skew_ns()), 20 * kMs);
    EXPECT_EQ(p.left.sequence, p.right.sequence);
    EXPECT_FALSE(p.right.sequence >= 40 && p.right.sequence < 60) << "paired across the jump";
  }
  EXPECT_GE(s.pairs, 100u - 20u - 2u);  // all but the jumped frames and the glitch
  EXPECT_GE(s.dropped_right, 20u);
  EXPECT_GE(s.dropped_left, 20u);
  bool paired_after = false;
  for (const auto& p : pairs) paired_after = paired_after || p.left.sequence == 60 || p.left.sequence == 61;
  EXPECT_TRUE(paired_after) << "pairs again once the stamps agree";
}

// ------------------------------------------------------------------ the two cameras in-process

TEST(SimulatedCameras, ARightCameraSkewedBy15MsPairsAt15MsInThePairersStatistics) {
  SimulationConfig sim = user_present();
  sim.skew_ms = 15;
  SimulatedStereo cams(sim, 20, small_rig(), common::monotonic_now_ns());
  const std::vector<Seen> seen = take_pairs(cams, 20);
  ASSERT_EQ(seen.size(), 20u);
  for (const Seen& s : seen) {
    // 15 ms and the two stamps' jitter (0.5 ms sigma each).
    EXPECT_NEAR(double(s.right_mid_ns - s.left_mid_ns) / kMs, 15, 3);
    EXPECT_EQ(s.views[1].exposure_mid_ns - s.views[0].exposure_mid_ns, 15 * kMs);  // the images: exactly
    EXPECT_EQ(s.left_period_ns, std::llround(1e9 / 30));
  }
  const drivers::PairingStats stats = cams.pairing().value_or(drivers::PairingStats{});
  EXPECT_GE(stats.pairs, 20u);
  EXPECT_NEAR(double(stats.median_abs_skew_ns) / kMs, 15, 1.5);
  EXPECT_LE(stats.max_abs_skew_ns, 20 * kMs);
}

TEST(SimulatedCameras, A15FpsCameraBeside30PairsEveryRightFrameAndDropsEveryOtherLeft) {
  SimulationConfig sim = user_present();
  sim.fps_right = 15;
  SimulatedStereo cams(sim, 20, small_rig(), common::monotonic_now_ns());
  const std::vector<Seen> seen = take_pairs(cams, 12);
  // Every right frame has a partner; one left frame in two has none (the
  // newest may still be waiting for one). The unpaired left frames are the
  // pairer's drops, or, on a machine too slow to render both at their rates
  // (qemu-user beside other tests), frames the camera thread skipped to catch
  // up (never rendered, so never dropped): the pairs' sequences below say
  // which frames were paired either way.
  const drivers::PairingStats stats = cams.pairing().value_or(drivers::PairingStats{});
  EXPECT_LE(stats.dropped_right, 1u);
  EXPECT_LE(stats.dropped_left, stats.pairs + 2);
  ASSERT_EQ(seen.size(), 12u);
  for (const Seen& s : seen) EXPECT_EQ(s.left_sequence, 2 * s.right_sequence);  // the same instants
  std::size_t consecutive = 0;
  for (std::size_t i = 1; i < seen.size(); ++i) consecutive += seen[i].right_sequence == seen[i - 1].right_sequence + 1;
  EXPECT_GE(consecutive, seen.size() - 3) << "every right frame is paired";
}

TEST(SimulatedCameras, TheTruthAtAFramesInstantIsWhereItsImageShowsTheFingertip) {
  // Fast (313 mm/s), so that an image rendered 20 ms off would be 6 mm and
  // 7 px off; no jitter, so that the frames report their true midpoints.
  SimulationConfig sim = user_present();
  sim.period_s = 0.5;
  sim.jitter_ms = 0;
  sim.skew_ms = 7;
  const vision::Rig rig;  // full size: a pixel is 0.85 mm at the hand
  const std::int64_t start_ns = common::monotonic_now_ns();
  SimulatedStereo cams(sim, 20, rig, start_ns);
  const std::vector<Seen> seen = take_pairs(cams, 5);
  ASSERT_EQ(seen.size(), 5u);
  for (const Seen& s : seen) {
    EXPECT_EQ(s.views[0].exposure_mid_ns, s.left_mid_ns);
    EXPECT_EQ(s.views[1].exposure_mid_ns, s.right_mid_ns);
    for (std::size_t c = 0; c < 2; ++c) {
      const std::int64_t mid_ns = s.views[c].exposure_mid_ns;
      const auto truth = cams.truth_at(mid_ns);
      const auto path = simulated_tip_display(sim, double(mid_ns - start_ns) * 1e-9);
      ASSERT_TRUE(truth && path);
      EXPECT_EQ(vision::norm(*truth - *path), 0.0);
      const auto px = vision::project(rig, int(c), cams.mount().inverse(*truth));
      ASSERT_TRUE(px && s.views[c].tip_px);
      EXPECT_LT(vision::norm(*px - *s.views[c].tip_px), 1.0) << "camera " << c;
      // The test can tell: 20 ms earlier the fingertip projects pixels away.
      const auto before = vision::project(rig, int(c), cams.mount().inverse(*cams.truth_at(mid_ns - 20 * kMs)));
      EXPECT_GT(vision::norm(*before - *s.views[c].tip_px), 3.0);
    }
    // The pair's truth is at the middle of its views' instants, the tip's (StereoResult::tip_time_ns).
    ASSERT_TRUE(s.truth_mm);
    EXPECT_EQ(vision::norm(*s.truth_mm - *cams.truth_at(s.left_mid_ns + (s.right_mid_ns - s.left_mid_ns) / 2)), 0.0);
  }
}

// What the webcam's wire did to the colour reaches the daemon's pair, as a
// V4L2 MJPEG camera's decode marks it: the tracker's cue for luma edges.
TEST(SimulatedCameras, AnMjpegWebcamsFramesSayTheirChromaIsLossy) {
  for (const char* camera : {"webcam-mjpeg", "webcam-yuyv", "clean"}) {
    SimulationConfig sim = user_present();
    sim.camera = camera;
    SimulatedStereo cams(sim, 20, small_rig(), common::monotonic_now_ns());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    std::optional<drivers::StereoPair> pair;
    while (!pair && std::chrono::steady_clock::now() < deadline) {
      pollfd p{cams.poll_fds().at(0), POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      SourceEvent ev = cams.poll();
      if (ev.kind == SourceEvent::Kind::pair) pair = std::move(ev.pair);
    }
    ASSERT_TRUE(pair) << camera;
    const PairViews v = pair_views(*pair);
    const common::ChromaFidelity want = std::string(camera) == "webcam-mjpeg"  ? common::ChromaFidelity::lossy
                                        : std::string(camera) == "webcam-yuyv" ? common::ChromaFidelity::half_width
                                                                               : common::ChromaFidelity::full;
    EXPECT_EQ(v.left.chroma, want) << camera;
    EXPECT_EQ(v.right.chroma, want) << camera;
  }
}

TEST(SimulatedCameras, AMarkerShownHoldsTheFingerFromThatInstantOn) {
  SimulationConfig sim = user_present();
  SimulatedStereo cams(sim, 20, small_rig(), common::monotonic_now_ns());
  const std::int64_t before_ns = common::monotonic_now_ns();
  const Vec3 marker{30, -20, 12};
  cams.marker_shown(marker);
  const std::int64_t after_ns = common::monotonic_now_ns();
  EXPECT_GT(vision::norm(*cams.truth_at(before_ns) - marker), 1.0);  // the path, before
  EXPECT_EQ(*cams.truth_at(after_ns), marker);
  const std::vector<Seen> seen = take_pairs(cams, 8);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(*seen.back().truth_mm, marker);
  cams.marker_shown(std::nullopt);
  EXPECT_GT(vision::norm(*cams.truth_at(common::monotonic_now_ns()) - marker), 1.0);
  EXPECT_EQ(*cams.truth_at(after_ns), marker);  // the history stays
}

TEST(SimulatedCameras, CamerasFasterThanTheirRenderingSkipFramesTogetherAndStillPair) {
  // 120 fps at full size: one view takes longer than a period, so frames are
  // lost; both cameras lose them together, as one camera's frames alone
  // would never find a partner again.
  SimulationConfig sim = user_present();
  sim.fps = 120;
  sim.exposure_ms = 5;
  SimulatedStereo cams(sim, 20, vision::Rig{}, common::monotonic_now_ns());
  const std::vector<Seen> seen = take_pairs(cams, 10);
  ASSERT_EQ(seen.size(), 10u);
  bool skipped = false;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_LE(std::llabs(seen[i].left_mid_ns - seen[i].right_mid_ns), 5 * kMs);
    if (i > 0) skipped = skipped || seen[i].left_sequence > seen[i - 1].left_sequence + 1;
  }
  EXPECT_TRUE(skipped) << "rendering kept up with 120 fps: the test shows nothing";
  const drivers::PairingStats stats = cams.pairing().value_or(drivers::PairingStats{});
  EXPECT_LE(stats.dropped_left + stats.dropped_right, stats.pairs);
}

TEST(SimulatedCameras, FreeRunningCamerasDeliverAsFastAsTheyRender) {
  SimulationConfig sim;
  sim.fps = 0;
  sim.arrive_s = 0;
  SimulatedStereo cams(sim, 20, small_rig(), common::monotonic_now_ns());
  // A free-running camera never paces itself: no frame is lost, and ten
  // pairs come sooner than a 5 fps camera could give them (nine periods,
  // 1.8 s). The bound is five times what one pair costs under qemu-user on
  // a loaded 2-core machine (about 35 ms), so only a camera that waits for
  // a clock fails it; a 30 fps bound failed there once.
  constexpr std::size_t kPairs = 10;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Seen> seen = take_pairs(cams, kPairs);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(seen.size(), kPairs);
  EXPECT_LT(s, double(kPairs - 1) / 5.0) << "as slow as a 5 fps camera";
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].left_sequence, seen[i].right_sequence);
    EXPECT_EQ(seen[i].left_period_ns, 0);  // no frame period to report
    if (i > 0) {
      EXPECT_EQ(seen[i].left_sequence, seen[i - 1].left_sequence + 1) << "a frame was lost";
    }
  }
}

}  // namespace
}  // namespace lippmann::daemon

// The tip through a webcam's compression and motion blur (issue 22): the
// synthetic sets tracked on colour alone (no room model), clean, through
// MJPEG (libjpeg-turbo, 4:2:0, 8 x 8 blocks) at quality 55 and 85, and with
// a motion blur along a direction of its own per frame, on chroma and on
// luma edges and on the default, automatic, which picks per view from what
// the wire did to its colour (FingertipParams::edge_signal; a view decoded
// from MJPEG is marked lossy, DecodedImage::view). The figures are 3D errors
// against the exact tip. The tests hold, on the easy set and a seed the eval
// does not use, luma edges through MJPEG q55 to 0.6 of the chroma edges'
// median and 2 x the clean one (the 1.2 x is not reached:
// docs/vision.md, "Through MJPEG and motion blur"), and the default edges to
// the same through MJPEG and to chroma's figures on the clean frames.
//
// LIPPMANN_CODEC_EVAL=1 prints the full table (easy, arm and hard; seeds 11
// and 23; blur 2, 4 and 8 px; 40 frames each) instead:
//   LIPPMANN_CODEC_EVAL=1 build/tests/vision/vision_codec_test

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "drivers/mjpeg_decoder.h"
#include "service/thread_pool.h"
#include "synth/sets.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;
namespace drivers = lippmann::drivers;

namespace {

double pct(std::vector<double> v, double q) {
  if (v.empty()) return 1e9;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(std::lround(q * double(v.size() - 1))))];
}

// What one camera effect does to an image the renderer drew.
struct Condition {
  std::string name;
  int jpeg_quality = 0;  ///< 0: none
  double blur_px = 0;
};

drivers::DecodedImage through_jpeg(const BgrImage& img, int quality) {
  const std::vector<std::uint8_t> jpeg = drivers::encode_jpeg_bgr(img.pixels.data(), img.width, img.height, quality);
  drivers::DecodedImage d;
  std::string error;
  if (!drivers::decode_mjpeg(jpeg.data(), jpeg.size(), d, error, img.width, img.height)) return {};
  return d;
}

struct Result {
  int frames = 0, ok = 0;
  std::vector<double> err3;
  double median() const { return pct(err3, 0.5); }
  double p90() const { return pct(err3, 0.9); }
  double detection() const { return frames ? double(ok) / frames : 0; }
};

Result run(const Rig& rig, synth::SynthSet set, std::uint32_t seed, int frames, const Condition& cond,
           EdgeSignal signal, lippmann::service::ThreadPool& pool) {
  TrackerConfig cfg;
  cfg.background.enabled = false;  // colour alone: what the tip refinement does, not the room model
  cfg.tip.use_roi = false;
  cfg.tip.edge_signal = signal;
  StereoTracker tracker(rig, cfg);
  Result res;
  const auto seq = synth::synth_sequence(rig, set, synth::SynthPath::random, frames, seed);
  int k = 0;
  for (synth::SynthSample sample : seq) {
    if (cond.blur_px > 0) {
      // Random poses have no motion of their own: a direction per frame,
      // spread over the half circle (the finger's axis among them).
      const double a = kPi * double((k * 7) % 12) / 12.0;
      sample.effects.motion_blur_px = cond.blur_px;
      sample.effects.motion_dir = {std::cos(a), std::sin(a)};
    }
    ++k;
    synth::StereoFrame f = synth::render_stereo(rig, sample.pose, sample.effects, pool.parallel_for());
    // Through the codec the views are the decoder's, marked lossy as the driver's are.
    std::array<drivers::DecodedImage, 2> decoded;
    std::array<ImageView, 2> view{f.image[0].view(), f.image[1].view()};
    if (cond.jpeg_quality > 0)
      for (std::size_t c = 0; c < 2; ++c) {
        decoded[c] = through_jpeg(f.image[c], cond.jpeg_quality);
        view[c] = decoded[c].view();
      }
    const StereoResult r = tracker.track(view[0], view[1]);
    if (!f.hand) continue;
    ++res.frames;
    if (r.status != TrackStatus::ok) continue;
    ++res.ok;
    res.err3.push_back(norm(*r.tip_mm - f.tip_mm));
  }
  return res;
}

lippmann::service::ThreadPool& pool() {
  static lippmann::service::ThreadPool p(2);
  return p;
}

const char* name(EdgeSignal s) {
  return s == EdgeSignal::luma ? "luma" : s == EdgeSignal::chroma ? "chroma" : "auto";
}

void print(const char* set, std::uint32_t seed, const Condition& c, EdgeSignal signal, const Result& r,
           const Result& clean) {
  std::printf("%-5s seed %2u %-10s %-6s detection %.3f median %.2f p90 %.2f mm (x%.2f, x%.2f of clean on chroma)\n",
              set, seed, c.name.c_str(), name(signal), r.detection(), r.median(), r.p90(), r.median() / clean.median(),
              r.p90() / clean.p90());
}

}  // namespace

TEST(Codec, LumaEdgesHoldTheTipThroughMjpeg) {
  const Rig rig;
  if (std::getenv("LIPPMANN_CODEC_EVAL")) {
    const Condition conds[] = {{"clean"},           {"mjpeg q85", 85},   {"mjpeg q55", 55},
                               {"blur 2 px", 0, 2}, {"blur 4 px", 0, 4}, {"blur 8 px", 0, 8}};
    const std::pair<const char*, synth::SynthSet> sets[] = {
        {"easy", synth::SynthSet::easy}, {"arm", synth::SynthSet::arm}, {"hard", synth::SynthSet::hard}};
    for (const auto& [set_name, set] : sets)
      for (const std::uint32_t seed : {11u, 23u}) {
        const Result clean = run(rig, set, seed, 40, conds[0], EdgeSignal::chroma, pool());
        for (const Condition& c : conds)
          for (const EdgeSignal signal : {EdgeSignal::chroma, EdgeSignal::luma, EdgeSignal::automatic})
            print(
                set_name, seed, c, signal,
                c.name == "clean" && signal == EdgeSignal::chroma ? clean : run(rig, set, seed, 40, c, signal, pool()),
                clean);
      }
    return;
  }
  // A seed the eval did not look at (its are 11 and 23), the easy set (the
  // hard set's JPEG errors are not the edges': docs/vision.md).
  const Condition clean_c{"clean"}, q55_c{"mjpeg q55", 55};
  const Result clean = run(rig, synth::SynthSet::easy, 5, 30, clean_c, EdgeSignal::chroma, pool());
  const Result q55 = run(rig, synth::SynthSet::easy, 5, 30, q55_c, EdgeSignal::chroma, pool());
  const Result q55_luma = run(rig, synth::SynthSet::easy, 5, 30, q55_c, EdgeSignal::luma, pool());
  print("easy", 5, clean_c, EdgeSignal::chroma, clean, clean);
  print("easy", 5, q55_c, EdgeSignal::chroma, q55, clean);
  print("easy", 5, q55_c, EdgeSignal::luma, q55_luma, clean);
  EXPECT_GE(clean.detection(), 0.95);
  EXPECT_GE(q55_luma.detection(), 0.95);
  // Measured (docs/vision.md): chroma edges through MJPEG q55 lose a factor
  // of about 5 on the clean median, luma edges about 1.6 of it.
  EXPECT_LE(q55_luma.median(), 0.6 * q55.median());
  EXPECT_LE(q55_luma.median(), 2.0 * clean.median());
}

// The default edges (automatic) choose per view: luma for the views the
// decoder marked lossy, chroma for the clean ones, so that neither pays for
// the other (the same seed the eval does not use).
TEST(Codec, DefaultEdgesFollowTheWire) {
  const Rig rig;
  if (std::getenv("LIPPMANN_CODEC_EVAL")) GTEST_SKIP() << "the eval prints the automatic column";
  ASSERT_EQ(FingertipParams{}.edge_signal, EdgeSignal::automatic);
  const Condition clean_c{"clean"}, q55_c{"mjpeg q55", 55};
  const Result clean = run(rig, synth::SynthSet::easy, 5, 30, clean_c, EdgeSignal::chroma, pool());
  const Result clean_auto = run(rig, synth::SynthSet::easy, 5, 30, clean_c, EdgeSignal::automatic, pool());
  const Result q55 = run(rig, synth::SynthSet::easy, 5, 30, q55_c, EdgeSignal::chroma, pool());
  const Result q55_auto = run(rig, synth::SynthSet::easy, 5, 30, q55_c, EdgeSignal::automatic, pool());
  print("easy", 5, clean_c, EdgeSignal::automatic, clean_auto, clean);
  print("easy", 5, q55_c, EdgeSignal::automatic, q55_auto, clean);
  EXPECT_GE(q55_auto.detection(), 0.95);
  // Clean frames keep chroma's edges: the same tips.
  EXPECT_EQ(clean_auto.err3, clean.err3);
  EXPECT_LE(q55_auto.median(), 0.6 * q55.median());
  EXPECT_LE(q55_auto.median(), 2.0 * clean.median());
}

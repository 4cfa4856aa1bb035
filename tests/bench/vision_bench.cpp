// Fingertip tracking speed: microseconds per 640 x 480 stereo pair on one core
// (OpenCV limited to one thread), our pipeline in its options against the
// straightforward OpenCV pipeline (cvtColor YCrCb, inRange, medianBlur,
// findContours, moments, farthest point) on the same frames in the same run.
// Each benchmark also reports its accuracy on those frames (counters err2d_*,
// err3d_*, detect), and the end of the run prints the speed ratios.
//
//   build/tests/bench/vision_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "synth/sets.h"
#include "tests/vision/hand_truth.h"
#include "vision/skin_fit.h"
#include "vision/tracker.h"

using namespace lippmann::vision;
namespace synth = lippmann::synth;

namespace {

struct Frames {
  Rig rig;
  std::vector<synth::StereoFrame> frames;
  synth::StereoFrame room;                  // the same view without the hand
  std::vector<synth::StereoFrame> no_hand;  // the room alone, a few noisy frames
};

// A moving hand with an arm over clutter, distractors, noise and varied skin:
// the hard set's effects on a sweep, so that consecutive frames suit the ROI.
const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    auto seq = synth::synth_sequence(out.rig, synth::SynthSet::hard, synth::SynthPath::sweep, 24, 5);
    for (const synth::SynthSample& s : seq) out.frames.push_back(synth::render_stereo(out.rig, s.pose, s.effects));
    synth::SynthSample empty = seq.front();
    empty.pose.present = false;
    out.room = synth::render_stereo(out.rig, empty.pose, empty.effects);
    for (int k = 0; k < 8; ++k) {
      empty.effects.noise_seed = 1000u + std::uint32_t(k);
      out.no_hand.push_back(synth::render_stereo(out.rig, empty.pose, empty.effects));
    }
    return out;
  }();
  return f;
}

double pct(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(std::lround(q * double(v.size() - 1))))];
}

struct Accuracy {
  std::vector<double> e2, e3;
  int ok = 0, n = 0;
  void add(const Frames& f, std::size_t i, const std::optional<Vec2>& l, const std::optional<Vec2>& r,
           const std::optional<Vec3>& tip) {
    ++n;
    if (!l || !r || !tip) return;
    ++ok;
    e2.push_back(norm(*l - *f.frames[i].tip_px[0]));
    e2.push_back(norm(*r - *f.frames[i].tip_px[1]));
    e3.push_back(norm(*tip - f.frames[i].tip_mm));
  }
  void report(benchmark::State& state) const {
    state.counters["detect"] = n ? double(ok) / n : 0;
    state.counters["err2d_med_px"] = pct(e2, 0.5);
    state.counters["err2d_p90_px"] = pct(e2, 0.9);
    state.counters["err3d_med_mm"] = pct(e3, 0.5);
    state.counters["err3d_p90_mm"] = pct(e3, 0.9);
  }
};

ImageView view(const BgrImage& i) {
  return i.view();
}

// The tracker starts from the room (a pair without the hand), as the daemon's
// does after its first frames; with the background model off that is a no-op.
void learn_room(StereoTracker& t, const Frames& f) {
  if (t.config().background.enabled) t.learn_background(view(f.room.image[0]), view(f.room.image[1]));
}

// A finger that creeps by 0.1 mm a frame, sideways and then away from the
// cameras, over a plain wall with sensor noise (tests/vision/fingertip_test,
// Tracker.AFingerCreeping...): the hard set's errors are those of a finger
// that jumps from pose to pose; this is the shiver of a still one.
struct Creep {
  synth::StereoFrame room;
  std::array<std::vector<synth::StereoFrame>, 2> frames;
};

const Creep& creep() {
  static const Creep c = [] {
    Creep out;
    const Rig rig;
    synth::SynthEffects fx;
    fx.noise_sigma = 2;
    synth::HandPose none;
    none.present = false;
    out.room = synth::render_stereo(rig, none, fx);
    const std::array<Vec3, 2> dirs{Vec3{1, 0, 0}, Vec3{0, -1, 0}};
    for (std::size_t d = 0; d < 2; ++d)
      for (int i = 0; i < 20; ++i) {
        synth::HandPose pose;
        pose.tip_mm = pose.tip_mm + (0.1 * i) * dirs[d];
        fx.noise_seed = std::uint32_t(i + 1);
        out.frames[d].push_back(synth::render_stereo(rig, pose, fx));
      }
    return out;
  }();
  return c;
}

// The depth error's spread about its mean on each creep, root mean square of
// the two; -1 when a pair is lost.
double creep_depth_spread_mm(const Rig& rig, const TrackerConfig& cfg) {
  const Creep& c = creep();
  double sum = 0;
  for (const std::vector<synth::StereoFrame>& frames : c.frames) {
    StereoTracker t(rig, cfg);
    if (cfg.background.enabled) t.learn_background(view(c.room.image[0]), view(c.room.image[1]));
    std::vector<double> e;
    for (const synth::StereoFrame& f : frames) {
      const StereoResult r = t.track(view(f.image[0]), view(f.image[1]));
      if (!r.tip_mm) return -1;
      e.push_back(r.tip_mm->y - f.tip_mm.y);
    }
    double mean = 0, var = 0;
    for (const double x : e) mean += x / double(e.size());
    for (const double x : e) var += (x - mean) * (x - mean) / double(e.size());
    sum += var;
  }
  return std::sqrt(sum / 2);
}

void run_ours(benchmark::State& state, TrackerConfig cfg) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  {
    StereoTracker t(f.rig, cfg);
    learn_room(t, f);
    Accuracy acc;
    for (std::size_t i = 0; i < f.frames.size(); ++i) {
      const StereoResult r = t.track(view(f.frames[i].image[0]), view(f.frames[i].image[1]));
      acc.add(f, i, r.left_px, r.right_px, r.tip_mm);
    }
    acc.report(state);
    state.counters["creep_depth_spread_mm"] = creep_depth_spread_mm(f.rig, cfg);
  }
  // Per pair in the steady state of a tracked hand. When the sequence
  // restarts, the room is learned again (the ROI must not jump back) and its
  // first pair is tracked untimed: it is the hand's arrival, not the steady
  // state (a full-frame search, and with the background model a learned frame,
  // the view before it being clear), and it happens once per arrival.
  StereoTracker t(f.rig, cfg);
  auto restart = [&] {
    learn_room(t, f);
    benchmark::DoNotOptimize(t.track(view(f.frames[0].image[0]), view(f.frames[0].image[1])));
  };
  restart();
  std::size_t i = 1;
  for (auto _ : state) {
    if (i == f.frames.size()) {
      i = 1;
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(t.track(view(f.frames[i].image[0]), view(f.frames[i].image[1])));
    ++i;
  }
}

TrackerConfig full_frame() {
  TrackerConfig c;
  c.tip.use_roi = false;
  return c;
}

// The straightforward OpenCV pipeline on one image: the largest skin contour's
// point farthest from its centroid.
std::optional<Vec2> opencv_tip(const BgrImage& img, cv::Mat& ycrcb, cv::Mat& mask, cv::Mat& filtered) {
  const cv::Mat bgr(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.pixels.data()));
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::inRange(ycrcb, cv::Scalar(0, 133, 77), cv::Scalar(255, 173, 127), mask);
  cv::medianBlur(mask, filtered, 5);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(filtered, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  int best = -1;
  double best_area = 300;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best_area) {
      best_area = a;
      best = int(i);
    }
  }
  if (best < 0) return std::nullopt;
  const cv::Moments m = cv::moments(contours[std::size_t(best)]);
  if (m.m00 <= 0) return std::nullopt;
  const Vec2 c{m.m10 / m.m00, m.m01 / m.m00};
  double far = -1;
  Vec2 tip;
  for (const cv::Point& p : contours[std::size_t(best)]) {
    const double d = norm(Vec2{double(p.x), double(p.y)} - c);
    if (d > far) {
      far = d;
      tip = {double(p.x), double(p.y)};
    }
  }
  return tip;
}

}  // namespace

static void BM_OpenCvBaseline(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  cv::Mat y, m, fm;
  Accuracy acc;
  for (std::size_t i = 0; i < f.frames.size(); ++i) {
    const auto l = opencv_tip(f.frames[i].image[0], y, m, fm), r = opencv_tip(f.frames[i].image[1], y, m, fm);
    std::optional<Vec3> tip;
    if (l && r) tip = triangulate(f.rig, *l, *r).point_mm;
    acc.add(f, i, l, r, tip);
  }
  acc.report(state);
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == f.frames.size()) i = 0;
    const auto l = opencv_tip(f.frames[i].image[0], y, m, fm), r = opencv_tip(f.frames[i].image[1], y, m, fm);
    if (l && r) benchmark::DoNotOptimize(triangulate(f.rig, *l, *r));
    ++i;
  }
}
BENCHMARK(BM_OpenCvBaseline)->Unit(benchmark::kMicrosecond);

static void BM_FullFrame(benchmark::State& state) {
  run_ours(state, full_frame());
}
BENCHMARK(BM_FullFrame)->Unit(benchmark::kMicrosecond);

static void BM_Roi(benchmark::State& state) {
  run_ours(state, TrackerConfig{});
}
BENCHMARK(BM_Roi)->Unit(benchmark::kMicrosecond);

static void BM_FullFrameHalfRes(benchmark::State& state) {
  TrackerConfig c = full_frame();
  c.tip.half_resolution = true;
  run_ours(state, c);
}
BENCHMARK(BM_FullFrameHalfRes)->Unit(benchmark::kMicrosecond);

static void BM_FullFrameNoSubpixel(benchmark::State& state) {
  TrackerConfig c = full_frame();
  c.tip.subpixel = false;
  run_ours(state, c);
}
BENCHMARK(BM_FullFrameNoSubpixel)->Unit(benchmark::kMicrosecond);

static void BM_RoiEdgeChords(benchmark::State& state) {
  TrackerConfig c;
  c.tip.edge_chords = int(state.range(0));
  run_ours(state, c);
}
BENCHMARK(BM_RoiEdgeChords)->Arg(0)->Arg(3)->Arg(16)->Unit(benchmark::kMicrosecond);

// Edges on luma (FingertipParams::edge_signal), for MJPEG cameras: its cost,
// and what it gives away on these clean frames (tests/vision/codec_test for MJPEG).
static void BM_RoiLumaEdges(benchmark::State& state) {
  TrackerConfig c;
  c.tip.edge_signal = EdgeSignal::luma;
  run_ours(state, c);
}
BENCHMARK(BM_RoiLumaEdges)->Unit(benchmark::kMicrosecond);

static void BM_RoiNoSubpixel(benchmark::State& state) {
  TrackerConfig c;
  c.tip.subpixel = false;
  run_ours(state, c);
}
BENCHMARK(BM_RoiNoSubpixel)->Unit(benchmark::kMicrosecond);

static void BM_FullFrameMedian(benchmark::State& state) {
  TrackerConfig c = full_frame();
  c.skin.median_px = int(state.range(0));
  run_ours(state, c);
}
BENCHMARK(BM_FullFrameMedian)->Arg(1)->Arg(3)->Arg(7)->Unit(benchmark::kMicrosecond);

static void BM_FullFrameNoBackground(benchmark::State& state) {
  TrackerConfig c = full_frame();
  c.background.enabled = false;
  run_ours(state, c);
}
BENCHMARK(BM_FullFrameNoBackground)->Unit(benchmark::kMicrosecond);

static void BM_FullFrameNoVolumeGate(benchmark::State& state) {
  TrackerConfig c = full_frame();
  c.gate_volume = false;
  run_ours(state, c);
}
BENCHMARK(BM_FullFrameNoVolumeGate)->Unit(benchmark::kMicrosecond);

static void BM_RoiNoBackground(benchmark::State& state) {
  TrackerConfig c;
  c.background.enabled = false;
  run_ours(state, c);
}
BENCHMARK(BM_RoiNoBackground)->Unit(benchmark::kMicrosecond);

// Nobody there: the room alone, frame after frame (the background learns from
// every learn_every-th of them; the finder searches the whole volume window).
static void BM_NoHand(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  TrackerConfig c;
  c.background.learn_every = int(state.range(0));
  StereoTracker t(f.rig, c);
  learn_room(t, f);
  long tips = 0, n = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == f.no_hand.size()) i = 0;
    const StereoResult r = t.track(view(f.no_hand[i].image[0]), view(f.no_hand[i].image[1]));
    tips += r.status == TrackStatus::ok;
    ++n;
    ++i;
  }
  state.counters["tip_rate"] = n ? double(tips) / double(n) : 0;
}
BENCHMARK(BM_NoHand)->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMicrosecond);

// The room model's photometric estimate (issue 22): both cameras' models,
// established, applied to a pair with the hand in view, estimate on (1) or
// off (0). Most frames are ones the coarse model does not look at (learn_every),
// so the difference between the rows is the estimate's cost per pair.
static void BM_BackgroundPhotometry(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  BackgroundParams p;
  p.photometry = state.range(0) != 0;
  std::array<BackgroundModel, 2> models{BackgroundModel(p), BackgroundModel(p)};
  for (int k = 0; k < 8; ++k)
    for (std::size_t c = 0; c < 2; ++c)
      models[c].apply(view(f.no_hand[std::size_t(k) % f.no_hand.size()].image[c]), true);
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == f.frames.size()) i = 0;
    for (std::size_t c = 0; c < 2; ++c) models[c].apply(view(f.frames[i].image[c]), false);
    benchmark::DoNotOptimize(models[0].photometry().gain[0]);
    ++i;
  }
  state.counters["relearned"] = double(models[0].relearned() + models[1].relearned());  // 0: no room change seen
}
BENCHMARK(BM_BackgroundPhotometry)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

static void BM_RoiNoPhotometry(benchmark::State& state) {
  TrackerConfig c;
  c.background.photometry = false;
  run_ours(state, c);
}
BENCHMARK(BM_RoiNoPhotometry)->Unit(benchmark::kMicrosecond);

static void BM_RoiHalfRes(benchmark::State& state) {
  TrackerConfig c;
  c.tip.half_resolution = true;
  run_ours(state, c);
}
BENCHMARK(BM_RoiHalfRes)->Unit(benchmark::kMicrosecond);

// Renewing the skin model (vision/skin_fit.h): time to sample both views of a
// pair around the tips against the window's half size, the knob that trades
// time for how much of the hand one pair teaches. Accuracy counters, for the
// box fitted from the first 4 pairs (what a 0.13 s hold gives at 30 fps):
// hand = fraction of the hand's pixels in all 12 pairs the box calls skin,
// wall = fraction of the wall's, samples_per_pair. A warm light on a sweep,
// where the default box sees ~15 % of the hand.
namespace {

struct SkinFrames {
  std::vector<synth::StereoFrame> frames;
  std::vector<std::vector<std::uint8_t>> hand, wall;  // left view: certainly hand / certainly wall
};

const SkinFrames& skin_frames() {
  static const SkinFrames f = [] {
    SkinFrames out;
    const Rig rig;
    auto seq = synth::synth_sequence(rig, synth::SynthSet::easy, synth::SynthPath::sweep, 12, 9);
    for (synth::SynthSample& s : seq) {
      s.effects.light_rgb = {1.25, 1.0, 0.7};
      s.effects.noise_sigma = 2;
      test::HandTruth t = test::render_with_truth(rig, s.pose, s.effects);
      out.frames.push_back(std::move(t.frame));
      out.hand.push_back(std::move(t.hand[0]));
      out.wall.push_back(std::move(t.wall[0]));
    }
    return out;
  }();
  return f;
}

}  // namespace

static void BM_SkinSample(benchmark::State& state) {
  const SkinFrames& f = skin_frames();
  SkinFitParams p;
  p.radius_px = int(state.range(0));
  p.min_samples = 1;
  {
    SkinSampler sampler(SkinParams{}, p);
    for (std::size_t i = 0; i < 4; ++i)
      for (std::size_t c = 0; c < 2; ++c) sampler.add(f.frames[i].image[c].view(), *f.frames[i].tip_px[c]);
    const SkinFit fit = sampler.fit();
    long hand = 0, hand_in = 0, wall = 0, wall_in = 0;
    for (std::size_t i = 0; i < f.frames.size(); ++i) {
      const BgrImage& img = f.frames[i].image[0];
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
          const std::size_t k = std::size_t(y) * std::size_t(img.width) + std::size_t(x);
          if (!f.hand[i][k] && !f.wall[i][k]) continue;
          const Ycbcr q = pixel_ycbcr(img.view(), x, y);
          const bool skin =
              q.cb >= fit.skin.cb_min && q.cb <= fit.skin.cb_max && q.cr >= fit.skin.cr_min && q.cr <= fit.skin.cr_max;
          if (f.hand[i][k])
            hand += 1, hand_in += skin;
          else
            wall += 1, wall_in += skin;
        }
    }
    state.counters["hand"] = hand ? double(hand_in) / double(hand) : 0;
    state.counters["wall"] = wall ? double(wall_in) / double(wall) : 0;
    state.counters["samples_per_pair"] = double(fit.samples) / 4;
  }
  SkinSampler sampler(SkinParams{}, p);
  std::size_t i = 0;
  for (auto _ : state) {
    const synth::StereoFrame& fr = f.frames[i];
    benchmark::DoNotOptimize(sampler.add(fr.image[0].view(), *fr.tip_px[0]) +
                             sampler.add(fr.image[1].view(), *fr.tip_px[1]));
    i = (i + 1) % f.frames.size();
  }
}
BENCHMARK(BM_SkinSample)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMicrosecond);

// Prints, after the usual table, each benchmark's time as a ratio against the
// OpenCV baseline of the same run (medians when repetitions are asked for),
// on CPU time: on a shared machine the wall clock also counts other processes.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      std::string name = r.benchmark_name();
      const auto cut = name.find("_median");
      if (cut != std::string::npos) name = name.substr(0, cut);
      time_us_[name] = r.GetAdjustedCPUTime();  // CPU time: the shared machine's wall clock is noisy
      const auto e2 = r.counters.find("err2d_med_px");
      if (e2 != r.counters.end()) err2_[name] = e2->second.value;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto base = time_us_.find("BM_OpenCvBaseline");
    if (base == time_us_.end()) return;
    std::printf("\nCPU time against BM_OpenCvBaseline (%.0f us per pair, 2D median error %.2f px):\n", base->second,
                err2_["BM_OpenCvBaseline"]);
    for (const auto& [name, t] : time_us_)
      std::printf("  %-32s %8.0f us per pair  %6.1fx faster  2D median %.2f px\n", name.c_str(), t, base->second / t,
                  err2_[name]);
  }

 private:
  std::map<std::string, double> time_us_, err2_;
};

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

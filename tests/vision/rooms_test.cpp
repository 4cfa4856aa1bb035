// The rooms set (issue 10) in small: a few walls, a few frames. What it
// asserts is true of the data and the harness today and must stay so whatever
// the tracker does (reproducible runs, no truth without a hand, one wall plane
// seen by both cameras, a status for every frame). The targets are
// for the tracker and are reported by tests/bench/rooms_eval, not asserted here.

#include "tests/vision/rooms.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/rig_file.h"
#include "tests/common/test_files.h"

using namespace lippmann::vision;
namespace rooms = lippmann::rooms;
namespace synth = lippmann::synth;

namespace {

// One seen photo, one held back, the plain and the skin-coloured wall.
const std::vector<rooms::Wall>& walls() {
  static const std::vector<rooms::Wall> w =
      rooms::load_walls(rooms::kOpenCvSamples, {"fruits.jpg", "orange.jpg", "plain", "skin"});
  return w;
}

rooms::Plan small_plan() {
  rooms::Plan p;
  p.frames = 6;
  p.hand_free = 2;
  p.no_hand_frames = 3;
  p.paths = {synth::SynthPath::sweep};
  p.person_walls = {"plain"};
  return p;
}

const rooms::Wall& wall(const std::string& name) {
  for (const rooms::Wall& w : walls())
    if (w.name == name) return w;
  throw std::runtime_error("no wall " + name);
}

// Bilinear sample of one channel (BGR index k) at a sub-pixel position.
double sample(const BgrImage& img, Vec2 p, int k) {
  const int x0 = std::clamp(int(std::floor(p.x)), 0, img.width - 2),
            y0 = std::clamp(int(std::floor(p.y)), 0, img.height - 2);
  const double fx = std::clamp(p.x - x0, 0.0, 1.0), fy = std::clamp(p.y - y0, 0.0, 1.0);
  auto at = [&](int x, int y) { return double(img.at(x, y)[k]); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

synth::HandPose no_hand() {
  synth::HandPose p;
  p.present = false;
  return p;
}

}  // namespace

TEST(Rooms, TheCatalogueHasSeenAndHeldBackPhotosAndTheyLoad) {
  int seen = 0, held = 0;
  for (const rooms::PhotoEntry& p : rooms::photo_catalogue()) (p.held_back ? held : seen)++;
  EXPECT_GE(seen, 8);
  EXPECT_GE(held, 4);
  const std::vector<rooms::Wall> all = rooms::load_walls(rooms::kOpenCvSamples);
  EXPECT_EQ(all.size(), rooms::photo_catalogue().size() + 2);  // and the plain and skin walls
  for (const rooms::Wall& w : all)
    if (w.kind == "photo" || w.kind == "held_back") {
      ASSERT_TRUE(w.photo) << w.name;
      EXPECT_GT(w.photo->width, 100) << w.name;
    }
  try {
    rooms::load_walls("/nonexistent", {"fruits.jpg"});
    FAIL() << "a missing photo must be an error";
  } catch (const lippmann::formats::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/fruits.jpg"), std::string::npos) << e.what();
  }
}

TEST(Rooms, SkinFractionsOfTheWalls) {
  // Facts of the photos under the default box: what makes the set hard.
  EXPECT_GT(rooms::skin_fraction(*wall("fruits.jpg").photo), 0.4);
  EXPECT_GT(rooms::skin_fraction(*wall("orange.jpg").photo), 0.1);
  const Rig rig;
  synth::SynthEffects plain, skin;
  skin.background_rgb = *wall("skin").rgb;
  EXPECT_EQ(rooms::skin_fraction(synth::render_stereo(rig, no_hand(), plain).image[0]), 0.0);
  EXPECT_EQ(rooms::skin_fraction(synth::render_stereo(rig, no_hand(), skin).image[1]), 1.0);
}

TEST(Rooms, RunsAreReproducibleAndTheirHandFramesAreTheSetsSequence) {
  const Rig rig;
  const rooms::Plan plan = small_plan();
  const std::vector<rooms::Run> a = rooms::plan_runs(rig, walls(), plan), b = rooms::plan_runs(rig, walls(), plan);
  ASSERT_EQ(a.size(), b.size());
  // Per wall one run with a hand (one path) and one without; on the person wall two more.
  EXPECT_EQ(a.size(), walls().size() * 2 + 2);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].command, b[i].command);
    ASSERT_EQ(a[i].samples.size(), b[i].samples.size());
    for (std::size_t f = 0; f < a[i].samples.size(); ++f) {
      EXPECT_EQ(a[i].samples[f].pose.present, b[i].samples[f].pose.present);
      EXPECT_EQ(norm(a[i].samples[f].pose.tip_mm - b[i].samples[f].pose.tip_mm), 0.0);
      EXPECT_EQ(a[i].samples[f].effects.noise_seed, b[i].samples[f].effects.noise_seed);
    }
  }
  // The same pixels from the same run description.
  const synth::SynthSample& s = a[0].samples[3];
  EXPECT_EQ(synth::render_stereo(rig, s.pose, s.effects).image[1].pixels,
            synth::render_stereo(rig, b[0].samples[3].pose, b[0].samples[3].effects).image[1].pixels);
  // After the hand-free frames, the hand is the arm set's sequence of the remaining length.
  const auto hands = synth::synth_sequence(rig, synth::SynthSet::arm, synth::SynthPath::sweep,
                                           plan.frames - plan.hand_free, plan.seed);
  ASSERT_EQ(a[0].wall, "fruits.jpg");
  for (int f = plan.hand_free; f < plan.frames; ++f) {
    const synth::SynthSample& r = a[0].samples[std::size_t(f)];
    const synth::SynthSample& h = hands[std::size_t(f - plan.hand_free)];
    EXPECT_EQ(norm(r.pose.tip_mm - h.pose.tip_mm), 0.0) << f;
    EXPECT_EQ(r.effects.noise_seed, h.effects.noise_seed) << f;
  }
  // Noise seeds never repeat within a run (the hand-free frames are not copies of each other).
  for (const rooms::Run& r : a) {
    std::vector<std::uint32_t> seeds;
    for (const synth::SynthSample& x : r.samples) seeds.push_back(x.effects.noise_seed);
    std::sort(seeds.begin(), seeds.end());
    EXPECT_EQ(std::adjacent_find(seeds.begin(), seeds.end()), seeds.end()) << r.command;
  }
}

TEST(Rooms, HandFreeFramesHaveNoTruth) {
  const Rig rig;
  const rooms::Plan plan = small_plan();
  for (const rooms::Run& r : rooms::plan_runs(rig, walls(), plan)) {
    const bool hand_run = r.path != "-";
    for (std::size_t f = 0; f < r.samples.size(); ++f)
      EXPECT_EQ(r.samples[f].pose.present, hand_run && int(f) >= plan.hand_free) << r.command << " frame " << f;
  }
  const rooms::Run run = rooms::plan_runs(rig, {wall("fruits.jpg")}, plan)[0];
  const synth::StereoFrame f = synth::render_stereo(rig, run.samples[0].pose, run.samples[0].effects);
  EXPECT_FALSE(f.hand);
  EXPECT_FALSE(f.tip_px[0].has_value());
  EXPECT_FALSE(f.tip_px[1].has_value());
  const synth::StereoFrame g = synth::render_stereo(rig, run.samples[2].pose, run.samples[2].effects);
  EXPECT_TRUE(g.hand);
  ASSERT_TRUE(g.tip_px[0] && g.tip_px[1]);
  // A hand-free frame is the wall of the hand frames without the hand: only
  // the pixels around the hand differ (and the noise, which differs per frame).
  synth::SynthEffects quiet = run.samples[2].effects;
  quiet.noise_sigma = 0;
  const BgrImage with = synth::render_stereo(rig, run.samples[2].pose, quiet).image[0];
  const BgrImage without = synth::render_stereo(rig, no_hand(), quiet).image[0];
  int differ = 0;
  for (std::size_t i = 0; i < with.pixels.size(); i += 3)
    differ += with.pixels[i] != without.pixels[i] || with.pixels[i + 1] != without.pixels[i + 1] ||
              with.pixels[i + 2] != without.pixels[i + 2];
  EXPECT_GT(differ, 500);
  EXPECT_LT(differ, with.width * with.height / 4);
}

TEST(Rooms, TheWallIsOnePlaneSeenByBothCamerasAtItsDepth) {
  const Rig rig;
  synth::SynthEffects fx;
  fx.wall_photo = wall("fruits.jpg").photo;
  const synth::StereoFrame f = synth::render_stereo(rig, no_hand(), fx);
  const CameraPose left = camera_pose(rig, 0), right = camera_pose(rig, 1);
  // Each view's pixel is the wall's colour where its ray meets the plane Y = wall_depth_mm.
  for (int c = 0; c < 2; ++c)
    for (int y = 5; y < rig.height_px; y += 37)
      for (int x = 3; x < rig.width_px; x += 41) {
        const auto ray = pixel_ray(camera_pose(rig, c), {double(x), double(y)});
        ASSERT_TRUE(ray);
        const double t = (fx.wall_depth_mm - ray->origin_mm.y) / ray->direction.y;
        const Vec3 p = ray->origin_mm + t * ray->direction;
        const auto rgb = synth::wall_rgb_at(rig, fx, p.x, p.z);
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(f.image[std::size_t(c)].at(x, y)[2 - k], rgb[std::size_t(k)], 1.0) << c << " " << x << " " << y;
      }
  // The same wall point has the same colour in both views; at a wrong depth it does not
  // (so the photo has the texture that stereo needs, and its depth is the wall's).
  auto mean_difference = [&](double depth_mm) {
    double sum = 0;
    int n = 0;
    for (int y = 4; y < rig.height_px - 4; y += 7)
      for (int x = 4; x < rig.width_px - 4; x += 7) {
        const auto ray = pixel_ray(left, {double(x), double(y)});
        const Vec3 p = ray->origin_mm + ((depth_mm - ray->origin_mm.y) / ray->direction.y) * ray->direction;
        const auto q = project(right, p);
        if (!q || q->x < 0 || q->y < 0 || q->x > rig.width_px - 1 || q->y > rig.height_px - 1) continue;
        for (int k = 0; k < 3; ++k) sum += std::abs(sample(f.image[1], *q, k) - f.image[0].at(x, y)[k]);
        ++n;
      }
    return sum / (3.0 * std::max(1, n));
  };
  const double at_wall = mean_difference(fx.wall_depth_mm), nearer = mean_difference(1000);
  std::cout << "mean |left - right| at the wall " << at_wall << ", at 1000 mm " << nearer << " levels\n";
  EXPECT_LT(at_wall, 2.5);
  EXPECT_GT(nearer, 4 * at_wall);
}

TEST(Rooms, AUniformPhotoIsThePlainWall) {
  const Rig rig;
  BgrImage grey(16, 9);
  for (std::size_t i = 0; i < grey.pixels.size(); i += 3) {
    grey.pixels[i] = 110;  // B, G, R of the default wall (70, 90, 110)
    grey.pixels[i + 1] = 90;
    grey.pixels[i + 2] = 70;
  }
  synth::HandPose pose;
  pose.arm = true;
  synth::SynthEffects plain, photo;
  plain.noise_sigma = photo.noise_sigma = 2;
  photo.wall_photo = std::make_shared<const BgrImage>(grey);
  const synth::StereoFrame a = synth::render_stereo(rig, pose, plain), b = synth::render_stereo(rig, pose, photo);
  EXPECT_EQ(a.image[0].pixels, b.image[0].pixels);
  EXPECT_EQ(a.image[1].pixels, b.image[1].pixels);
}

TEST(Rooms, ThePersonWalksAcrossBothViews) {
  const Rig rig;
  rooms::Plan plan = small_plan();
  const std::vector<rooms::Run> runs = rooms::plan_runs(rig, {wall("plain")}, plan);
  const rooms::Run& run = runs.back();
  ASSERT_EQ(run.set, "no_hand_person");
  std::vector<double> skin;
  for (const synth::SynthSample& s : run.samples) {
    ASSERT_TRUE(s.effects.person);
    const synth::StereoFrame f = synth::render_stereo(rig, s.pose, s.effects);
    skin.push_back(rooms::skin_fraction(f.image[0]));
  }
  // It enters at the left edge, fills the middle and leaves at the right.
  ASSERT_EQ(skin.size(), 3u);
  const double first = skin.front(), middle = skin[1], last = skin.back();
  EXPECT_GT(middle, 0.1);
  EXPECT_GT(middle, first);
  EXPECT_GT(middle, last);
}

TEST(Rooms, TheHarnessGivesEveryFrameAStatus) {
  const Rig rig;
  const rooms::Plan plan = small_plan();
  for (const rooms::Run& r : rooms::plan_runs(rig, {wall("orange.jpg"), wall("plain")}, plan)) {
    const rooms::RunResult x = rooms::run_tracker(rig, TrackerConfig{}, r);
    int n = 0;
    for (const auto& [status, count] : x.statuses) n += count;
    EXPECT_EQ(n, int(r.samples.size())) << r.command;
    EXPECT_EQ(x.frames, int(r.samples.size()));
    EXPECT_EQ(x.no_hand + x.visible, x.frames) << "every hand stays in both views: " << r.command;
    EXPECT_EQ(x.no_hand, r.path == "-" ? plan.no_hand_frames : plan.hand_free);
    EXPECT_LE(x.detected, x.visible);
    EXPECT_LE(x.within_10mm, x.detected);
    EXPECT_EQ(int(x.error_mm.size()), x.detected);
    for (const double e : x.error_mm) EXPECT_TRUE(std::isfinite(e)) << r.command;
    const rooms::Summary s = rooms::summarise(r.set, {&x});
    EXPECT_EQ(s.median_mm.has_value(), x.detected > 0);
    EXPECT_GE(s.detection(), 0.0);
    EXPECT_LE(s.no_hand_ok_rate(), 1.0);
  }
}

TEST(Rooms, TheRunsCommandWritesTheSameFrames) {
  // A run is data on disk too: its `lippmann synth` command writes exactly the frames it renders.
  const std::string rig_file = std::string(LIPPMANN_SOURCE_DIR) + "/rigs/default.toml";
  const Rig rig = lippmann::formats::load_rig_file(rig_file).rig;
  rooms::Plan plan = small_plan();
  plan.frames = 4;
  for (const rooms::Run& run : rooms::plan_runs(rig, {wall("orange.jpg"), wall("skin")}, plan)) {
    if (run.set == "no_hand") continue;
    const std::filesystem::path dir = lippmann::test::temp_dir("rooms_cli");
    const std::string cmd = std::string(LIPPMANN_BINARY_DIR) + "/bin/" + run.command + " --rig " + rig_file +
                            " --out " + dir.string() + " --threads 2 > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    for (std::size_t f = 0; f < run.samples.size(); ++f) {
      const synth::StereoFrame frame = synth::render_stereo(rig, run.samples[f].pose, run.samples[f].effects);
      char name[32];
      static_cast<void>(std::snprintf(name, sizeof name, "%06zu.png", f));  // fits: 20 digits at most
      EXPECT_EQ(lippmann::formats::load_bgr_image(dir / "left" / name).pixels, frame.image[0].pixels) << cmd;
      EXPECT_EQ(lippmann::formats::load_bgr_image(dir / "right" / name).pixels, frame.image[1].pixels) << cmd;
    }
    std::filesystem::remove_all(dir);
  }
}

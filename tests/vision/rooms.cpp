#include "tests/vision/rooms.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "vision/skin.h"

namespace lippmann::rooms {

namespace synth = lippmann::synth;
using namespace lippmann::vision;

const std::vector<PhotoEntry>& photo_catalogue() {
  static const std::vector<PhotoEntry> c = {
      // Seen: the photos a method may be developed against.
      {"fruits.jpg", false, "fruit close up: orange, lemon, kiwi, banana"},
      {"chicky_512.png", false, "a dog's face, brown fur, pink tongue"},
      {"right.jpg", false, "books on a floor under warm light"},
      {"apple.jpg", false, "an apple on a table"},
      {"home.jpg", false, "a sandstone facade and blue sky"},
      {"building.jpg", false, "a hotel block, brick and concrete"},
      {"aloeL.jpg", false, "an aloe in a clay pot before patterned wallpaper"},
      {"baboon.jpg", false, "a baboon's face"},
      {"messi5.jpg", false, "a footballer, the crowd's faces behind"},
      {"butterfly.jpg", false, "a butterfly on green leaves"},
      {"board.jpg", false, "a green circuit board"},
      {"starry_night.jpg", false, "a painting in blues"},
      {"stuff.jpg", false, "a grey desk with a pen, a cap and a lighter"},
      // Held back: the unseen set, to show a method tuned to the seen photos.
      {"orange.jpg", true, "an orange on a table"},
      {"leuvenA.jpg", true, "a street of brick houses"},
      {"rubberwhale1.png", true, "a wooden lattice, toys, an orange blanket"},
      {"squirrel_cls.jpg", true, "a squirrel on a branch"},
      {"graf1.png", true, "graffiti"},
      {"HappyFish.jpg", true, "a cartoon fish on white"},
  };
  return c;
}

double skin_fraction(const BgrImage& image) {
  if (image.width <= 0 || image.height <= 0) return 0;
  Mask mask;
  classify_skin(image.view(), {0, 0, image.width, image.height}, SkinParams{}, mask);
  std::size_t n = 0;
  for (const std::uint8_t v : mask.data) n += v != 0;
  return double(n) / double(mask.data.size());
}

std::vector<Wall> load_walls(const std::filesystem::path& dir, const std::vector<std::string>& only) {
  auto wanted = [&](const std::string& name) {
    return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
  };
  std::vector<Wall> walls;
  for (const PhotoEntry& p : photo_catalogue()) {
    if (!wanted(p.file)) continue;
    const std::filesystem::path file = dir / p.file;
    // load_bgr_image's InputError names the file; say where it comes from too.
    try {
      walls.push_back({p.file, p.held_back ? "held_back" : "photo", file.string(),
                       std::make_shared<const BgrImage>(formats::load_bgr_image(file)), std::nullopt});
    } catch (const formats::InputError& e) {
      throw formats::InputError(std::string(e.what()) +
                                " (OpenCV's sample images: install opencv-doc, "
                                "scripts/install-deps.sh)");
    }
  }
  if (wanted("plain")) walls.push_back({"plain", "plain", "", nullptr, std::nullopt});
  // The hand's own colour (the arm set's skin): chroma alone cannot tell them apart.
  if (wanted("skin")) walls.push_back({"skin", "skin", "", nullptr, synth::SynthEffects{}.skin_rgb});
  return walls;
}

namespace {

const char* path_name(synth::SynthPath p) {
  switch (p) {
    case synth::SynthPath::random:
      return "random";
    case synth::SynthPath::sweep:
      return "sweep";
    case synth::SynthPath::circle:
      return "circle";
  }
  return "random";
}

std::string fmt(double v) {
  char b[32];
  static_cast<void>(std::snprintf(b, sizeof b, "%g", v));  // fits: %g is at most 13 characters
  return b;
}

Run make_run(const Rig& rig, const Wall& wall, const std::string& set, std::optional<synth::SynthPath> path,
             bool person, const Plan& plan, std::uint32_t seed) {
  synth::RoomOptions room;
  room.wall_photo = wall.photo;
  room.wall_rgb = wall.rgb;
  room.noise_sigma = plan.noise_sigma;
  room.person = person;
  room.no_hand = !path;
  if (const auto model = synth::parse_camera_model(plan.camera); model && *model) {
    synth::WebcamModel m = **model;
    m.seed = seed;
    room.camera = std::make_shared<const synth::WebcamModel>(m);
  }
  room.hand_free_frames = path ? plan.hand_free : 0;
  const int frames = path ? plan.frames : plan.no_hand_frames;
  const synth::SynthPath p = path.value_or(synth::SynthPath::sweep);
  Run r;
  r.set = set;
  r.wall = wall.name;
  r.path = path ? path_name(*path) : "-";
  r.samples = synth::synth_sequence(rig, synth::SynthSet::arm, p, frames, seed, room);
  r.command = "lippmann synth --set arm --path " + std::string(path_name(p)) + " --frames " + std::to_string(frames) +
              " --seed " + std::to_string(seed) + " --noise " + fmt(plan.noise_sigma);
  r.command += path ? " --hand-free " + std::to_string(plan.hand_free) : std::string(" --no-hand");
  if (!wall.file.empty()) r.command += " --background " + wall.file;
  if (wall.rgb)
    r.command += " --wall-rgb " + std::to_string((*wall.rgb)[0]) + "," + std::to_string((*wall.rgb)[1]) + "," +
                 std::to_string((*wall.rgb)[2]);
  if (person) r.command += " --person";
  if (plan.camera != "clean") r.command += " --camera " + plan.camera;
  return r;
}

}  // namespace

std::vector<Run> plan_runs(const Rig& rig, const std::vector<Wall>& walls, const Plan& plan) {
  std::vector<Run> runs;
  for (const Wall& w : walls) {
    const std::string set = w.kind == "photo"       ? "photos"
                            : w.kind == "held_back" ? "held_back"
                            : w.kind == "plain"     ? "plain_wall"
                                                    : "skin_wall";
    const std::uint32_t seed = w.kind == "held_back" ? plan.held_back_seed : plan.seed;
    for (const synth::SynthPath p : plan.paths) runs.push_back(make_run(rig, w, set, p, false, plan, seed));
  }
  for (const Wall& w : walls)
    runs.push_back(make_run(rig, w, "no_hand", std::nullopt, false, plan,
                            w.kind == "held_back" ? plan.held_back_seed : plan.seed));
  for (const Wall& w : walls) {
    if (std::find(plan.person_walls.begin(), plan.person_walls.end(), w.name) == plan.person_walls.end()) continue;
    runs.push_back(make_run(rig, w, "person_behind_hand", synth::SynthPath::sweep, true, plan, plan.seed));
    runs.push_back(make_run(rig, w, "no_hand_person", std::nullopt, true, plan, plan.seed));
  }
  return runs;
}

RunResult run_tracker(const Rig& rig, const TrackerConfig& config, const Run& run, const common::ParallelFor& pf,
                      std::ostream* trace) {
  RunResult out;
  out.set = run.set;
  out.wall = run.wall;
  out.path = run.path;
  out.command = run.command;
  StereoTracker tracker(rig, config);  // a new room: nothing carried over from the last run
  // The room does not change over a run: its wall is traced once (the
  // pixels no object reaches are copied from it; the webcam's blur needs it).
  std::shared_ptr<const std::array<BgrImage, 2>> wall;
  if (!run.samples.empty())
    wall = std::make_shared<const std::array<BgrImage, 2>>(synth::render_wall(rig, run.samples.front().effects));
  for (const synth::SynthSample& sample : run.samples) {
    synth::SynthEffects fx = sample.effects;
    fx.wall = wall;
    const synth::StereoFrame f = synth::render_stereo(rig, sample.pose, fx, pf);
    const auto t0 = std::chrono::steady_clock::now();
    const StereoResult r = tracker.track(f.view(0), f.view(1));
    const auto t1 = std::chrono::steady_clock::now();
    out.track_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++out.frames;
    ++out.statuses[to_string(r.status)];
    if (trace) {
      *trace << run.set << " " << run.wall << " " << run.path << " frame " << out.frames - 1
             << (f.hand ? " hand" : " -") << " " << to_string(r.status);
      for (int c = 0; c < 2; ++c) {
        const vision::BackgroundModel& bg = tracker.background(c);
        long fg = 0;
        for (std::uint8_t v : bg.foreground().data) fg += v != 0;
        *trace << " | cam" << c << " learned " << bg.learned_frames() << " fg "
               << (bg.foreground().data.empty() ? 0.0 : double(fg) / double(bg.foreground().data.size())) << " cands "
               << (c == 0 ? r.left_candidates.size() : r.right_candidates.size());
      }
      if (r.tip_mm && f.hand) *trace << " | error " << norm(*r.tip_mm - f.tip_mm) << " mm";
      // Each view's tip against the exact one's projection (col, row px): which view, and which way.
      const std::array<std::optional<Vec2>, 2> used{r.left_px, r.right_px};
      for (std::size_t c = 0; c < 2; ++c)
        if (used[c] && f.tip_px[c] && f.hand)
          *trace << " | cam" << c << " 2D " << used[c]->x - f.tip_px[c]->x << "," << used[c]->y - f.tip_px[c]->y;
      if (r.tip_mm) *trace << " | tip " << r.tip_mm->x << "," << r.tip_mm->y << "," << r.tip_mm->z;
      *trace << "\n";
    }
    const bool ok = r.status == TrackStatus::ok && r.tip_mm;
    if (ok && r.tip_mm->y > 650) ++out.beyond_reach;
    if (!f.hand) {
      ++out.no_hand;
      out.no_hand_ok += ok;
      continue;
    }
    auto inside = [&](const std::optional<Vec2>& p) {
      return p && p->x >= 0 && p->y >= 0 && p->x <= rig.width_px - 1 && p->y <= rig.height_px - 1;
    };
    if (!inside(f.tip_px[0]) || !inside(f.tip_px[1])) continue;
    ++out.visible;
    if (!ok) continue;
    ++out.detected;
    const double e = norm(*r.tip_mm - f.tip_mm);
    out.error_mm.push_back(e);
    out.within_10mm += e <= 10.0;
  }
  return out;
}

std::optional<double> quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(std::lround(q * double(v.size() - 1))))];
}

Summary summarise(const std::string& name, const std::vector<const RunResult*>& results) {
  Summary s;
  s.name = name;
  std::vector<double> err, us;
  for (const RunResult* r : results) {
    ++s.runs;
    s.frames += r->frames;
    s.visible += r->visible;
    s.detected += r->detected;
    s.within_10mm += r->within_10mm;
    s.no_hand += r->no_hand;
    s.no_hand_ok += r->no_hand_ok;
    s.beyond_reach += r->beyond_reach;
    err.insert(err.end(), r->error_mm.begin(), r->error_mm.end());
    us.insert(us.end(), r->track_us.begin(), r->track_us.end());
    for (const auto& [k, v] : r->statuses) s.statuses[k] += v;
  }
  s.median_mm = quantile(err, 0.5);
  s.p90_mm = quantile(err, 0.9);
  s.track_us_median = quantile(us, 0.5);
  return s;
}

const std::vector<std::pair<std::string, std::string>>& set_descriptions() {
  static const std::vector<std::pair<std::string, std::string>> d = {
      {"photos", "a hand in front of a photographed wall (the seen photos), after hand-free frames"},
      {"held_back", "the same in front of the held-back photos (unseen poses too): not to tune on"},
      {"plain_wall", "a hand in front of the plain wall (no texture), after hand-free frames"},
      {"skin_wall", "a hand in front of a plain wall of the hand's own colour"},
      {"person_behind_hand", "a hand, and someone skin-coloured walking behind it"},
      {"no_hand", "no hand at all, every wall"},
      {"no_hand_person", "no hand, someone skin-coloured walking past"},
  };
  return d;
}

}  // namespace lippmann::rooms

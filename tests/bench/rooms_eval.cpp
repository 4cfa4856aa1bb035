// Tracking in real rooms (issue 10): the current tracker over every wall x path
// of the rooms set (tests/vision/rooms.h), one tracker per run, frames in order,
// as the daemon runs it. Prints the tables (markdown) and writes the figures
// as JSON; scripts/bench-rooms.py turns them into docs/bench/rooms.md.
//
//   build/tests/bench/rooms_eval [--json FILE] [--rig RIG.toml] [--photos DIR]
//       [--walls a.jpg,plain,...] [--paths sweep,circle,random] [--frames N]
//       [--hand-free N] [--no-hand-frames N] [--threads N]
//       [--sets photos,no_hand,...] (only these sets' runs) [--trace] (a line per frame on stderr)
//       [--camera clean|webcam|webcam-jumping|webcam-mjpeg] (synth/webcam.h)
//       [--edge-signal auto|chroma|luma] (the tip's edges: FingertipParams::edge_signal;
//       auto, the default, picks luma for a view that came through MJPEG)
//   build/tests/bench/rooms_eval --survey [--photos DIR]   (skin fraction of every image there)
//
// Rendering dominates (50 to 100 ms a pair on one core, more where someone
// walks past): the full set is 3120 pairs, about five minutes.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/rig_file.h"
#include "service/thread_pool.h"
#include "tests/vision/rooms.h"

namespace rooms = lippmann::rooms;
namespace synth = lippmann::synth;
using nlohmann::ordered_json;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, ',');)
    if (!part.empty()) out.push_back(part);
  return out;
}

std::string pct(double v) {
  char b[32];
  static_cast<void>(std::snprintf(b, sizeof b, "%.1f %%", 100 * v));  // fits: a percentage
  return b;
}
std::string mm(const std::optional<double>& v) {
  if (!v) return "-";
  char b[32];
  static_cast<void>(std::snprintf(b, sizeof b, "%.1f", *v));  // fits: millimetres
  return b;
}
/// "OPTION VALUE: why", the message for a bad command-line value.
std::string bad_value(const std::string& option, const std::string& value, const std::string& why) {
  return option + " " + value + ": " + why;
}

ordered_json opt(const std::optional<double>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json to_json(const rooms::Summary& s) {
  ordered_json statuses = ordered_json::object();
  for (const auto& [k, v] : s.statuses) statuses[k] = v;
  return {{"name", s.name},
          {"runs", s.runs},
          {"frames", s.frames},
          {"visible_frames", s.visible},
          {"detected", s.detected},
          {"detection_rate", s.visible ? ordered_json(s.detection()) : ordered_json(nullptr)},
          {"error_median_mm", opt(s.median_mm)},
          {"error_p90_mm", opt(s.p90_mm)},
          {"within_10mm", s.within_10mm},
          {"within_10mm_rate", s.visible ? ordered_json(s.within_10mm_rate()) : ordered_json(nullptr)},
          {"no_hand_frames", s.no_hand},
          {"no_hand_tips", s.no_hand_ok},
          {"no_hand_tip_rate", s.no_hand ? ordered_json(s.no_hand_ok_rate()) : ordered_json(nullptr)},
          {"tips_beyond_650mm", s.beyond_reach},
          {"track_us_median", opt(s.track_us_median)},
          {"statuses", statuses}};
}

std::string table_header(const char* first) {
  return std::string("| ") + first +
         " | runs | hand frames | detection | 3D median mm | 3D p90 mm | within 10 mm | no-hand "
         "frames | "
         "tip with no hand | tips beyond 650 mm | track us (median) |\n"
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
}
std::string table_row(const rooms::Summary& s) {
  std::ostringstream o;
  o << "| " << s.name << " | " << s.runs << " | " << s.visible << " | " << (s.visible ? pct(s.detection()) : "-")
    << " | " << mm(s.median_mm) << " | " << mm(s.p90_mm) << " | " << (s.visible ? pct(s.within_10mm_rate()) : "-")
    << " | " << s.no_hand << " | " << (s.no_hand ? pct(s.no_hand_ok_rate()) : "-") << " | " << s.beyond_reach << " | "
    << mm(s.track_us_median) << " |\n";
  return o.str();
}

int survey(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".jpg" || ext == ".png") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::cout << "| image | size | skin |\n| --- | --- | --- |\n";
  for (const auto& f : files) {
    try {
      const lippmann::common::BgrImage img = lippmann::formats::load_bgr_image(f);
      std::printf("| %s | %d x %d | %.1f %% |\n", f.filename().c_str(), img.width, img.height,
                  100 * rooms::skin_fraction(img));
    } catch (const std::exception& e) {
      std::printf("| %s | unreadable: %s | |\n", f.filename().c_str(), e.what());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string rig_file = std::string(LIPPMANN_SOURCE_DIR) + "/rigs/default.toml", json_file;
  std::filesystem::path photos = rooms::kOpenCvSamples;
  std::vector<std::string> walls_only;
  rooms::Plan plan;
  int threads = 1;
  bool do_survey = false, trace = false;
  std::optional<lippmann::vision::EdgeSignal> edge_signal;
  std::vector<std::string> sets_only;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw lippmann::formats::InputError(a + ": needs a value");
        return argv[++i];
      };
      auto number = [&](int lo, int hi) {
        const std::string v = value();
        int n = 0;
        try {
          n = std::stoi(v);
        } catch (const std::exception&) {
          throw lippmann::formats::InputError(bad_value(a, v, "not a number"));
        }
        if (n < lo || n > hi)
          throw lippmann::formats::InputError(
              bad_value(a, v, "must be " + std::to_string(lo) + " to " + std::to_string(hi)));
        return n;
      };
      if (a == "--rig")
        rig_file = value();
      else if (a == "--json")
        json_file = value();
      else if (a == "--photos")
        photos = value();
      else if (a == "--walls")
        walls_only = split(value());
      else if (a == "--frames")
        plan.frames = number(1, 100000);
      else if (a == "--hand-free")
        plan.hand_free = number(0, 100000);
      else if (a == "--no-hand-frames")
        plan.no_hand_frames = number(1, 100000);
      else if (a == "--threads")
        threads = number(1, 256);
      else if (a == "--survey")
        do_survey = true;
      else if (a == "--trace")
        trace = true;
      else if (a == "--camera") {
        plan.camera = value();
        if (!synth::parse_camera_model(plan.camera))
          throw lippmann::formats::InputError("--camera " + plan.camera + ": must be " + synth::camera_model_names());
      } else if (a == "--edge-signal") {
        const std::string v = value();
        if (v != "auto" && v != "chroma" && v != "luma")
          throw lippmann::formats::InputError("--edge-signal " + v + ": must be auto, chroma or luma");
        edge_signal = v == "luma"     ? lippmann::vision::EdgeSignal::luma
                      : v == "chroma" ? lippmann::vision::EdgeSignal::chroma
                                      : lippmann::vision::EdgeSignal::automatic;
      } else if (a == "--sets")
        sets_only = split(value());
      else if (a == "--paths") {
        plan.paths.clear();
        for (const std::string& p : split(value())) {
          const auto sp = synth::parse_synth_path(p);
          if (!sp) throw lippmann::formats::InputError("--paths " + p + ": must be sweep, circle or random");
          plan.paths.push_back(*sp);
        }
      } else {
        throw lippmann::formats::InputError(a + ": unknown option (see the head of tests/bench/rooms_eval.cpp)");
      }
    }
    if (do_survey) return survey(photos);

    lippmann::formats::RigFile rf = lippmann::formats::load_rig_file(rig_file);
    if (edge_signal) rf.tracker.tip.edge_signal = *edge_signal;
    const std::vector<rooms::Wall> walls = rooms::load_walls(photos, walls_only);
    const std::vector<rooms::Run> runs = rooms::plan_runs(rf.rig, walls, plan);
    // One core by default; more render threads only speed the renderer up.
    std::unique_ptr<lippmann::service::ThreadPool> pool;
    if (threads > 1) pool = std::make_unique<lippmann::service::ThreadPool>(threads);
    const lippmann::common::ParallelFor pf = pool ? pool->parallel_for() : lippmann::common::ParallelFor{};

    const auto t0 = std::chrono::steady_clock::now();
    std::vector<rooms::RunResult> results;
    for (const rooms::Run& r : runs) {
      if (!sets_only.empty() && std::find(sets_only.begin(), sets_only.end(), r.set) == sets_only.end()) continue;
      results.push_back(rooms::run_tracker(rf.rig, rf.tracker, r, pf, trace ? &std::cerr : nullptr));
      const rooms::RunResult& x = results.back();
      // NOLINTNEXTLINE(cert-err33-c): progress on stderr; a line lost there loses nothing
      std::fprintf(stderr, "%-20s %-16s %-7s detected %d/%d, no-hand tips %d/%d\n", x.set.c_str(), x.wall.c_str(),
                   x.path.c_str(), x.detected, x.visible, x.no_hand_ok, x.no_hand);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // Per set, per wall (every run on it), and the photographs' skin.
    std::vector<rooms::Summary> sets, per_wall;
    for (const auto& [name, what] : rooms::set_descriptions()) {
      std::vector<const rooms::RunResult*> in;
      for (const rooms::RunResult& r : results)
        if (r.set == name) in.push_back(&r);
      if (!in.empty()) sets.push_back(rooms::summarise(name, in));
    }
    {  // all photographed walls together (seen and held back): the issue's "in front of
       // photographed walls"
      std::vector<const rooms::RunResult*> hand, none;
      for (const rooms::RunResult& r : results) {
        const bool photo = std::any_of(walls.begin(), walls.end(),
                                       [&](const rooms::Wall& w) { return w.name == r.wall && w.photo != nullptr; });
        if (photo && (r.set == "photos" || r.set == "held_back")) hand.push_back(&r);
        if (photo && r.set == "no_hand") none.push_back(&r);
      }
      if (!hand.empty()) sets.push_back(rooms::summarise("all photos, hand", hand));
      if (!none.empty()) sets.push_back(rooms::summarise("all photos, no hand", none));
    }
    ordered_json photo_json = ordered_json::array();
    std::string photo_table =
        "| wall | kind | what | skin in the photo | skin on the wall as seen |\n"
        "| --- | --- | --- | --- | --- |\n";
    for (const rooms::Wall& w : walls) {
      std::vector<const rooms::RunResult*> in;
      for (const rooms::RunResult& r : results)
        if (r.wall == w.name && r.set != "person_behind_hand" && r.set != "no_hand_person") in.push_back(&r);
      per_wall.push_back(rooms::summarise(w.name, in));
      // What the left camera sees of the wall alone (no hand, no noise): the part of the photo in
      // view, lit.
      synth::SynthEffects fx;
      fx.wall_photo = w.photo;
      if (w.rgb) fx.background_rgb = *w.rgb;
      const double seen = rooms::skin_fraction(synth::render_stereo(
                                                   rf.rig,
                                                   [] {
                                                     synth::HandPose p;
                                                     p.present = false;
                                                     return p;
                                                   }(),
                                                   fx, pf)
                                                   .image[0]);
      const double own = w.photo ? rooms::skin_fraction(*w.photo) : seen;
      std::string what = w.kind == "plain"  ? "no texture, the synthetic default (70, 90, 110)"
                         : w.kind == "skin" ? "no texture, the hand's own colour (224, 172, 140)"
                                            : "";
      for (const rooms::PhotoEntry& p : rooms::photo_catalogue())
        if (p.file == w.name) what = p.what;
      photo_json.push_back({{"wall", w.name},
                            {"kind", w.kind},
                            {"what", what},
                            {"skin_fraction_photo", own},
                            {"skin_fraction_seen", seen}});
      photo_table += "| " + w.name + " | " + w.kind + " | " + what + " | " + pct(own) + " | " + pct(seen) + " |\n";
    }

    std::string set_table = table_header("set"), wall_table = table_header("wall");
    for (const rooms::Summary& s : sets) set_table += table_row(s);
    for (const rooms::Summary& s : per_wall) wall_table += table_row(s);
    std::cout << "Per set:\n\n"
              << set_table << "\nPer wall (its runs with a hand and without):\n\n"
              << wall_table << "\nWalls:\n\n"
              << photo_table << "\n"
              << results.size() << " runs in " << int(seconds) << " s\n";

    if (!json_file.empty()) {
      ordered_json j;
      j["plan"] = {{"rig", rig_file},
                   {"photos", photos.string()},
                   {"camera", plan.camera},
                   {"frames", plan.frames},
                   {"hand_free", plan.hand_free},
                   {"no_hand_frames", plan.no_hand_frames},
                   {"seed", plan.seed},
                   {"held_back_seed", plan.held_back_seed},
                   {"noise_sigma", plan.noise_sigma},
                   {"hand_set", "arm"},
                   {"render_threads", threads},
                   {"seconds", seconds}};
      ordered_json desc = ordered_json::object();
      for (const auto& [name, what] : rooms::set_descriptions()) desc[name] = what;
      j["set_descriptions"] = desc;
      j["sets"] = ordered_json::array();
      for (const rooms::Summary& s : sets) j["sets"].push_back(to_json(s));
      j["walls"] = ordered_json::array();
      for (std::size_t i = 0; i < per_wall.size(); ++i) {
        ordered_json w = to_json(per_wall[i]);
        w["kind"] = photo_json[i]["kind"];
        w["what"] = photo_json[i]["what"];
        w["skin_fraction_photo"] = photo_json[i]["skin_fraction_photo"];
        w["skin_fraction_seen"] = photo_json[i]["skin_fraction_seen"];
        j["walls"].push_back(w);
      }
      j["runs"] = ordered_json::array();
      for (const rooms::RunResult& r : results) {
        ordered_json x = to_json(rooms::summarise(r.set + " " + r.wall + " " + r.path, {&r}));
        x["set"] = r.set;
        x["wall"] = r.wall;
        x["path"] = r.path;
        x["command"] = r.command;
        j["runs"].push_back(x);
      }
      std::ofstream out(json_file);
      if (!(out << j.dump(1) << "\n")) throw std::runtime_error(json_file + ": cannot write");
    }
    return 0;
  } catch (const lippmann::formats::InputError& e) {
    std::cerr << "rooms_eval: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rooms_eval: " << e.what() << "\n";
    return 1;
  }
}

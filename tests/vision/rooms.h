#pragma once
// "Tracking in real rooms" (issue 10): the test data and its measurement.
// A fixed stereo camera in front of a wall (a photograph Debian ships, a plain
// wall, a skin-coloured one), the first frames without a hand, then a hand
// moving along a path; runs with no hand at all, and someone walking behind.
// The tracker under test is vision::StereoTracker as the daemon runs it: one
// tracker per run, frames in order, the rig file's options. Used by
// tests/bench/rooms_eval (the full set, docs/bench/rooms.md) and
// tests/vision/rooms_test (a small version). docs/vision.md, "Rooms".

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/image.h"
#include "common/parallel.h"
#include "synth/sets.h"
#include "vision/tracker.h"

namespace lippmann::rooms {

/// Where opencv-doc puts OpenCV's sample images (the package is in scripts/install-deps.sh).
inline const std::filesystem::path kOpenCvSamples = "/usr/share/doc/opencv-doc/examples/data";

/// One photograph of the set.
struct PhotoEntry {
  std::string file;  ///< name in the photo directory
  bool held_back;    ///< the unseen set: not to tune a method on
  std::string what;  ///< what is in it (why it is in the set)
};

/// The catalogue, in report order: the seen photos first, then the held-back ones.
const std::vector<PhotoEntry>& photo_catalogue();

/// Fraction of the image's pixels that vision::classify_skin with the default
/// SkinParams calls skin (the raw chroma box, before the median filter).
double skin_fraction(const common::BgrImage& image);

/// A wall of the set: a photograph, or a plain colour.
struct Wall {
  std::string name;  ///< the photo's file name, or "plain", "skin"
  std::string kind;  ///< "photo", "held_back", "plain", "skin"
  std::string file;  ///< the photo's full path ("" for a plain wall)
  std::shared_ptr<const common::BgrImage> photo;
  std::optional<std::array<std::uint8_t, 3>> rgb;  ///< a plain wall's colour (none: the set's default)
};

/// The photos of the catalogue from dir (only those named in `only`, when
/// given), then the plain wall (the synth default) and the skin-coloured one
/// (the hand's own colour). Throws formats::InputError naming a missing photo.
std::vector<Wall> load_walls(const std::filesystem::path& dir, const std::vector<std::string>& only = {});

struct Plan {
  int frames = 40;                    ///< per run
  int hand_free = 8;                  ///< the first frames of a run with a hand have none
  int no_hand_frames = 20;            ///< per run without a hand
  std::uint32_t seed = 21;            ///< poses and noise of the seen walls
  std::uint32_t held_back_seed = 37;  ///< of the held-back photos: unseen poses too
  double noise_sigma = 2;             ///< sensor noise of every run (a real camera's)
  std::vector<synth::SynthPath> paths{synth::SynthPath::sweep, synth::SynthPath::circle, synth::SynthPath::random};
  std::vector<std::string> person_walls{"plain", "home.jpg", "building.jpg"};  ///< runs with someone walking behind
  /// The cameras: "clean" (ideal) or a synth::parse_camera_model name; each
  /// run's webcams are seeded by its seed.
  std::string camera = "clean";
};

/// One run: what to render, and the `lippmann synth` command that writes the same frames.
struct Run {
  std::string set;   ///< the report's row (see kSets in rooms.cpp)
  std::string wall;  ///< Wall::name
  std::string path;  ///< "sweep", "circle", "random" ("-" without a hand)
  std::vector<synth::SynthSample> samples;
  std::string command;  ///< lippmann synth ... (--rig and --out left out)
};

/// Every run of the plan over the walls: per wall and path a run with a hand
/// (set "photos", "held_back", "plain_wall" or "skin_wall"), per wall a run
/// without a hand ("no_hand"), and on the person walls a run with a hand and
/// one without, someone walking behind ("person_behind_hand", "no_hand_person").
/// The hand is the arm set's (a forearm crosses the bottom border).
std::vector<Run> plan_runs(const vision::Rig& rig, const std::vector<Wall>& walls, const Plan& plan);

/// What the tracker did on one run.
struct RunResult {
  std::string set, wall, path, command;
  int frames = 0;
  int visible = 0;                      ///< frames whose tip projects inside both images
  int detected = 0;                     ///< of those, status ok
  int within_10mm = 0;                  ///< of those, ok and within 10 mm of the truth
  std::vector<double> error_mm;         ///< 3D error of each detected visible frame
  int no_hand = 0;                      ///< frames without a hand
  int no_hand_ok = 0;                   ///< of those, a tip reported (status ok)
  int beyond_reach = 0;                 ///< ok tips (any frame) deeper than 650 mm: on the wall, not on a hand
  std::map<std::string, int> statuses;  ///< every frame's status
  std::vector<double> track_us;
};

/// Renders the run frame by frame and tracks it with one tracker (as the daemon does).
/// With `trace`, one line per frame goes to it (status, the background
/// models' state, the candidates, the error): for finding out why a run fails.
RunResult run_tracker(const vision::Rig& rig, const vision::TrackerConfig& config, const Run& run,
                      const common::ParallelFor& pf = {}, std::ostream* trace = nullptr);

/// Figures of a group of runs (a set, or one wall).
struct Summary {
  std::string name;
  int runs = 0, frames = 0, visible = 0, detected = 0, within_10mm = 0, no_hand = 0, no_hand_ok = 0, beyond_reach = 0;
  std::optional<double> median_mm, p90_mm;  ///< none without a detected frame
  std::optional<double> track_us_median;
  std::map<std::string, int> statuses;
  double detection() const { return visible > 0 ? double(detected) / visible : 0.0; }
  double within_10mm_rate() const { return visible > 0 ? double(within_10mm) / visible : 0.0; }
  double no_hand_ok_rate() const { return no_hand > 0 ? double(no_hand_ok) / no_hand : 0.0; }
};
Summary summarise(const std::string& name, const std::vector<const RunResult*>& results);

/// The nearest-rank quantile q of v (as the accuracy tests take it); none when v is empty.
std::optional<double> quantile(std::vector<double> v, double q);

/// The report's sets in order, with what each one is.
const std::vector<std::pair<std::string, std::string>>& set_descriptions();

}  // namespace lippmann::rooms

// lippmann track --rig RIG.toml --left L --right R [--json] [--filter] [--fps N]
//                [--background BL,BR | --no-background] [--timestamps FILE]
// L and R: an image file, a directory of images (sorted by name) or a video file.
// FILE: each pair's exposure midpoints, one line "LEFT_NS RIGHT_NS" a pair
// (formats/pair_times_file.h); without it the two views of a pair are taken
// as simultaneous, at frame / fps.
// Over a sequence the background model runs as in the daemon: its first
// frames are `learning` unless --background gives it a pair without a hand.
// A single pair without --background is tracked on colour alone.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/image_io_any.h"
#include "formats/pair_times_file.h"
#include "formats/rig_file.h"
#include "service/cli/commands.h"
#include "vision/one_euro.h"
#include "vision/tracker.h"

namespace lippmann::cli {
namespace {

namespace fs = std::filesystem;

bool is_image_name(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".ppm" || e == ".pgm" || e == ".tif" ||
         e == ".tiff";
}

// A still image as BGR, within the image limits (formats/image_io.h).
cv::Mat read_image(const fs::path& file) {
  common::BgrImage img = formats::load_any_bgr_image(file);
  return cv::Mat(img.height, img.width, CV_8UC3, img.pixels.data()).clone();
}

// One camera's frames: a list of image files or a video.
class FrameSource {
 public:
  FrameSource(const std::string& option, const fs::path& path) : option_(option), path_(path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      for (const auto& e : fs::directory_iterator(path))
        if (e.is_regular_file() && is_image_name(e.path())) files_.push_back(e.path());
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw formats::InputError(option + " " + path.string() + ": no image files in the directory");
      count_ = long(files_.size());
    } else if (fs::is_regular_file(path, ec) && is_image_name(path)) {
      files_.push_back(path);
      count_ = 1;
    } else if (fs::is_regular_file(path, ec)) {
      video_ = std::make_unique<cv::VideoCapture>(path.string());
      if (!video_->isOpened())
        throw formats::InputError(option + " " + path.string() + ": not an image, a directory or a readable video");
      const double n = video_->get(cv::CAP_PROP_FRAME_COUNT);
      count_ = n > 0 ? long(n) : -1;
    } else {
      throw formats::InputError(option + " " + path.string() + ": no such file or directory");
    }
  }

  long count() const { return count_; }  // -1: unknown (a stream)

  /// The next frame as BGR, or false at the end. name receives what to blame.
  bool next(cv::Mat& bgr, std::string& name) {
    if (!video_) {
      if (index_ >= files_.size()) return false;
      name = files_[index_].string();
      bgr = read_image(files_[index_]);
      ++index_;
      return true;
    }
    name = path_.string() + " frame " + std::to_string(index_);
    ++index_;
    if (!video_->read(bgr) || bgr.empty()) return false;
    if (bgr.type() != CV_8UC3) throw formats::InputError(name + ": not an 8-bit colour frame");
    return true;
  }

 private:
  std::string option_;
  fs::path path_;
  std::vector<fs::path> files_;
  std::unique_ptr<cv::VideoCapture> video_;
  std::size_t index_ = 0;
  long count_ = 0;
};

nlohmann::ordered_json px_json(const std::optional<vision::Vec2>& p) {
  return p ? nlohmann::ordered_json::array({p->x, p->y}) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json candidates_json(const std::vector<vision::TipCandidate>& cands) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& c : cands)
    a.push_back({{"px", {c.px.x, c.px.y}},
                 {"score", c.score},
                 {"distance_px", c.distance_px},
                 {"prominence_px", c.prominence_px}});
  return a;
}

common::ImageView bgr_view(const cv::Mat& m) {
  return {m.data, m.cols, m.rows, m.step[0], common::PixelFormat::bgr8};
}

/// The image must have the rig's size; name is what to blame.
void check_rig_size(const cv::Mat& m, const std::string& name, const vision::Rig& rig, const std::string& rig_file) {
  if (m.cols != rig.width_px || m.rows != rig.height_px)
    throw formats::InputError(name + ": image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                              " but the rig (" + rig_file + ") has image_px = [" + std::to_string(rig.width_px) + ", " +
                              std::to_string(rig.height_px) + "]");
}

/// The times file has a line for each of `pairs` pairs: no fewer, and when
/// the sequence is `complete` (not still going on), no more.
void check_times_count(const std::vector<formats::PairTimesLine>& times, const std::string& file, long pairs,
                       bool complete) {
  if (times.empty()) return;
  const auto n = long(times.size());
  const std::string of_the_file = " of the file's " + std::to_string(n) + " pairs of times, but the sequence has ";
  if (pairs > n)
    formats::throw_input(
        file, "line " + std::to_string(times.back().line), "",
        "the last" + of_the_file + (complete ? std::to_string(pairs) : "more") + " pairs: one line a pair");
  if (complete && pairs < n)
    formats::throw_input(file, "line " + std::to_string(times[std::size_t(pairs)].line), "",
                         "pair " + std::to_string(pairs + 1) + of_the_file + "only " + std::to_string(pairs) +
                             " pairs: one line a pair");
}

/// When pair `frame` was taken: its line of the file, else both views at frame / fps.
vision::PairTimes pair_times(const std::vector<formats::PairTimesLine>& times, const std::string& file, long frame,
                             double fps) {
  if (times.empty()) {
    const auto t_ns = std::int64_t(std::llround(double(frame) * 1e9 / fps));
    return {.left_ns = t_ns, .right_ns = t_ns};
  }
  check_times_count(times, file, frame + 1, false);
  return times[std::size_t(frame)].times;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(std::lround(q * double(v.size() - 1))))];
}

}  // namespace

void add_track(CLI::App& app) {
  auto* cmd = app.add_subcommand(kTrackCommand.name, kTrackCommand.summary);
  struct Opts {
    std::string rig, left, right, timestamps;
    bool json = false, filter = false, no_background = false;
    double fps = 30;
    std::vector<std::string> background;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--rig", o->rig, "Rig file (TOML)")->required();
  cmd->add_option("--left", o->left, "Left camera: image, directory of images or video")->required();
  cmd->add_option("--right", o->right, "Right camera: image, directory of images or video")->required();
  cmd->add_flag("--json", o->json, "One JSON object per pair, then a summary object");
  cmd->add_flag("--filter", o->filter, "Also report the One Euro filtered tip (tip_filtered_mm)");
  cmd->add_option("--fps", o->fps, "Frame rate: the pairs' times without --timestamps")->check(CLI::PositiveNumber);
  cmd->add_option("--timestamps", o->timestamps,
                  "Each pair's exposure midpoints, one line LEFT_NS RIGHT_NS a pair ('#' comments)");
  cmd->add_option("--background", o->background,
                  "A pair without a hand, LEFT,RIGHT: the room the background model starts from")
      ->delimiter(',')
      ->expected(2);
  cmd->add_flag("--no-background", o->no_background, "Colour alone: no background model");
  cmd->callback([o] {
    const formats::RigFile rf = formats::load_rig_file(o->rig);
    FrameSource left("--left", o->left), right("--right", o->right);
    if (left.count() >= 0 && right.count() >= 0 && left.count() != right.count())
      throw formats::InputError("--left " + o->left + " has " + std::to_string(left.count()) + " frames but --right " +
                                o->right + " has " + std::to_string(right.count()));
    if (o->no_background && !o->background.empty())
      throw formats::InputError("--background and --no-background: choose one");
    const std::vector<formats::PairTimesLine> file_times =
        o->timestamps.empty() ? std::vector<formats::PairTimesLine>{} : formats::read_pair_times(o->timestamps);
    // Counts known up front: a file of the wrong length is refused before any pair is tracked.
    if (left.count() >= 0) check_times_count(file_times, o->timestamps, left.count(), true);
    vision::TrackerConfig config = rf.tracker;
    // One still pair and no room given: nothing to learn the room from.
    if (o->no_background || (o->background.empty() && left.count() == 1 && right.count() == 1))
      config.background.enabled = false;
    vision::StereoTracker tracker(rf.rig, config);
    if (!o->background.empty() && config.background.enabled) {
      cv::Mat room[2];
      for (int c = 0; c < 2; ++c) {
        const std::string& name = o->background[std::size_t(c)];
        try {
          room[c] = read_image(name);
        } catch (const formats::InputError& e) {
          throw formats::InputError(std::string("--background ") + e.what());
        }
        check_rig_size(room[c], "--background " + name, rf.rig, o->rig);
      }
      tracker.learn_background(bgr_view(room[0]), bgr_view(room[1]));
    }
    vision::OneEuroFilter3 filter;
    std::map<std::string, long> counts;
    std::vector<double> times;
    long frame = 0;
    cv::Mat l, r;
    std::string lname, rname;
    for (;; ++frame) {
      const bool has_l = left.next(l, lname), has_r = right.next(r, rname);
      if (!has_l && !has_r) break;
      if (has_l != has_r)
        throw formats::InputError("--" + std::string(has_l ? "right" : "left") + " ends at frame " +
                                  std::to_string(frame) + " but the other camera goes on: mismatched inputs");
      check_rig_size(l, lname, rf.rig, o->rig);
      check_rig_size(r, rname, rf.rig, o->rig);
      const vision::StereoResult res =
          tracker.track(bgr_view(l), bgr_view(r), pair_times(file_times, o->timestamps, frame, o->fps));
      const std::string status = vision::to_string(res.status);
      ++counts[status];
      times.push_back(res.track_us);
      std::optional<vision::Vec3> filtered;
      if (o->filter) {
        if (res.tip_mm)
          filtered = filter.filter(*res.tip_mm, double(res.tip_time_ns) * 1e-9);
        else
          filter.reset();
      }
      if (o->json) {
        nlohmann::ordered_json j = {
            {"frame", frame},
            {"status", status},
            {"left", px_json(res.left_px)},
            {"right", px_json(res.right_px)},
            {"tip_mm", res.tip_mm ? nlohmann::ordered_json::array({res.tip_mm->x, res.tip_mm->y, res.tip_mm->z})
                                  : nlohmann::ordered_json(nullptr)},
            {"tip_time_ns", res.tip_mm ? nlohmann::ordered_json(res.tip_time_ns) : nlohmann::ordered_json(nullptr)},
            {"candidates",
             {{"left", candidates_json(res.left_candidates)}, {"right", candidates_json(res.right_candidates)}}},
            {"epipolar_error_px", res.epipolar_error_px},
            {"roi", {res.left_roi, res.right_roi}},
            {"track_us", res.track_us}};
        if (o->filter)
          j["tip_filtered_mm"] = filtered ? nlohmann::ordered_json::array({filtered->x, filtered->y, filtered->z})
                                          : nlohmann::ordered_json(nullptr);
        std::cout << j.dump() << "\n";
      } else {
        std::cout << "frame " << frame << ": " << status;
        if (res.tip_mm) std::cout << "  tip " << res.tip_mm->x << " " << res.tip_mm->y << " " << res.tip_mm->z << " mm";
        std::cout << "  (" << res.track_us << " us)\n";
      }
    }
    check_times_count(file_times, o->timestamps, frame, true);
    const long ok = counts.contains("ok") ? counts["ok"] : 0;
    // A run that never let the room settle: unrelated pairs (each its own
    // scene), or a camera that moved all along. Say what to do about it.
    std::string hint;
    if (config.background.enabled && frame >= 2) {
      const long learning = counts.contains("learning") ? counts["learning"] : 0;
      const long relearned = tracker.background(0).relearned() + tracker.background(1).relearned();
      if (frame >= 3 && 2 * relearned >= frame)
        hint = "the room never settled (" + std::to_string(learning) + " of " + std::to_string(frame) +
               " pairs learning, the room model started again " + std::to_string(relearned) +
               " times): the pairs look unrelated, not one fixed camera's sequence; --no-background tracks each "
               "pair on colour alone";
      else if (learning == frame)
        hint =
            "every pair was learning (the room model needs a few still frames of the room first): --background "
            "gives it a pair without the hand, --no-background tracks on colour alone";
    }
    if (!hint.empty()) std::cerr << "lippmann track: " << hint << "\n";
    if (o->json) {
      nlohmann::ordered_json s = {{"summary", true},
                                  {"frames", frame},
                                  {"ok", ok},
                                  {"detection_rate", frame > 0 ? double(ok) / double(frame) : 0.0},
                                  {"status_counts", counts},
                                  {"track_us_median", percentile(times, 0.5)},
                                  {"track_us_p90", percentile(times, 0.9)}};
      if (!hint.empty()) s["hint"] = hint;
      std::cout << s.dump() << "\n";
    } else {
      std::cout << frame << " pairs, " << ok << " ok, median " << percentile(times, 0.5) << " us per pair\n";
    }
  });
}

}  // namespace lippmann::cli

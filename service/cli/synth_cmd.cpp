// lippmann synth --rig RIG --out DIR [--frames N] [--path random|sweep|circle]
//                [--set easy|arm|hard] [--seed S] [--threads N]
//                [--background PHOTO [--background-width-mm W]] [--wall-rgb R,G,B]
//                [--hand-free N | --no-hand] [--person] [--noise SIGMA]
//                [--camera clean|webcam|webcam-jumping|...] (synth/webcam.h)
// Writes DIR/left/NNNNNN.png, DIR/right/NNNNNN.png and DIR/truth.jsonl (one
// JSON object per frame: whether a hand is there, the exact fingertip and its
// projections; null on frames without a hand), plus DIR/rig.toml (the rig
// that describes the images). The room options (a photo on the wall, frames
// without a hand, someone walking behind) are synth::RoomOptions. With a
// webcam model the images are what the camera delivers (MJPEG decoded); a
// camera that sends YUYV is written as the colour it converted, and
// truth.jsonl says each side's wire.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/rig_file.h"
#include "service/cli/commands.h"
#include "service/thread_pool.h"
#include "synth/sets.h"

namespace lippmann::cli {
namespace {

std::array<std::uint8_t, 3> parse_rgb(const std::string& option, const std::string& text) {
  std::array<std::uint8_t, 3> rgb{};
  std::size_t pos = 0;
  auto invalid = [&] {
    return formats::InputError(option + " " + text + ": must be three levels R,G,B from 0 to 255");
  };
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? text.find(',', pos) : text.size();
    const std::string part = end == std::string::npos ? std::string() : text.substr(pos, end - pos);
    int v = -1;
    try {
      std::size_t used = 0;
      v = std::stoi(part, &used);
      if (used != part.size()) v = -1;
    } catch (const std::exception&) {
      v = -1;
    }
    if (v < 0 || v > 255 || end == std::string::npos) throw invalid();
    rgb[std::size_t(k)] = std::uint8_t(v);
    pos = end + 1;
  }
  return rgb;
}

}  // namespace

void add_synth(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth", "Render a synthetic stereo sequence of a pointing hand with ground truth");
  struct Opts {
    std::string rig, out, path = "random", set = "easy", background, wall_rgb, camera = "clean";
    int frames = 40, threads = 0, hand_free = 0;
    unsigned seed = 1;
    double background_width_mm = 2000, noise = -1;
    bool no_hand = false, person = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--rig", o->rig, "Rig file (TOML)")->required();
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->add_option("--frames", o->frames, "Number of stereo pairs")->check(CLI::Range(1, 100000));
  cmd->add_option("--path", o->path, "Fingertip path: random, sweep or circle");
  cmd->add_option("--set", o->set,
                  "Scene: easy (hand only), arm (arm crosses the border), hard (arm, clutter, "
                  "distractors, darker skin, noise)");
  cmd->add_option("--seed", o->seed, "Random seed (poses, layout, noise)");
  cmd->add_option("--threads", o->threads, "Render threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--background", o->background,
                  "Photograph on the wall (PNG or JPEG), centred ahead of the rig, mirrored beyond its edges");
  cmd->add_option("--background-width-mm", o->background_width_mm, "Width the photograph spans on the wall")
      ->check(CLI::Range(10.0, 1e6));
  cmd->add_option("--wall-rgb", o->wall_rgb, "Colour R,G,B of the plain wall (where no photograph is)");
  auto* hand_free =
      cmd->add_option("--hand-free", o->hand_free, "The first N frames have no hand")->check(CLI::Range(0, 100000));
  cmd->add_flag("--no-hand", o->no_hand, "No frame has a hand")->excludes(hand_free);
  cmd->add_flag("--person", o->person, "Someone (skin-coloured) walks behind, across the view, over the run");
  cmd->add_option("--noise", o->noise, "Sensor noise sigma (8-bit levels) instead of the set's")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--camera", o->camera,
                  std::string("The cameras: ") + synth::camera_model_names() +
                      " (auto-exposure, white balance, flicker, vignetting, blur, YUYV or MJPEG; docs/vision.md)");
  cmd->callback([o] {
    const formats::RigFile rf = formats::load_rig_file(o->rig);
    const auto set = synth::parse_synth_set(o->set);
    if (!set) throw formats::InputError("--set " + o->set + ": must be easy, arm or hard");
    const auto path = synth::parse_synth_path(o->path);
    if (!path) throw formats::InputError("--path " + o->path + ": must be random, sweep or circle");
    synth::RoomOptions room;
    if (!o->background.empty())  // InputError naming the file when it cannot be read
      room.wall_photo = std::make_shared<const common::BgrImage>(formats::load_bgr_image(o->background));
    room.wall_photo_width_mm = o->background_width_mm;
    if (!o->wall_rgb.empty()) room.wall_rgb = parse_rgb("--wall-rgb", o->wall_rgb);
    room.hand_free_frames = o->hand_free;
    room.no_hand = o->no_hand;
    room.person = o->person;
    if (o->noise >= 0) room.noise_sigma = o->noise;
    const auto camera = synth::parse_camera_model(o->camera);
    if (!camera) throw formats::InputError("--camera " + o->camera + ": must be " + synth::camera_model_names());
    if (*camera) {
      synth::WebcamModel m = **camera;
      m.seed = o->seed;
      room.camera = std::make_shared<const synth::WebcamModel>(m);
    }
    const std::vector<synth::SynthSample> seq = synth::synth_sequence(rf.rig, *set, *path, o->frames, o->seed, room);
    const int threads = o->threads > 0 ? o->threads : int(std::max(1u, std::thread::hardware_concurrency()));
    service::ThreadPool pool(threads);
    const std::filesystem::path out(o->out);
    std::filesystem::create_directories(out / "left");
    std::filesystem::create_directories(out / "right");
    std::ofstream truth(out / "truth.jsonl");
    if (!truth) throw std::runtime_error((out / "truth.jsonl").string() + ": cannot write");
    vision::Rig described = rf.rig;
    for (int f = 0; f < o->frames; ++f) {
      const synth::SynthSample& s = seq[std::size_t(f)];
      const synth::StereoFrame frame = synth::render_stereo(rf.rig, s.pose, s.effects, pool.parallel_for());
      described = frame.rig;
      char name[32];
      static_cast<void>(std::snprintf(name, sizeof name, "%06d.png", f));  // any int fits
      const char* sides[2] = {"left", "right"};
      nlohmann::ordered_json px[2];
      for (int c = 0; c < 2; ++c) {
        const common::BgrImage& img = frame.image[std::size_t(c)];
        cv::Mat m(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.pixels.data()));
        const std::filesystem::path file = out / sides[c] / name;
        if (!cv::imwrite(file.string(), m)) throw std::runtime_error(file.string() + ": cannot write image");
        const auto& p = frame.tip_px[std::size_t(c)];
        px[c] = p ? nlohmann::ordered_json::array({p->x, p->y}) : nlohmann::ordered_json(nullptr);
      }
      const vision::Vec3 d = vision::normalized(s.pose.direction);
      const nlohmann::ordered_json none(nullptr);  // a frame without a hand has no truth
      nlohmann::ordered_json row{
          {"frame", f},
          {"left_file", std::string("left/") + name},
          {"right_file", std::string("right/") + name},
          {"hand", frame.hand},
          {"tip_mm",
           frame.hand ? nlohmann::ordered_json::array({frame.tip_mm.x, frame.tip_mm.y, frame.tip_mm.z}) : none},
          {"direction", frame.hand ? nlohmann::ordered_json::array({d.x, d.y, d.z}) : none},
          {"finger_radius_mm", frame.hand ? nlohmann::ordered_json(s.pose.finger_radius_mm) : none},
          {"left", px[0]},
          {"right", px[1]}};
      if (s.effects.person) row["person_x_mm"] = s.effects.person->x_mm;
      if (s.effects.webcam) {
        const char* wires[2];
        for (int c = 0; c < 2; ++c) {
          const synth::WebcamFrame w = synth::webcam_frame(*s.effects.webcam, c, s.effects.frame_index);
          wires[c] = w.wire == synth::WebcamWire::mjpeg ? "mjpeg" : w.wire == synth::WebcamWire::yuyv ? "yuyv" : "bgr";
        }
        row["wire"] = {{"left", wires[0]}, {"right", wires[1]}};
      }
      truth << row.dump() << "\n";
    }
    std::string how = "lippmann synth --set " + o->set + " --path " + o->path + " --seed " + std::to_string(o->seed);
    if (!o->background.empty())
      how += " --background " + o->background + " --background-width-mm " + std::to_string(o->background_width_mm);
    if (!o->wall_rgb.empty()) how += " --wall-rgb " + o->wall_rgb;
    if (o->no_hand) how += " --no-hand";
    if (o->hand_free > 0) how += " --hand-free " + std::to_string(o->hand_free);
    if (o->person) how += " --person";
    if (o->noise >= 0) how += " --noise " + std::to_string(o->noise);
    if (o->camera != "clean") how += " --camera " + o->camera;
    formats::save_rig_file(out / "rig.toml", described,
                           "Rig of the synthetic sequence in this directory (" + how + ")");
    std::cout << "wrote " << o->frames << " stereo pairs and truth.jsonl to " << out.string() << "\n";
  });
}

}  // namespace lippmann::cli

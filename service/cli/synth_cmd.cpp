// lippmann synth --rig RIG --out DIR [--frames N] [--path random|sweep|circle]
//                [--set easy|arm|hard] [--seed S] [--threads N]
// Writes DIR/left/NNNNNN.png, DIR/right/NNNNNN.png and DIR/truth.jsonl (one
// JSON object per frame: the exact fingertip and its projections), plus
// DIR/rig.toml (the rig that describes the images).

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "service/cli/commands.h"
#include "formats/errors.h"
#include "formats/rig_file.h"
#include "service/thread_pool.h"
#include "synth/sets.h"

namespace lippmann::cli {

void add_synth(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth", "Render a synthetic stereo sequence of a pointing hand with ground truth");
  struct Opts {
    std::string rig, out, path = "random", set = "easy";
    int frames = 40, threads = 0;
    unsigned seed = 1;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--rig", o->rig, "Rig file (TOML)")->required();
  cmd->add_option("--out", o->out, "Output directory")->required();
  cmd->add_option("--frames", o->frames, "Number of stereo pairs")->check(CLI::Range(1, 100000));
  cmd->add_option("--path", o->path, "Fingertip path: random, sweep or circle");
  cmd->add_option("--set", o->set, "Scene: easy (hand only), arm (arm crosses the border), hard (arm, clutter, "
                                   "distractors, darker skin, noise)");
  cmd->add_option("--seed", o->seed, "Random seed (poses, layout, noise)");
  cmd->add_option("--threads", o->threads, "Render threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->callback([o] {
    const formats::RigFile rf = formats::load_rig_file(o->rig);
    const auto set = synth::parse_synth_set(o->set);
    if (!set) throw formats::InputError("--set " + o->set + ": must be easy, arm or hard");
    const auto path = synth::parse_synth_path(o->path);
    if (!path) throw formats::InputError("--path " + o->path + ": must be random, sweep or circle");
    const std::vector<synth::SynthSample> seq = synth::synth_sequence(rf.rig, *set, *path, o->frames, o->seed);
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
      std::snprintf(name, sizeof name, "%06d.png", f);
      const char* sides[2] = {"left", "right"};
      nlohmann::ordered_json px[2];
      for (int c = 0; c < 2; ++c) {
        const vision::BgrImage& img = frame.image[std::size_t(c)];
        cv::Mat m(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.pixels.data()));
        const std::filesystem::path file = out / sides[c] / name;
        if (!cv::imwrite(file.string(), m)) throw std::runtime_error(file.string() + ": cannot write image");
        const auto& p = frame.tip_px[std::size_t(c)];
        px[c] = p ? nlohmann::ordered_json::array({p->x, p->y}) : nlohmann::ordered_json(nullptr);
      }
      const vision::Vec3 d = vision::normalized(s.pose.direction);
      truth << nlohmann::ordered_json({{"frame", f},
                               {"left_file", std::string("left/") + name},
                               {"right_file", std::string("right/") + name},
                               {"tip_mm", {frame.tip_mm.x, frame.tip_mm.y, frame.tip_mm.z}},
                               {"direction", {d.x, d.y, d.z}},
                               {"finger_radius_mm", s.pose.finger_radius_mm},
                               {"left", px[0]},
                               {"right", px[1]}})
                   .dump()
            << "\n";
    }
    formats::save_rig_file(out / "rig.toml", described,
                           "Rig of the synthetic sequence in this directory (lippmann synth --set " + o->set +
                               " --path " + o->path + " --seed " + std::to_string(o->seed) + ")");
    std::cout << "wrote " << o->frames << " stereo pairs and truth.jsonl to " << out.string() << "\n";
  });
}

}  // namespace lippmann::cli

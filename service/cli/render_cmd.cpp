// lippmann render --scene FILE --out EIA.png [--move NAME=X,Y,Z] [--supersample N]
//                 [--threads N] [--bench N] [--gpu]
// The CPU renderer draws here; with --gpu the job goes to `gpu` (render_run.h).

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>

#include "formats/errors.h"
#include "render/cpu_renderer.h"
#include "service/cli/commands.h"
#include "service/cli/render_run.h"
#include "service/cli/scene_option.h"
#include "service/thread_pool.h"

namespace lippmann::cli {
namespace {

LayerMove parse_move(const formats::LoadedScene& s, const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos) throw formats::InputError("--move " + spec + ": expected NAME=X,Y,Z (mm)");
  const std::string name = spec.substr(0, eq);
  const int idx = render::find_layer(s.scene, name);
  if (idx < 0) throw formats::InputError("--move " + spec + ": the scene has no layer '" + name + "'");
  double v[3];
  std::size_t pos = eq + 1;
  for (int k = 0; k < 3; ++k) {
    const auto end = k < 2 ? spec.find(',', pos) : spec.size();
    std::size_t used = 0;
    try {
      if (end == std::string::npos) throw std::invalid_argument("");
      const std::string part = spec.substr(pos, end - pos);
      v[k] = std::stod(part, &used);
      if (used != part.size() || !std::isfinite(v[k])) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw formats::InputError("--move " + spec + ": expected NAME=X,Y,Z with three finite numbers");
    }
    pos = end + 1;
  }
  return {idx, v[0], v[1], v[2]};
}

}  // namespace

void add_render(CLI::App& app, GpuRender gpu) {
  auto* cmd = app.add_subcommand("render", "Compute the elemental image array of a scene");
  struct Opts {
    std::string scene, out;
    std::vector<std::string> moves;
    int supersample = 0, threads = 0, bench = 0;
    bool gpu = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--scene", o->scene, "Scene file (default: the built-in default scene)");
  cmd->add_option("--out", o->out, "Output PNG, at the panel's resolution");
  cmd->add_option("--move", o->moves, "Move a layer: NAME=X,Y,Z in mm (repeatable)");
  cmd->add_option("--supersample", o->supersample, "N x N rays per pixel (overrides the scene)")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--threads", o->threads, "Render threads (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_option("--bench", o->bench, "Render N frames after a warm-up; print one JSON line")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--gpu", o->gpu, "Render with the GPU (GLES 3 through headless EGL); --bench adds gpu_renderer");
  cmd->callback([o, gpu = std::move(gpu)] {
    if (o->out.empty() && o->bench == 0) throw formats::InputError("render: give --out FILE, --bench N, or both");
    RenderJob job;
    job.scene = load_scene_or_default(o->scene);
    for (const std::string& m : o->moves) job.moves.push_back(parse_move(job.scene, m));
    job.effects = job.scene.effects;
    job.out = o->out;
    job.bench = o->bench;
    job.threads = o->threads > 0 ? o->threads : std::max(1, int(std::thread::hardware_concurrency()));
    if (o->supersample > 0) job.effects.supersample = o->supersample;
    if (o->gpu) {
      gpu(job);
      return;
    }
    service::ThreadPool pool(job.threads);
    render::CpuRenderer r(job.scene.scene, job.effects, pool.parallel_for());
    run_render(r, job, "cpu", nlohmann::json::object(), false);
  });
}

}  // namespace lippmann::cli

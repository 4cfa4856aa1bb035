// lippmann render --scene FILE --out EIA.png [--move NAME=X,Y,Z] [--supersample N]
//                 [--threads N] [--bench N] [--gpu]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "render/cpu_renderer.h"
#include "render/gpu/gpu_renderer.h"
#include "service/cli/commands.h"
#include "service/cli/scene_option.h"
#include "service/thread_pool.h"

namespace lippmann::cli {
namespace {

struct Move {
  int layer;
  double x, y, z;
};

Move parse_move(const formats::LoadedScene& s, const std::string& spec) {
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

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

void add_render(CLI::App& app) {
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
  cmd->callback([o] {
    if (o->out.empty() && o->bench == 0) throw formats::InputError("render: give --out FILE, --bench N, or both");
    formats::LoadedScene s = load_scene_or_default(o->scene);
    std::vector<Move> moves;
    for (const std::string& m : o->moves) moves.push_back(parse_move(s, m));
    render::Effects fx = s.effects;
    if (o->supersample > 0) fx.supersample = o->supersample;
    const int threads = o->threads > 0 ? o->threads : std::max(1, int(std::thread::hardware_concurrency()));
    service::ThreadPool pool(threads);
    // The same options and output for both renderers (they share the API).
    // A GPU move only sets uniforms: its cost includes the redraw of the frame.
    auto run = [&](auto& r, const char* renderer_name, const nlohmann::json& extra, bool render_after_move) {
      for (const Move& m : moves) {
        const render::MoveResult res = r.move_layer(m.layer, m.x, m.y, m.z);
        if (!res.ok) throw formats::InputError("--move: " + res.error);
      }
      r.render();
      if (!o->out.empty()) formats::save_image(o->out, r.frame());
      if (o->bench > 0) {
        using clock = std::chrono::steady_clock;
        auto ms_since = [](clock::time_point t0) {
          return std::chrono::duration<double, std::milli>(clock::now() - t0).count();
        };
        for (int i = 0; i < 3; ++i) r.render();  // warm-up
        std::vector<double> full, move;
        for (int i = 0; i < o->bench; ++i) {
          const auto t0 = clock::now();
          r.render();
          full.push_back(ms_since(t0));
        }
        const int inter = render::interactive_layer(s.scene);
        long long moved_px = 0;
        if (inter >= 0) {
          const render::Layer base = r.layer(inter);
          for (int i = 0; i < o->bench; ++i) {
            const double a = 2.0 * M_PI * i / 60.0;  // a 5 mm circle, one turn per 60 frames
            const auto t0 = clock::now();
            const auto res = r.move_layer(inter, base.center_x_mm + 5.0 * std::cos(a),
                                          base.center_y_mm + 5.0 * std::sin(a), base.depth_mm);
            if (render_after_move) r.render();
            move.push_back(ms_since(t0));
            moved_px += res.pixels_recomputed;
          }
        }
        nlohmann::json j = {
            {"frames", o->bench},
            {"median_ms", median(full)},
            {"min_ms", *std::min_element(full.begin(), full.end())},
            {"threads", threads},
            {"supersample", fx.supersample},
            {"panel_px", {s.scene.display.panel_w_px, s.scene.display.panel_h_px}},
            {"effects", {{"occlusion", fx.occlusion}, {"alpha", fx.alpha}, {"viewer_distance", fx.viewer_distance}}},
            {"renderer", renderer_name}};
        if (inter >= 0) {
          j["move_median_ms"] = median(move);
          j["move_pixels_mean"] = double(moved_px) / o->bench;
        }
        j.update(extra);
        std::cout << j.dump() << std::endl;
      }
    };
    if (o->gpu) {
      auto ctx = render::gpu::EglContext::headless();
      render::gpu::GpuRenderer r(*ctx, s.scene, fx);
      run(r, "gpu",
          {{"gpu_renderer", ctx->info().gl_renderer}, {"egl_platform", render::gpu::to_string(ctx->info().platform)}},
          true);
      return;
    }
    render::CpuRenderer r(s.scene, fx, pool.parallel_for());
    run(r, "cpu", nlohmann::json::object(), false);
  });
}

}  // namespace lippmann::cli

#pragma once
// One `lippmann render` run, whichever renderer draws it: the CPU renderer
// (render_cmd.cpp) or, for --gpu, the GPU renderer (render_gpu.cpp, in
// lippmann-hw: hand_over.h). Both share the renderer API, so the options and
// the output are the same.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "render/renderer.h"
#include "render/scene.h"

namespace lippmann::cli {

/// A --move: the layer's index and its new centre, mm.
struct LayerMove {
  int layer;
  double x, y, z;
};

/// What the command line asks for, with the scene loaded and checked.
struct RenderJob {
  formats::LoadedScene scene;
  std::vector<LayerMove> moves;
  render::Effects effects;
  std::string out;  ///< PNG to write; empty: none
  int bench = 0;    ///< frames to time after a warm-up; 0: no timing
  int threads = 1;  ///< the CPU renderer's threads (--bench reports them)
};

/// Moves the layers, renders, writes job.out and, with job.bench, times full
/// frames and moves of the interactive layer and prints one JSON line (the
/// renderer's own keys in `extra`). A GPU move only sets uniforms, so
/// `render_after_move` includes the redraw in a move's time.
template <class Renderer>
void run_render(Renderer& r, const RenderJob& job, const char* renderer_name, const nlohmann::json& extra,
                bool render_after_move) {
  for (const LayerMove& m : job.moves) {
    const render::MoveResult res = r.move_layer(m.layer, m.x, m.y, m.z);
    if (!res.ok) throw formats::InputError("--move: " + res.error);
  }
  r.render();
  if (!job.out.empty()) formats::save_image(job.out, r.frame());
  if (job.bench == 0) return;
  using clock = std::chrono::steady_clock;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  auto ms_since = [](clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  };
  for (int i = 0; i < 3; ++i) r.render();  // warm-up
  std::vector<double> full, move;
  for (int i = 0; i < job.bench; ++i) {
    const auto t0 = clock::now();
    r.render();
    full.push_back(ms_since(t0));
  }
  const render::Scene& scene = job.scene.scene;
  const int inter = render::interactive_layer(scene);
  long long moved_px = 0;
  if (inter >= 0) {
    const render::Layer base = r.layer(inter);
    for (int i = 0; i < job.bench; ++i) {
      const double a = 2.0 * M_PI * i / 60.0;  // a 5 mm circle, one turn per 60 frames
      const auto t0 = clock::now();
      const auto res = r.move_layer(inter, base.center_x_mm + 5.0 * std::cos(a), base.center_y_mm + 5.0 * std::sin(a),
                                    base.depth_mm);
      if (render_after_move) r.render();
      move.push_back(ms_since(t0));
      moved_px += res.pixels_recomputed;
    }
  }
  const render::Effects& fx = job.effects;
  nlohmann::json j = {
      {"frames", job.bench},
      {"median_ms", median(full)},
      {"min_ms", *std::min_element(full.begin(), full.end())},
      {"threads", job.threads},
      {"supersample", fx.supersample},
      {"panel_px", {scene.display.panel_w_px, scene.display.panel_h_px}},
      {"effects", {{"occlusion", fx.occlusion}, {"alpha", fx.alpha}, {"viewer_distance", fx.viewer_distance}}},
      {"renderer", renderer_name}};
  if (inter >= 0) {
    j["move_median_ms"] = median(move);
    j["move_pixels_mean"] = double(moved_px) / job.bench;
  }
  j.update(extra);
  std::cout << j.dump() << std::endl;
}

}  // namespace lippmann::cli

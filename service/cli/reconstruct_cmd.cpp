// lippmann reconstruct --in EIA.png [--scene FILE] (--depth Z | --view-deg AX,AY |
//                      --scan Z0,Z1,STEP) [--out PLANE.png]
//                      [--true-display FILE] [--true-rotation-deg A]
// The scene's display is the one the EIA was rendered for; --true-display
// (a TOML file with a [display] table, its keys over the scene's) and
// --true-rotation-deg describe the sheet the viewer really looks through, so
// that a registration error's effect can be seen (docs/registration.md).

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "formats/toml_reader.h"
#include "render/reconstruct.h"
#include "service/cli/commands.h"
#include "service/cli/scene_option.h"

namespace lippmann::cli {

void add_reconstruct(CLI::App& app) {
  auto* cmd = app.add_subcommand("reconstruct", "What a viewer would see of an elemental image array");
  struct Opts {
    std::string in, scene, out;
    std::optional<double> depth;
    std::vector<double> view, scan;
    double pitch_mm = 0.0;
    int scale = 4;
    std::string true_display;
    std::optional<double> true_rotation_deg;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--in", o->in, "Elemental image array (PNG)")->required();
  cmd->add_option("--scene", o->scene, "Scene file whose display shows it (default: built-in)");
  auto* depth = cmd->add_option("--depth", o->depth, "Reconstruct the plane at depth Z mm");
  auto* view = cmd->add_option("--view-deg", o->view, "View from direction AX,AY degrees")->delimiter(',')->expected(2);
  auto* scan = cmd->add_option("--scan", o->scan, "Print the elemental-image disagreement for Z0,Z1,STEP (JSON lines)")
                   ->delimiter(',')
                   ->expected(3);
  depth->excludes(view)->excludes(scan);
  view->excludes(scan);
  cmd->add_option("--out", o->out, "Output PNG");
  cmd->add_option("--pitch-mm", o->pitch_mm, "Plane cell size (default: 2 pixel pitches)");
  cmd->add_option("--scale", o->scale, "Magnification of a view image (pixels per lens)")->check(CLI::Range(1, 64));
  cmd->add_option("--true-display", o->true_display,
                  "TOML file whose [display] keys (e.g. rotation_deg, lens_pitch_px) describe the sheet as it "
                  "really sits, over the scene's display");
  cmd->add_option("--true-rotation-deg", o->true_rotation_deg, "The sheet's true rotation (after --true-display)");
  cmd->callback([o] {
    const formats::LoadedScene s = load_scene_or_default(o->scene);
    render::DisplayParams d = s.scene.display;
    if (!o->true_display.empty()) {
      const toml::table table = formats::parse_toml_file(o->true_display);
      formats::TomlReader top(table, o->true_display);
      auto t = top.table("display");
      if (!t) formats::throw_input(o->true_display, "display", "(missing)", "a [display] table is required");
      formats::read_display(*t, d);
      top.reject_unknown();
      for (const auto& issue : render::validate(d))
        formats::throw_input(o->true_display, issue.key, issue.value, issue.message);
    }
    if (o->true_rotation_deg) {
      d.rotation_deg = *o->true_rotation_deg;
      for (const auto& issue : render::validate(d))
        throw formats::InputError("--true-rotation-deg: " + render::to_string(issue));
    }
    const bool vd = s.effects.viewer_distance;
    const render::ImageRGBA8 eia = formats::load_image(o->in);
    if (eia.width != d.panel_w_px || eia.height != d.panel_h_px)
      throw formats::InputError(o->in + ": image is " + std::to_string(eia.width) + "x" + std::to_string(eia.height) +
                                ", the display panel is " + std::to_string(d.panel_w_px) + "x" +
                                std::to_string(d.panel_h_px));
    if (!o->scan.empty()) {
      const double z0 = o->scan[0], z1 = o->scan[1], step = o->scan[2];
      if (!(step > 0) || !std::isfinite(z0) || !std::isfinite(z1) || (z1 - z0) / step > 100000)
        throw formats::InputError("--scan: expected Z0,Z1,STEP with STEP > 0 and at most 100000 steps");
      for (long i = 0;; ++i) {
        // z0 + i * step, not z += step: no rounding error carried from one depth to the next.
        const double z = i == 0 ? z0 : z0 + double(i) * step;
        if (z > z1 + 1e-9) break;
        const auto cost = render::elemental_disagreement(eia, d, z, vd);
        std::cout << nlohmann::json(
                         {{"depth_mm", z}, {"disagreement", cost ? nlohmann::json(*cost) : nlohmann::json(nullptr)}})
                         .dump()
                  << "\n";
      }
      return;
    }
    if (o->out.empty()) throw formats::InputError("reconstruct: --out is required with --depth or --view-deg");
    if (o->depth) {
      if (!std::isfinite(*o->depth) || std::abs(*o->depth) > render::kMaxLayerDepthMm)
        throw formats::InputError("--depth: must be finite and within 10000 mm");
      const double pitch = o->pitch_mm > 0 ? o->pitch_mm : 2.0 * d.pixel_pitch_mm;
      try {
        formats::save_image(o->out, render::reconstruct_plane(eia, d, *o->depth, render::array_grid(d, pitch), vd));
      } catch (const std::invalid_argument& e) {
        throw formats::InputError(std::string("--pitch-mm: ") + e.what());
      }
    } else if (!o->view.empty()) {
      const double ax = o->view[0], ay = o->view[1];
      if (!(std::abs(ax) < 89.0 && std::abs(ay) < 89.0))
        throw formats::InputError("--view-deg: angles must be within (-89, 89) degrees");
      formats::save_image(o->out, render::reconstruct_view(eia, d, ax * M_PI / 180.0, ay * M_PI / 180.0, o->scale));
    } else {
      throw formats::InputError("reconstruct: give --depth Z, --view-deg AX,AY or --scan Z0,Z1,STEP");
    }
  });
}

}  // namespace lippmann::cli

// lippmann optics [--scene FILE] [--json]: what the display can show.

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "render/optics.h"
#include "service/cli/commands.h"
#include "service/cli/scene_option.h"

namespace lippmann::cli {

void add_optics(CLI::App& app) {
  auto* cmd = app.add_subcommand("optics", "Viewing angle, sampling, mode and sharp depth range");
  auto scene = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--scene", *scene, "Scene file (default: the built-in default scene)");
  cmd->add_flag("--json", *json, "Print one JSON object");
  cmd->callback([scene, json] {
    const formats::LoadedScene s = load_scene_or_default(*scene);
    const render::DisplayParams& d = s.scene.display;
    const render::OpticsReport r = render::optics_report(d, s.effects.viewer_distance);
    const render::RegistrationReport reg = render::registration_report(d);
    nlohmann::json layers = nlohmann::json::array();
    std::vector<std::string> warnings;
    for (const render::Layer& l : s.scene.layers) {
      const double spot = render::spot_size_mm(d, l.depth_mm);
      const bool sharp = r.has_sharp_range && l.depth_mm >= r.sharp_min_mm && l.depth_mm <= r.sharp_max_mm;
      layers.push_back({{"name", l.name}, {"depth_mm", l.depth_mm}, {"spot_mm", spot}, {"sharp", sharp}});
      if (!sharp) {
        std::ostringstream w;
        w.precision(4);
        w << "layer '" << l.name << "' at z = " << l.depth_mm << " mm is outside the sharp depth range";
        if (r.has_sharp_range) w << " [" << r.sharp_min_mm << ", " << r.sharp_max_mm << "] mm";
        w << " (spot " << spot << " mm > " << r.spot_limit_mm << " mm)";
        warnings.push_back(w.str());
      }
    }
    if (r.pixels_per_lens < 2.0)
      warnings.emplace_back("fewer than 2 pixels per lens: elemental images cannot carry parallax");
    if (*json) {
      nlohmann::json j = {
          {"viewing_angle_deg", r.viewing_angle_deg},
          {"pixels_per_lens", r.pixels_per_lens},
          {"elemental_pitch_mm", r.elemental_pitch_mm},
          {"mode", render::to_string(r.mode)},
          {"central_depth_mm", r.central_depth_mm ? nlohmann::json(*r.central_depth_mm) : nlohmann::json(nullptr)},
          {"spot_limit_mm", r.spot_limit_mm},
          {"sharp_range_mm",
           r.has_sharp_range ? nlohmann::json({r.sharp_min_mm, r.sharp_max_mm}) : nlohmann::json(nullptr)},
          {"layers", layers},
          {"registration",
           {{"rotation_deg", reg.rotation_deg},
            {"lens_pitch_px", {reg.pitch_px_x, reg.pitch_px_y}},
            {"lens_pitch_measured", reg.pitch_measured},
            {"nominal_pitch_px", reg.nominal_pitch_px},
            {"panel_offset_mm", {reg.offset_x_mm, reg.offset_y_mm}},
            {"corner_shift_px_per_0p1deg", reg.corner_shift_px_per_0p1deg},
            {"corner_shift_lenses_per_0p1deg", reg.corner_shift_lenses_per_0p1deg},
            {"fringe_period_mm_per_0p1deg_error", reg.fringe_mm_per_0p1deg},
            {"fringe_period_mm_per_0p1pct_pitch_error", reg.fringe_mm_per_0p1pct}}},
          {"warnings", warnings}};
      std::cout << j.dump() << "\n";
    } else {
      std::cout.precision(4);
      std::cout << "viewing angle      " << r.viewing_angle_deg << " deg\n"
                << "pixels per lens    " << r.pixels_per_lens << "\n"
                << "elemental pitch    " << r.elemental_pitch_mm << " mm\n"
                << "mode               " << render::to_string(r.mode);
      if (r.central_depth_mm) std::cout << ", central depth " << *r.central_depth_mm << " mm";
      std::cout << "\nsharp depth range  ";
      if (r.has_sharp_range)
        std::cout << "[" << r.sharp_min_mm << ", " << r.sharp_max_mm << "] mm";
      else
        std::cout << "none";
      std::cout << " (spot <= " << r.spot_limit_mm << " mm, 2 lens pitches)\n";
      std::cout << "registration       rotation " << reg.rotation_deg << " deg, lens pitch " << reg.pitch_px_x << " x "
                << reg.pitch_px_y << " px (" << (reg.pitch_measured ? "measured" : "nominal") << "; nominal "
                << reg.nominal_pitch_px << "), offset " << reg.offset_x_mm << ", " << reg.offset_y_mm << " mm\n"
                << "  an error of 0.1 deg moves the grid's corner " << reg.corner_shift_px_per_0p1deg << " px ("
                << reg.corner_shift_lenses_per_0p1deg << " lens) and shows moire fringes " << reg.fringe_mm_per_0p1deg
                << " mm apart;\n  a pitch error of 0.1 % shows fringes " << reg.fringe_mm_per_0p1pct
                << " mm apart (docs/registration.md)\n";
      for (const auto& l : layers)
        std::cout << "layer " << l["name"].get<std::string>() << ": z = " << l["depth_mm"].get<double>() << " mm, spot "
                  << l["spot_mm"].get<double>() << " mm\n";
    }
    for (const std::string& w : warnings) std::cerr << "lippmann: warning: " << w << "\n";
  });
}

}  // namespace lippmann::cli

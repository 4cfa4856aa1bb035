// What a registration error does to the floating image (issue 13,
// docs/registration.md): a textured layer rendered for the registration the
// renderer assumes, reconstructed through the sheet as it really sits. For
// each error: the depth at which the reconstructed plane matches the layer
// best (PSNR against the layer's image, scanned in 0.05 mm steps), that
// PSNR (sharpness and lateral placement together), and the PSNR at the
// layer's true depth. Prints a Markdown table; --small uses a 320 x 240
// panel (the CI smoke run).
//
//   registration_eval [--small] [--depth Z]

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "render/cpu_renderer.h"
#include "render/reconstruct.h"
#include "tests/render/plane_match.h"
#include "tests/render/test_helpers.h"

using namespace lippmann::render;

namespace {

constexpr int kTexelsPerMm = 3;

struct Case {
  std::string name;
  double assumed_rotation_deg, true_rotation_deg;
  double assumed_pitch_rel, true_pitch_rel;  // lens_pitch_px relative to the nominal ratio
};

DisplayParams with(DisplayParams d, double rotation_deg, double pitch_rel) {
  d.rotation_deg = rotation_deg;
  const double nominal = d.lens_pitch_mm / d.pixel_pitch_mm;
  if (pitch_rel != 0.0) d.lens_pitch_px = std::array<double, 2>{nominal * (1 + pitch_rel), nominal * (1 + pitch_rel)};
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  bool small = false;
  double z = 12.0;  // inside the seed display's sharp range (the boat's 18 mm is at its edge)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--small") == 0)
      small = true;
    else if (std::strcmp(argv[i], "--depth") == 0 && i + 1 < argc)
      z = std::strtod(argv[++i], nullptr);
    else {
      static_cast<void>(std::fprintf(stderr, "usage: registration_eval [--small] [--depth Z]\n"));
      return 2;
    }
  }
  DisplayParams base;
  if (small) {
    base.panel_w_px = 320;
    base.panel_h_px = 240;
    base.lens_nx = 48;
    base.lens_ny = 36;
  }
  // A textured layer as wide as most of the array, kTexelsPerMm texels a mm
  // (its checker cells are 4 texels).
  const double w = small ? 40.0 : 120.0, h = small ? 30.0 : 90.0;
  const int tw = int(w * kTexelsPerMm), th = int(h * kTexelsPerMm);
  const auto texture = lippmann::test::textured_image(tw, th, 5);
  const PlaneGrid grid = lippmann::test::layer_grid(w, h, kTexelsPerMm);

  const std::vector<Case> cases = {
      {"registered (0)", 0, 0, 0, 0},
      {"rotation off by 0.02 deg", 0, 0.02, 0, 0},
      {"rotation off by 0.05 deg", 0, 0.05, 0, 0},
      {"rotation off by 0.1 deg", 0, 0.1, 0, 0},
      {"rotation off by 0.2 deg", 0, 0.2, 0, 0},
      {"rotation off by 0.5 deg", 0, 0.5, 0, 0},
      {"rotation off by 1 deg", 0, 1.0, 0, 0},
      {"rotation 0.1 deg, corrected", 0.1, 0.1, 0, 0},
      {"pitch off by +0.1 %", 0, 0, 0, 0.001},
      {"pitch off by +0.2 %", 0, 0, 0, 0.002},
      {"pitch off by +0.5 %", 0, 0, 0, 0.005},
      {"pitch off by -0.5 %", 0, 0, 0, -0.005},
      {"pitch +0.2 %, corrected", 0, 0, 0.002, 0.002},
  };
  std::printf("| sheet | best plane (mm) | depth error (mm) | PSNR there (dB) | PSNR at z (dB) |\n");
  std::printf("| --- | ---: | ---: | ---: | ---: |\n");
  for (const Case& c : cases) {
    Scene s;
    s.display = with(base, c.assumed_rotation_deg, c.assumed_pitch_rel);
    s.layers.push_back(lippmann::test::make_layer("tex", texture, z, w, h));
    CpuRenderer r(s, Effects{});
    r.render();
    const DisplayParams truth = with(base, c.true_rotation_deg, c.true_pitch_rel);
    const lippmann::test::PlaneMatch best = lippmann::test::best_plane(r.frame(), truth, *texture, grid, z);
    const double at_z = psnr_rgb(reconstruct_plane(r.frame(), truth, z, grid), *texture);
    std::printf("| %s | %.2f | %+.2f | %.1f | %.1f |\n", c.name.c_str(), best.depth_mm, best.depth_mm - z, best.psnr_db,
                at_z);
    static_cast<void>(std::fflush(stdout));
  }
  return 0;
}

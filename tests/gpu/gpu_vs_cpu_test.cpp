// The GPU renderer against the CPU reference: every shipped scene and the hard
// cases of the foundation issue, on whatever EGL gives headless (Mesa llvmpipe
// in CI). Never skipped: without a headless GPU context these tests fail.

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "render/effects.h"
#include "render/gpu/gpu_renderer.h"
#include "tests/gpu/gpu_compare.h"

namespace lippmann {
namespace {

using render::gpu::EglContext;
using render::gpu::GpuRenderer;

std::vector<std::filesystem::path> shipped_scenes() {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(LIPPMANN_SOURCE_DIR "/scenes"))
    if (std::filesystem::exists(e.path() / "scene.toml")) out.push_back(e.path() / "scene.toml");
  std::sort(out.begin(), out.end());
  return out;
}

test::Agreement render_both(EglContext& ctx, const render::Scene& scene, const render::Effects& fx,
                            const std::string& what) {
  render::CpuRenderer cpu(scene, fx);
  cpu.render();
  GpuRenderer gpu(ctx, scene, fx);
  gpu.render();
  test::Agreement a = test::compare(cpu, gpu.frame());
  std::cout << "[gpu-vs-cpu] " << what << ": " << test::describe(a) << std::endl;
  return a;
}

TEST(GpuVsCpu, EveryShippedSceneAsDeclared) {
  auto ctx = EglContext::headless();
  const auto scenes = shipped_scenes();
  ASSERT_GE(scenes.size(), 4u) << "expected the shipped scenes under scenes/";
  for (const auto& file : scenes) {
    const formats::LoadedScene s = formats::load_scene(file);
    const auto a = render_both(*ctx, s.scene, s.effects, file.parent_path().filename().string());
    EXPECT_TRUE(a.ok()) << file << ": " << test::describe(a);
  }
}

TEST(GpuVsCpu, EveryShippedSceneWithEveryEffectAndSupersampling) {
  auto ctx = EglContext::headless();
  for (const auto& file : shipped_scenes()) {
    const formats::LoadedScene s = formats::load_scene(file);
    for (int n : {2, 3}) {
      render::Effects fx{true, true, false, n};
      const auto a = render_both(*ctx, s.scene, fx,
                                 file.parent_path().filename().string() + " all effects, N=" + std::to_string(n));
      EXPECT_TRUE(a.ok()) << file << " N=" << n << ": " << test::describe(a);
    }
  }
}

TEST(GpuVsCpu, MovingTheInteractiveLayerMatchesTheCpuMove) {
  auto ctx = EglContext::headless();
  const formats::LoadedScene s = formats::load_scene(LIPPMANN_SOURCE_DIR "/scenes/default/scene.toml");
  const int inter = render::interactive_layer(s.scene);
  ASSERT_GE(inter, 0);
  render::CpuRenderer cpu(s.scene, s.effects);
  cpu.render();
  GpuRenderer gpu(*ctx, s.scene, s.effects);
  // Includes a move behind the other layer (z < -15): the draw order changes.
  const double moves[][3] = {{5, -3, 18}, {-20.5, 7.25, 21}, {0, 0, -20}, {12, 12, 0}, {0, 0, 1e-9}};
  for (const auto& m : moves) {
    ASSERT_TRUE(cpu.move_layer(inter, m[0], m[1], m[2]).ok);
    ASSERT_TRUE(gpu.move_layer(inter, m[0], m[1], m[2]).ok);
    gpu.render();
    const auto a = test::compare(cpu, gpu.frame());
    EXPECT_TRUE(a.ok()) << "move to " << m[0] << "," << m[1] << "," << m[2] << ": " << test::describe(a);
  }
  EXPECT_EQ(gpu.layer_uploads(), gpu.layer_count()) << "a move must not re-upload layer images";
  EXPECT_EQ(gpu.program_compiles(), 1);
}

// --- Hard cases (issue 2) --------------------------------------------------

// A test pattern with sharp edges and, when `alpha`, a transparent hole.
std::shared_ptr<const render::ImageRGBA8> pattern(int w, int h, bool alpha, int seed) {
  return lippmann::test::edge_pattern(w, h, alpha, seed, 4, 60);
}

render::Layer layer(const char* name, double z, double w_mm, double cx, double cy, int seed, bool alpha = true) {
  render::Layer l;
  l.name = name;
  l.image = pattern(64 + 8 * seed, 48 + 4 * seed, alpha, seed);
  l.depth_mm = z;
  l.width_mm = w_mm;
  l.height_mm = w_mm * l.image->height / l.image->width;
  l.center_x_mm = cx;
  l.center_y_mm = cy;
  return l;
}

struct HardCase {
  std::string name;
  render::Scene scene;
};

std::vector<HardCase> hard_cases() {
  std::vector<HardCase> out;
  auto two_layers = [](double z_front, double z_back) {
    render::Scene s;
    s.layers = {layer("front", z_front, 30, 3, -2, 1), layer("back", z_back, 120, 0, 0, 2)};
    return s;
  };
  out.push_back({"layer at z = 0", two_layers(0.0, -10.0)});
  out.push_back({"layer at z = +1e-9", two_layers(1e-9, -10.0)});
  out.push_back({"layer at z = -1e-9", two_layers(12.0, -1e-9)});
  out.push_back({"layers far beyond the depth range", two_layers(5000.0, -9999.0)});
  {
    HardCase h{"1 x 1 lens array", two_layers(8.0, -8.0)};
    h.scene.display.lens_nx = h.scene.display.lens_ny = 1;
    h.scene.display.lens_pitch_mm = 20.0;
    out.push_back(h);
  }
  {
    HardCase h{"panel larger than the array", two_layers(10.0, -10.0)};
    h.scene.display.lens_nx = 60;
    h.scene.display.lens_ny = 40;
    out.push_back(h);
  }
  {
    HardCase h{"panel smaller than the array", two_layers(10.0, -10.0)};
    h.scene.display.panel_w_px = 300;
    h.scene.display.panel_h_px = 200;
    h.scene.display.panel_offset_x_mm = 7.3;
    out.push_back(h);
  }
  {
    // 8 pixels per lens exactly and a half-pixel offset: pixel centres fall
    // exactly on lens boundaries (and on lens centres) in binary arithmetic.
    HardCase h{"pixels exactly on lens boundaries", two_layers(6.0, -6.0)};
    h.scene.display.pixel_pitch_mm = 0.125;
    h.scene.display.lens_pitch_mm = 1.0;
    h.scene.display.panel_offset_x_mm = 0.0625;
    h.scene.display.panel_offset_y_mm = -0.0625;
    out.push_back(h);
  }
  {
    HardCase h{"RPII (g != f)", two_layers(15.0, -15.0)};
    h.scene.display.gap_mm = 3.3;
    out.push_back(h);
  }
  {
    HardCase h{"extreme pitch: 1.3 pixels per lens", two_layers(4.0, -4.0)};
    h.scene.display.lens_pitch_mm = 0.2;
    h.scene.display.lens_nx = h.scene.display.lens_ny = 800;
    out.push_back(h);
  }
  {
    HardCase h{"extreme pitch: 630 pixels per lens", two_layers(4.0, -4.0)};
    h.scene.display.pixel_pitch_mm = 0.01;
    h.scene.display.lens_pitch_mm = 6.3;
    h.scene.display.lens_nx = h.scene.display.lens_ny = 2;
    out.push_back(h);
  }
  {
    HardCase h{"finite viewer distance", two_layers(10.0, -10.0)};
    h.scene.display.viewer_distance_mm = 400.0;
    out.push_back(h);
  }
  {
    // The layer's left edge sits exactly on a lens centre at z = 0, where a
    // ray is at its lens centre: a ray lands exactly on the layer edge.
    render::Scene s;
    const double lens_x = render::lens_center_x_mm(s.display, 80);
    s.layers = {layer("edge", 0.0, 20.0, lens_x + 10.0, 0.0, 3, false), layer("back", -5.0, 120, 0, 0, 2, false)};
    out.push_back({"a layer edge exactly on the rays", s});
  }
  return out;
}

TEST(GpuVsCpu, HardCasesWithEveryEffect) {
  auto ctx = EglContext::headless();
  for (const HardCase& h : hard_cases()) {
    ASSERT_TRUE(render::validate(h.scene).empty()) << h.name;
    for (const render::Effects& fx : {render::Effects{true, true, h.scene.display.viewer_distance_mm.has_value(), 1},
                                      render::Effects{false, false, false, 1}, render::Effects{true, true, false, 2}}) {
      const auto a = render_both(
          *ctx, h.scene, fx,
          h.name + (fx.occlusion ? " occlusion+alpha" : " no effects") + " N=" + std::to_string(fx.supersample));
      EXPECT_TRUE(a.ok()) << h.name << ": " << test::describe(a);
    }
  }
}

TEST(GpuVsCpu, TheEdgeBoundIsNeededAndSuffices) {
  // The bound is not vacuous: on the scene built to put rays exactly on a
  // layer edge, the edge test flags pixels, and no pixel off an edge exceeds
  // kMaxLevels (checked by ok()).
  auto ctx = EglContext::headless();
  const HardCase h = hard_cases().back();
  render::CpuRenderer cpu(h.scene, render::Effects{true, false, false, 1});
  cpu.render();
  long long flagged = 0;
  for (int r = 0; r < cpu.frame().height; r += 3)
    for (int c = 0; c < cpu.frame().width; ++c) flagged += test::on_layer_edge(cpu, c, r);
  EXPECT_GT(flagged, 0) << "the scene should put rays exactly on the layer's edge";
  GpuRenderer gpu(*ctx, h.scene, render::Effects{true, false, false, 1});
  gpu.render();
  EXPECT_TRUE(test::compare(cpu, gpu.frame()).ok());
}

}  // namespace
}  // namespace lippmann

// GpuRenderer behaviour: shader generation from the effects, compile/upload
// once, a second context in one process, a panel resize, layer image changes.

#include "render/gpu/gpu_renderer.h"

#include <gtest/gtest.h>

#include <iostream>

#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "render/gpu/shader_source.h"
#include "tests/gpu/gpu_compare.h"

namespace lippmann::render::gpu {
namespace {

formats::LoadedScene load(const char* name) {
  return formats::load_scene(std::string(LIPPMANN_SOURCE_DIR "/scenes/") + name + "/scene.toml");
}

bool contains(const std::string& s, const char* what) {
  return s.find(what) != std::string::npos;
}

// The occlusion code: the early exit and the "under" blend.
constexpr const char* kOcclusionExit = "if (acc.a >= 1.0) break;";
constexpr const char* kOcclusionBlend = "acc += (1.0 - acc.a) * c;";
constexpr const char* kPremultiply = "c.rgb * c.a";

TEST(ShaderSource, EachEffectIsInTheSourceOnlyWhenDeclared) {
  const ShaderSource none = generate_shaders({3, false, false, 1});
  EXPECT_FALSE(contains(none.fragment, kOcclusionExit));
  EXPECT_FALSE(contains(none.fragment, kOcclusionBlend));
  EXPECT_FALSE(contains(none.fragment, "acc.a"));
  EXPECT_FALSE(contains(none.fragment, kPremultiply));
  EXPECT_FALSE(contains(none.fragment, "kSamples"));
  EXPECT_TRUE(contains(none.fragment, "const int kLayers = 3;"));

  const ShaderSource occ = generate_shaders({3, true, false, 1});
  EXPECT_TRUE(contains(occ.fragment, kOcclusionExit));
  EXPECT_TRUE(contains(occ.fragment, kOcclusionBlend));
  EXPECT_FALSE(contains(occ.fragment, kPremultiply));

  const ShaderSource alpha = generate_shaders({2, false, true, 1});
  EXPECT_TRUE(contains(alpha.fragment, kPremultiply));
  EXPECT_FALSE(contains(alpha.fragment, "acc.a"));

  const ShaderSource ss = generate_shaders({2, false, false, 4});
  EXPECT_TRUE(contains(ss.fragment, "const int kSamples = 4;"));
}

TEST(ShaderSource, OperationCountsFollowTheEffects) {
  const auto plain = count_ops(generate_shaders({2, false, false, 1}).fragment, 2, 1);
  const auto occ = count_ops(generate_shaders({2, true, false, 1}).fragment, 2, 1);
  const auto alpha = count_ops(generate_shaders({2, false, true, 1}).fragment, 2, 1);
  // 4 bilinear taps per layer; one column and one row table fetch per pixel,
  // which is all the ray needs without supersampling.
  EXPECT_EQ(plain.per_layer.fetches, 4);
  EXPECT_EQ(plain.per_ray.fetches, 0);
  EXPECT_EQ(plain.per_pixel.fetches, 2);
  EXPECT_GT(plain.per_layer.alu, 20);
  EXPECT_GT(occ.per_layer.alu, plain.per_layer.alu);    // exit test and the "under" factor
  EXPECT_GT(alpha.per_layer.alu, plain.per_layer.alu);  // 4 premultiplies
  const auto ss = count_ops(generate_shaders({2, false, false, 3}).fragment, 2, 3);
  // Row table once per sub-ray row, column table once per sub-ray.
  EXPECT_EQ(ss.worst_pixel().fetches, 2 + 3 * 1 + 9 * (1 + 2 * 4));
  std::cout << "[ops] 2 layers, occlusion: per pixel " << occ.per_pixel.alu << " ALU, per ray " << occ.per_ray.alu
            << ", per layer " << occ.per_layer.alu << " ALU + " << occ.per_layer.fetches << " fetches; worst pixel "
            << occ.worst_pixel().alu << " ALU + " << occ.worst_pixel().fetches << " fetches" << std::endl;
}

TEST(GpuRenderer, ASceneWithoutOcclusionCompilesNoOcclusionCodeAndStillMatches) {
  auto ctx = EglContext::headless();
  const formats::LoadedScene s = load("default");
  Effects fx = s.effects;
  fx.occlusion = false;  // the boat is then added to the beach where they overlap
  GpuRenderer gpu(*ctx, s.scene, fx);
  EXPECT_FALSE(contains(gpu.shader_source().fragment, kOcclusionExit));
  EXPECT_FALSE(contains(gpu.shader_source().fragment, "acc.a"));
  gpu.render();
  CpuRenderer cpu(s.scene, fx);
  cpu.render();
  const auto a = test::compare(cpu, gpu.frame());
  EXPECT_TRUE(a.ok()) << test::describe(a);
  // And the output really is different from the occluding render.
  GpuRenderer occ(*ctx, s.scene, Effects{true, fx.alpha, false, 1});
  EXPECT_TRUE(contains(occ.shader_source().fragment, kOcclusionExit));
  occ.render();
  EXPECT_LT(psnr_rgb(occ.frame(), gpu.frame()), 40.0) << "occlusion should change the default scene";
}

TEST(GpuRenderer, CompilesOnceAndUploadsLayersOnceAcrossFrames) {
  auto ctx = EglContext::headless();
  const formats::LoadedScene s = load("fields");
  GpuRenderer gpu(*ctx, s.scene, s.effects);
  const int inter = interactive_layer(s.scene);
  ASSERT_GE(inter, 0);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(gpu.move_layer(inter, i * 2.0, -i * 1.0, 12.0 - i).ok);
    gpu.render();
  }
  EXPECT_EQ(gpu.program_compiles(), 1);
  EXPECT_EQ(gpu.layer_uploads(), gpu.layer_count());
  // A new image for one layer re-uploads that layer only.
  auto im = std::make_shared<ImageRGBA8>(*gpu.layer(inter).image);
  for (std::size_t k = 0; k < im->pixels.size(); k += 4) im->pixels[k] = 255;  // red channel full
  gpu.set_layer_image(inter, im);
  EXPECT_EQ(gpu.layer_uploads(), gpu.layer_count() + 1);
  gpu.render();
  Scene changed = s.scene;
  changed.layers[std::size_t(inter)] = gpu.layer(inter);
  CpuRenderer cpu(changed, s.effects);
  cpu.render();
  const auto a = test::compare(cpu, gpu.frame());
  EXPECT_TRUE(a.ok()) << test::describe(a);
}

TEST(GpuRenderer, ALargerImageReallocatesTheLayerArray) {
  auto ctx = EglContext::headless();
  const formats::LoadedScene s = load("default");
  GpuRenderer gpu(*ctx, s.scene, s.effects);
  auto big = std::make_shared<ImageRGBA8>(700, 500);
  for (int r = 0; r < 500; ++r)
    for (int c = 0; c < 700; ++c) {
      std::uint8_t* p = big->at(c, r);
      p[0] = std::uint8_t(c % 256);
      p[1] = std::uint8_t(r % 256);
      p[2] = 128;
      p[3] = 255;
    }
  gpu.set_layer_image(0, big);
  gpu.render();
  Scene changed = s.scene;
  changed.layers[0].image = big;
  CpuRenderer cpu(changed, s.effects);
  cpu.render();
  EXPECT_TRUE(test::compare(cpu, gpu.frame()).ok()) << test::describe(test::compare(cpu, gpu.frame()));
}

TEST(GpuRenderer, TwoRenderersOnTwoContextsInterleaved) {
  auto ctx_a = EglContext::headless();
  auto ctx_b = EglContext::on_platform(EglPlatform::Device);
  const formats::LoadedScene sa = load("default"), sb = load("text");
  GpuRenderer a(*ctx_a, sa.scene, sa.effects);
  GpuRenderer b(*ctx_b, sb.scene, sb.effects);
  CpuRenderer ca(sa.scene, sa.effects), cb(sb.scene, sb.effects);
  ca.render();
  cb.render();
  for (int i = 0; i < 2; ++i) {
    a.render();
    b.render();
    EXPECT_TRUE(test::compare(ca, a.frame()).ok()) << "context a, round " << i;
    EXPECT_TRUE(test::compare(cb, b.frame()).ok()) << "context b, round " << i;
  }
}

TEST(GpuRenderer, APanelResizeKeepsTheProgramAndMatchesTheCpu) {
  auto ctx = EglContext::headless();
  const formats::LoadedScene s = load("default");
  GpuRenderer gpu(*ctx, s.scene, s.effects);
  gpu.render();
  for (auto [w, h] : {std::pair{800, 600}, std::pair{1280, 720}, std::pair{37, 1}}) {
    Scene resized = s.scene;
    resized.display.panel_w_px = w;
    resized.display.panel_h_px = h;
    gpu.set_display(resized.display);
    gpu.render();
    ASSERT_EQ(gpu.frame().width, w);
    ASSERT_EQ(gpu.frame().height, h);
    CpuRenderer cpu(resized, s.effects);
    cpu.render();
    const auto a = test::compare(cpu, gpu.frame());
    EXPECT_TRUE(a.ok()) << w << "x" << h << ": " << test::describe(a);
  }
  EXPECT_EQ(gpu.program_compiles(), 1);
  DisplayParams bad = s.scene.display;
  bad.panel_w_px = 0;
  EXPECT_THROW(gpu.set_display(bad), std::invalid_argument);
}

TEST(GpuRenderer, BadMovesAreRefusedAndChangeNothing) {
  auto ctx = EglContext::headless();
  const formats::LoadedScene s = load("default");
  GpuRenderer gpu(*ctx, s.scene, s.effects);
  gpu.render();
  const ImageRGBA8 before = gpu.frame();
  EXPECT_FALSE(gpu.move_layer(0, std::nan(""), 0, 0).ok);
  EXPECT_FALSE(gpu.move_layer(0, 0, 0, 2e4).ok);
  EXPECT_FALSE(gpu.move_layer(7, 0, 0, 0).ok);
  gpu.render();
  EXPECT_EQ(max_abs_diff_rgb(before, gpu.frame()), 0);
}

TEST(GpuRenderer, AnInvalidSceneIsRefused) {
  auto ctx = EglContext::headless();
  formats::LoadedScene s = load("default");
  s.scene.layers[0].depth_mm = std::nan("");
  EXPECT_THROW(GpuRenderer(*ctx, s.scene, s.effects), std::invalid_argument);
}

}  // namespace
}  // namespace lippmann::render::gpu

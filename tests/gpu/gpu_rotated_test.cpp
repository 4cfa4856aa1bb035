// The GPU renderer on a rotated lens grid (issue 13: DisplayParams::rotation_deg,
// lens_pitch_px): the rotated shader variant against the CPU renderer and the
// reference renderer, within one level off layer edges; and the rotation-0
// variant unchanged (source byte for byte, output bit for bit).

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>

#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "render/gpu/gpu_renderer.h"
#include "render/gpu/shader_source.h"
#include "render/reference_renderer.h"
#include "tests/gpu/gpu_compare.h"

namespace lippmann::render::gpu {
namespace {

// Off layer edges, the GPU is within this many levels of the CPU renderer and
// of the reference renderer on a rotated grid (tighter than kMaxLevels).
constexpr int kRotatedMaxLevels = 1;

EglContext& context() {
  static const std::unique_ptr<EglContext> ctx = EglContext::headless();
  return *ctx;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

bool contains(const std::string& s, const char* what) {
  return s.find(what) != std::string::npos;
}

// --- The shader source -----------------------------------------------------

// FNV-1a of generate_shaders' output before the rotated variant existed
// (commit 21ec37d): the rotation-0 shader must stay byte for byte as it was.
struct SourceHash {
  ShaderSpec spec;
  std::uint64_t vertex, fragment;
};
constexpr SourceHash kBefore[] = {
    {{1, false, false, 1}, 0xf4e03fbb0fbdd999ull, 0x8732535723af8d23ull},
    {{1, false, false, 2}, 0xf4e03fbb0fbdd999ull, 0x7f647c21177158d7ull},
    {{1, false, false, 3}, 0xf4e03fbb0fbdd999ull, 0x1bb17c2c0af7fd9bull},
    {{1, false, true, 1}, 0xf4e03fbb0fbdd999ull, 0x11177a07d058f7a0ull},
    {{1, false, true, 2}, 0xf4e03fbb0fbdd999ull, 0xa5c607620fab6958ull},
    {{1, false, true, 3}, 0xf4e03fbb0fbdd999ull, 0xb41bb5f6e3e3120cull},
    {{1, true, false, 1}, 0xf4e03fbb0fbdd999ull, 0x78e7fe74657099e1ull},
    {{1, true, false, 2}, 0xf4e03fbb0fbdd999ull, 0x3ef45da176e0f9a7ull},
    {{1, true, false, 3}, 0xf4e03fbb0fbdd999ull, 0x3ae600f35713ec7bull},
    {{1, true, true, 1}, 0xf4e03fbb0fbdd999ull, 0x44b15728dab5a208ull},
    {{1, true, true, 2}, 0xf4e03fbb0fbdd999ull, 0xf2c40788df9f09aeull},
    {{1, true, true, 3}, 0xf4e03fbb0fbdd999ull, 0x03fc957f0b190862ull},
    {{2, false, false, 1}, 0xf4e03fbb0fbdd999ull, 0x6383481fd918d84dull},
    {{2, false, false, 2}, 0xf4e03fbb0fbdd999ull, 0x8feeec8b5bf08bc3ull},
    {{2, false, false, 3}, 0xf4e03fbb0fbdd999ull, 0x88f64ddc20750edfull},
    {{2, false, true, 1}, 0xf4e03fbb0fbdd999ull, 0xdbe1b17e125d2e90ull},
    {{2, false, true, 2}, 0xf4e03fbb0fbdd999ull, 0x1509c20cbe5e7bbaull},
    {{2, false, true, 3}, 0xf4e03fbb0fbdd999ull, 0x9975f20e72961306ull},
    {{2, true, false, 1}, 0xf4e03fbb0fbdd999ull, 0xbd6122f4c782502dull},
    {{2, true, false, 2}, 0xf4e03fbb0fbdd999ull, 0x288020c8886d7a2dull},
    {{2, true, false, 3}, 0xf4e03fbb0fbdd999ull, 0x2303cf4449787529ull},
    {{2, true, true, 1}, 0xf4e03fbb0fbdd999ull, 0xe1f8d29a70589a86ull},
    {{2, true, true, 2}, 0xf4e03fbb0fbdd999ull, 0x2678044bdb259006ull},
    {{2, true, true, 3}, 0xf4e03fbb0fbdd999ull, 0xbbfbb391e3fc85d2ull},
    {{9, false, false, 1}, 0xf4e03fbb0fbdd999ull, 0x7b80898f0316c613ull},
    {{9, false, false, 2}, 0xf4e03fbb0fbdd999ull, 0x56bd7f3b3c2405b7ull},
    {{9, false, false, 3}, 0xf4e03fbb0fbdd999ull, 0x9e3c329e697619abull},
    {{9, false, true, 1}, 0xf4e03fbb0fbdd999ull, 0x638edb905bd3b790ull},
    {{9, false, true, 2}, 0xf4e03fbb0fbdd999ull, 0x2d04737ac5258da8ull},
    {{9, false, true, 3}, 0xf4e03fbb0fbdd999ull, 0x84cceeac862d55fcull},
    {{9, true, false, 1}, 0xf4e03fbb0fbdd999ull, 0xf14f71c3afa5be21ull},
    {{9, true, false, 2}, 0xf4e03fbb0fbdd999ull, 0xf414fe402ba876d7ull},
    {{9, true, false, 3}, 0xf4e03fbb0fbdd999ull, 0x785e1a5af86c0c1bull},
    {{9, true, true, 1}, 0xf4e03fbb0fbdd999ull, 0x51ed2de067f35b98ull},
    {{9, true, true, 2}, 0xf4e03fbb0fbdd999ull, 0xbeee7433f73af66eull},
    {{9, true, true, 3}, 0xf4e03fbb0fbdd999ull, 0xb3e077bc7eac9d82ull},
};

TEST(ShaderSource, TheUnrotatedVariantIsUnchangedByteForByte) {
  for (const SourceHash& h : kBefore) {
    ASSERT_FALSE(h.spec.rotated);
    const ShaderSource s = generate_shaders(h.spec);
    EXPECT_EQ(fnv1a(s.vertex), h.vertex);
    EXPECT_EQ(fnv1a(s.fragment), h.fragment) << h.spec.layers << " layers, occlusion " << h.spec.occlusion << ", alpha "
                                             << h.spec.alpha << ", N " << h.spec.supersample;
    // No trace of the rotated variant.
    EXPECT_FALSE(contains(s.fragment, names::kLens));
    EXPECT_FALSE(contains(s.fragment, "rotated"));
  }
}

TEST(ShaderSource, TheRotatedVariantReadsThePerPixelLensTable) {
  for (int n : {1, 3}) {
    ShaderSpec spec{2, true, true, n, true};
    const ShaderSource s = generate_shaders(spec);
    spec.rotated = false;
    const ShaderSource flat = generate_shaders(spec);
    EXPECT_NE(s.fragment, flat.fragment);
    EXPECT_EQ(s.vertex, flat.vertex);
    EXPECT_TRUE(contains(s.fragment, "uniform sampler2D u_lens;"));
    EXPECT_FALSE(contains(s.fragment, names::kCols));
    EXPECT_FALSE(contains(s.fragment, names::kRows));
    EXPECT_EQ(contains(s.fragment, names::kSubCols), n > 1);
    EXPECT_EQ(contains(s.fragment, names::kSubRows), n > 1);
    // The layer section is the same text in both variants.
    const auto layer_section = [](const std::string& f) {
      const auto b = f.find("// [ops:layer]");
      return f.substr(b, f.find("// [ops:end]", b) - b);
    };
    EXPECT_EQ(layer_section(s.fragment), layer_section(flat.fragment));
  }
}

TEST(ShaderSource, RotatedOperationCounts) {
  const auto flat = count_ops(generate_shaders({2, true, true, 1}).fragment, 2, 1);
  const auto rot = count_ops(generate_shaders({2, true, true, 1, true}).fragment, 2, 1);
  // One per-pixel lens fetch instead of the column and row tables.
  EXPECT_EQ(rot.per_pixel.fetches, 1);
  EXPECT_EQ(rot.per_ray.fetches, 0);
  EXPECT_EQ(rot.per_layer.alu, flat.per_layer.alu);
  EXPECT_EQ(rot.per_layer.fetches, 4);
  const auto ss = count_ops(generate_shaders({2, false, false, 3, true}).fragment, 2, 3);
  // The sub-sample offsets: row table once per sub-ray row, column table once per sub-ray.
  EXPECT_EQ(ss.worst_pixel().fetches, 1 + 3 * 1 + 9 * (1 + 2 * 4));
  EXPECT_EQ(ss.per_row.alu, 1);  // the slope sum
  EXPECT_EQ(ss.per_ray.alu, 1 + 1);
  std::cout << "[ops] rotated, 2 layers, occlusion + alpha, N = 1: per pixel " << rot.per_pixel.alu << " ALU + "
            << rot.per_pixel.fetches << " fetches; worst pixel " << rot.worst_pixel().alu << " ALU + "
            << rot.worst_pixel().fetches << " fetches (unrotated " << flat.worst_pixel().alu << " + "
            << flat.worst_pixel().fetches << ")" << std::endl;
}

// --- Scenes ----------------------------------------------------------------

// Sharp edges and, when `alpha`, a translucent disc.
std::shared_ptr<const ImageRGBA8> pattern(int w, int h, bool alpha, int seed) {
  return lippmann::test::edge_pattern(w, h, alpha, seed, 3, 70);
}

Layer make_layer(const char* name, double z, double w_mm, double cx, double cy, int seed, bool alpha = true) {
  Layer l;
  l.name = name;
  l.image = pattern(64 + 8 * seed, 48 + 4 * seed, alpha, seed);
  l.depth_mm = z;
  l.width_mm = w_mm;
  l.height_mm = w_mm * l.image->height / l.image->width;
  l.center_x_mm = cx;
  l.center_y_mm = cy;
  return l;
}

// The seed display, registered: turned by `deg`, with a measured pitch.
Scene seed_scene(double deg, double pitch_x_px = 6.81, double pitch_y_px = 6.79) {
  Scene s;
  s.display.rotation_deg = deg;
  s.display.lens_pitch_px = std::array<double, 2>{pitch_x_px, pitch_y_px};
  s.layers = {make_layer("front", 18.0, 40, 3, -2, 1), make_layer("back", -15.0, 150, 0, 0, 2)};
  return s;
}

struct Result {
  test::Agreement vs_cpu, vs_reference;
  bool ok() const {
    return vs_cpu.ok() && vs_reference.ok() && vs_cpu.max_diff_inner <= kRotatedMaxLevels &&
           vs_reference.max_diff_inner <= kRotatedMaxLevels;
  }
};

std::string describe(const Result& r) {
  return "vs CPU: " + test::describe(r.vs_cpu) + "; vs reference: " + test::describe(r.vs_reference);
}

Result compare_all(const CpuRenderer& cpu, const Scene& scene, const Effects& fx, const ImageRGBA8& gpu) {
  return {test::compare(cpu, gpu), test::compare(cpu, render_reference(scene, fx), gpu)};
}

Result render_all(const Scene& scene, const Effects& fx, const std::string& what, bool print = true) {
  CpuRenderer cpu(scene, fx);
  cpu.render();
  GpuRenderer gpu(context(), scene, fx);
  gpu.render();
  Result r = compare_all(cpu, scene, fx, gpu.frame());
  if (print) std::cout << "[gpu-rotated] " << what << ": " << describe(r) << std::endl;
  return r;
}

const Effects kEffectSets[] = {
    {true, true, false, 1}, {false, false, false, 1}, {true, true, false, 2}, {true, false, false, 3}};

std::string effects_name(const Effects& fx) {
  return std::string(fx.occlusion ? "occlusion" : "no occlusion") + (fx.alpha ? "+alpha" : "") +
         (fx.viewer_distance ? "+viewer" : "") + " N=" + std::to_string(fx.supersample);
}

// --- Random registrations --------------------------------------------------

RC_GTEST_PROP(GpuRotated, RandomRegistrationsAgreeWithCpuAndReference, ()) {
  Scene s;
  DisplayParams& d = s.display;
  d.panel_w_px = *rc::gen::inRange(24, 257);
  d.panel_h_px = *rc::gen::inRange(16, 193);
  d.pixel_pitch_mm = *rc::gen::inRange(100, 300) / 1000.0;
  const double nominal_px = *rc::gen::inRange(2500, 14000) / 1000.0;
  d.lens_pitch_px = std::array<double, 2>{nominal_px * (1.0 + *rc::gen::inRange(-10000, 10001) / 1e6),
                                          nominal_px * (1.0 + *rc::gen::inRange(-10000, 10001) / 1e6)};
  d.lens_pitch_mm = nominal_px * d.pixel_pitch_mm;
  d.rotation_deg = *rc::gen::inRange(-2000000, 2000001) / 1e6;
  RC_PRE(d.rotation_deg != 0.0);
  // Offsets within a lens; the array about the panel's size, give or take.
  const double lens_mm = nominal_px * d.pixel_pitch_mm;
  d.panel_offset_x_mm = *rc::gen::inRange(-500, 501) / 1000.0 * lens_mm;
  d.panel_offset_y_mm = *rc::gen::inRange(-500, 501) / 1000.0 * lens_mm;
  d.lens_nx = std::max(1, int(d.panel_w_px / nominal_px) + *rc::gen::inRange(-3, 4));
  d.lens_ny = std::max(1, int(d.panel_h_px / nominal_px) + *rc::gen::inRange(-3, 4));
  d.gap_mm = *rc::gen::element(3.0, 2.5, 3.6);
  Effects fx;
  if (*rc::gen::arbitrary<bool>()) {
    d.viewer_distance_mm = *rc::gen::inRange(250, 1200);
    fx.viewer_distance = true;
  }
  fx.occlusion = *rc::gen::arbitrary<bool>();
  fx.alpha = *rc::gen::arbitrary<bool>();
  fx.supersample = *rc::gen::inRange(1, 4);
  const int n_layers = *rc::gen::inRange(1, 4);
  static const char* const kNames[] = {"a", "b", "c"};
  for (int k = 0; k < n_layers; ++k) {
    Layer l = make_layer(kNames[k], *rc::gen::inRange(-30000, 30001) / 1000.0, *rc::gen::inRange(3000, 40000) / 1000.0,
                         *rc::gen::inRange(-8000, 8001) / 1000.0, *rc::gen::inRange(-6000, 6001) / 1000.0, k,
                         *rc::gen::arbitrary<bool>());
    s.layers.push_back(l);
  }
  RC_PRE(validate(s).empty());
  const Result r = render_all(s, fx, "", false);
  if (!r.ok()) RC_FAIL(describe(r));
}

// --- Hard cases ------------------------------------------------------------

TEST(GpuRotated, HardRegistrationsWithEveryEffect) {
  struct Case {
    std::string name;
    Scene scene;
  };
  std::vector<Case> cases = {
      {"rotation 0.3 deg, measured pitch", seed_scene(0.3)},
      {"rotation -1.7 deg", seed_scene(-1.7, 6.76, 6.86)},
      {"rotation exactly 45 deg", seed_scene(45.0)},
      {"rotation exactly -45 deg", seed_scene(-45.0)},
      {"rotation 1e-9 deg", seed_scene(1e-9)},
      {"rotation -1e-9 deg, nominal pitch", seed_scene(-1e-9, 1.08 / 0.15875, 1.08 / 0.15875)},
  };
  {
    Case c{"rotation 0.5 deg, layers at z = 0 and far", seed_scene(0.5)};
    c.scene.layers[0].depth_mm = 0.0;
    c.scene.layers[1].depth_mm = -4000.0;
    c.scene.layers[1].width_mm = 3000.0;
    c.scene.layers[1].height_mm = 2000.0;
    cases.push_back(c);
  }
  {
    Case c{"rotation 1.2 deg, RPII, offset panel, array smaller than the panel", seed_scene(1.2)};
    c.scene.display.gap_mm = 3.3;
    c.scene.display.panel_offset_x_mm = 0.41;
    c.scene.display.panel_offset_y_mm = -0.27;
    c.scene.display.lens_nx = 100;
    c.scene.display.lens_ny = 70;
    cases.push_back(c);
  }
  {
    Case c{"rotation -0.8 deg, finite viewer distance", seed_scene(-0.8)};
    c.scene.display.viewer_distance_mm = 450.0;
    cases.push_back(c);
  }
  for (const Case& c : cases) {
    ASSERT_TRUE(validate(c.scene).empty()) << c.name;
    for (Effects fx : kEffectSets) {
      fx.viewer_distance = c.scene.display.viewer_distance_mm.has_value();
      const Result r = render_all(c.scene, fx, c.name + ", " + effects_name(fx));
      EXPECT_TRUE(r.ok()) << c.name << ", " << effects_name(fx) << ": " << describe(r);
    }
  }
}

TEST(GpuRotated, TheDefaultSceneRegisteredAsDeclared) {
  formats::LoadedScene s = formats::load_scene(LIPPMANN_SOURCE_DIR "/scenes/default/scene.toml");
  s.scene.display.rotation_deg = 0.3;
  s.scene.display.lens_pitch_px = std::array<double, 2>{6.80, 6.81};
  const Result r = render_all(s.scene, s.effects, "scenes/default at 0.3 deg");
  EXPECT_TRUE(r.ok()) << describe(r);
}

TEST(GpuRotated, MovingALayerSetsUniformsOnlyAndMatchesTheCpuMove) {
  const Scene s = seed_scene(0.7);
  const Effects fx{true, true, false, 1};
  CpuRenderer cpu(s, fx);
  cpu.render();
  GpuRenderer gpu(context(), s, fx);
  gpu.render();
  // Includes a move behind the other layer: the draw order changes.
  const double moves[][3] = {{5, -3, 18}, {-20.5, 7.25, 21}, {0, 0, -20}, {12, 12, 0}, {0.3, -0.1, 1e-9}};
  for (const auto& m : moves) {
    ASSERT_TRUE(cpu.move_layer(0, m[0], m[1], m[2]).ok);
    ASSERT_TRUE(gpu.move_layer(0, m[0], m[1], m[2]).ok);
    gpu.render();
    Scene moved = s;
    moved.layers[0] = gpu.layer(0);
    const Result r = compare_all(cpu, moved, fx, gpu.frame());
    EXPECT_TRUE(r.ok()) << "move to " << m[0] << "," << m[1] << "," << m[2] << ": " << describe(r);
  }
  EXPECT_EQ(gpu.layer_uploads(), gpu.layer_count());
  EXPECT_EQ(gpu.program_compiles(), 1);
}

// --- set_display between the variants ---------------------------------------

TEST(GpuRotated, SetDisplaySwitchesVariantsAndCompilesOnlyOnAChange) {
  const Effects fx{true, true, false, 2};
  Scene rotated = seed_scene(0.4);
  Scene flat = rotated;
  flat.display.rotation_deg = 0.0;
  flat.display.lens_pitch_px.reset();
  // The unrotated frame of a renderer that never saw a rotated grid.
  GpuRenderer fresh(context(), flat, fx);
  fresh.render();
  ASSERT_FALSE(fresh.shader_source().fragment.empty());

  GpuRenderer gpu(context(), rotated, fx);
  EXPECT_EQ(gpu.program_compiles(), 1);
  EXPECT_TRUE(contains(gpu.shader_source().fragment, names::kLens));
  auto check = [&](const Scene& s, const char* what) {
    gpu.render();
    CpuRenderer cpu(s, fx);
    cpu.render();
    const Result r = compare_all(cpu, s, fx, gpu.frame());
    EXPECT_TRUE(r.ok()) << what << ": " << describe(r);
  };
  check(rotated, "rotated");

  gpu.set_display(flat.display);  // rotated -> unrotated: the other variant
  EXPECT_EQ(gpu.program_compiles(), 2);
  EXPECT_EQ(gpu.shader_source().fragment, fresh.shader_source().fragment);
  check(flat, "rotated -> unrotated");
  EXPECT_EQ(max_abs_diff_rgb(gpu.frame(), fresh.frame()), 0) << "rotation 0 must draw exactly as before";
  EXPECT_EQ(gpu.frame().pixels, fresh.frame().pixels);

  Scene resized = flat;  // unrotated -> unrotated: no compile
  resized.display.panel_w_px = 800;
  gpu.set_display(resized.display);
  EXPECT_EQ(gpu.program_compiles(), 2);
  check(resized, "unrotated resized");

  gpu.set_display(rotated.display);  // back to rotated: compiled again
  EXPECT_EQ(gpu.program_compiles(), 3);
  check(rotated, "unrotated -> rotated");

  Scene turned = rotated;  // rotated -> rotated (another angle, another panel): no compile
  turned.display.rotation_deg = -2.0;
  turned.display.panel_w_px = 640;
  turned.display.panel_h_px = 480;
  gpu.set_display(turned.display);
  EXPECT_EQ(gpu.program_compiles(), 3);
  check(turned, "rotated -> rotated");
  EXPECT_EQ(gpu.layer_uploads(), gpu.layer_count()) << "a display change must not re-upload layer images";
}

}  // namespace
}  // namespace lippmann::render::gpu

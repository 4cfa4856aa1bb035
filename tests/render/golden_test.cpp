// Golden images of the default scene: the elemental image array and the
// centre view. LIPPMANN_UPDATE_GOLDEN=1 rewrites them (review the diff!).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "render/reconstruct.h"
#include "synth/scene_art.h"

namespace lippmann {
namespace {

const std::filesystem::path kGolden = std::filesystem::path(LIPPMANN_SOURCE_DIR) / "tests/golden";

void compare_or_update(const render::ImageRGBA8& img, const std::string& name) {
  const auto file = kGolden / name;
  if (std::getenv("LIPPMANN_UPDATE_GOLDEN")) {
    formats::save_image(file, img);
    GTEST_SKIP() << "rewrote " << file;
  }
  const render::ImageRGBA8 golden = formats::load_image(file);
  ASSERT_EQ(golden.width, img.width);
  ASSERT_EQ(golden.height, img.height);
  // Tolerance: float rounding may differ across compilers by a level; 45 dB
  // and 4 levels leave room for that and catch any geometric change.
  EXPECT_GE(render::psnr_rgb(img, golden), 45.0) << name;
  EXPECT_LE(render::max_abs_diff_rgb(img, golden), 4) << name;
}

TEST(Golden, DefaultSceneElementalImagesAndCentreView) {
  const formats::LoadedScene s = formats::finish_scene(synth::default_scene(), "default");
  render::CpuRenderer r(s.scene, s.effects);
  r.render();
  compare_or_update(r.frame(), "default_eia.png");
  compare_or_update(render::reconstruct_view(r.frame(), s.scene.display, 0.0, 0.0, 2), "default_view_centre.png");
}

TEST(Golden, ShippedSceneFilesEqualTheirGenerator) {
  // scenes/ is written by `lippmann export-scenes`; a stale copy fails here.
  for (const synth::ShippedScene& sh : synth::shipped_scenes()) {
    const auto file = std::filesystem::path(LIPPMANN_SOURCE_DIR) / "scenes" / sh.name / "scene.toml";
    const formats::LoadedScene loaded = formats::load_scene(file);
    EXPECT_TRUE(loaded.warnings.empty()) << file;
    const formats::LoadedScene built = formats::finish_scene(sh.scene, sh.name);
    render::CpuRenderer a(loaded.scene, loaded.effects), b(built.scene, built.effects);
    a.render();
    b.render();
    EXPECT_EQ(a.effects(), b.effects()) << file;
    EXPECT_LE(render::max_abs_diff_rgb(a.frame(), b.frame()), 1) << file;
  }
}

}  // namespace
}  // namespace lippmann

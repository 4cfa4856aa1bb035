// Scene files: every problem is reported at load time with file, key, value.

#include "formats/scene_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "formats/errors.h"
#include "formats/image_io.h"

namespace lippmann::formats {
namespace {

namespace fs = std::filesystem;

class SceneFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("lippmann_scene_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    render::ImageRGBA8 img(8, 4);
    for (std::uint8_t& v : img.pixels) v = 255;
    save_image(dir_ / "a.png", img);
    img.pixels[3] = 0;  // one transparent pixel
    save_image(dir_ / "t.png", img);
    std::ofstream(dir_ / "broken.png") << "not a png";
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& text) {
    fs::path f = dir_ / "scene.toml";
    std::ofstream(f) << text;
    return f;
  }
  // The InputError message, which must name the file, the key and the value.
  std::string error_of(const std::string& text) {
    try {
      load_scene(write(text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

const char* kLayer = "[[layer]]\nname = \"a\"\nimage = \"a.png\"\ndepth_mm = 5.0\nsize_mm = [10.0]\n";

TEST_F(SceneFile, LoadsAndKeepsTheImageAspect) {
  const LoadedScene s = load_scene(write(kLayer));
  ASSERT_EQ(s.scene.layers.size(), 1u);
  EXPECT_DOUBLE_EQ(s.scene.layers[0].width_mm, 10.0);
  EXPECT_DOUBLE_EQ(s.scene.layers[0].height_mm, 5.0);  // 8 x 4 image
  EXPECT_FALSE(s.effects.occlusion);
  EXPECT_FALSE(s.effects.alpha);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.scene.display.panel_w_px, 1024);
}

TEST_F(SceneFile, DisplayTableOverridesDefaults) {
  const LoadedScene s = load_scene(write(std::string("[display]\ngap_mm = 3.3\nlens_count = [10, 12]\n"
                                                     "viewer_distance_mm = 400\n") +
                                         kLayer));
  EXPECT_DOUBLE_EQ(s.scene.display.gap_mm, 3.3);
  EXPECT_EQ(s.scene.display.lens_ny, 12);
  EXPECT_TRUE(s.effects.viewer_distance);  // inferred from the display
}

struct BadCase {
  const char* what;
  std::string text;
  std::vector<std::string> expect;  // substrings of the message
};

TEST_F(SceneFile, EveryProblemNamesFileKeyAndValue) {
  const std::string L = "[[layer]]\nname = \"a\"\nimage = \"a.png\"\n";
  const std::vector<BadCase> cases = {
      {"missing image",
       "[[layer]]\nname=\"a\"\nimage=\"nope.png\"\ndepth_mm=1.0\nsize_mm=[1.0]\n",
       {"layer[0].image", "nope.png", "not found"}},
      {"unreadable image",
       "[[layer]]\nname=\"a\"\nimage=\"broken.png\"\ndepth_mm=1.0\nsize_mm=[1.0]\n",
       {"layer[0].image", "broken.png", "not a readable"}},
      {"negative size", L + "depth_mm = 1.0\nsize_mm = [-4.0]\n", {"layer[0].size_mm[0]", "-4"}},
      {"NaN depth", L + "depth_mm = nan\nsize_mm = [4.0]\n", {"layer[0].depth_mm", "nan"}},
      {"infinite depth", L + "depth_mm = inf\nsize_mm = [4.0]\n", {"layer[0].depth_mm", "inf"}},
      {"duplicate names", std::string(kLayer) + kLayer, {"layer[1].name", "\"a\"", "earlier layer"}},
      {"two interactive",
       std::string(kLayer) + "interactive = true\n" +
           "[[layer]]\nname=\"b\"\nimage=\"a.png\"\ndepth_mm=2.0\nsize_mm=[1.0]\ninteractive=true\n",
       {"layer[1].interactive", "only one"}},
      {"unknown key", std::string(kLayer) + "depth_m = 4.0\n", {"layer[0].depth_m", "4", "unknown key"}},
      {"unknown table", std::string(kLayer) + "[colour]\nx = 1\n", {"colour", "unknown key"}},
      {"wrong type", L + "depth_mm = \"near\"\nsize_mm = [4.0]\n", {"layer[0].depth_mm", "near", "number"}},
      {"missing depth", L + "size_mm = [4.0]\n", {"layer[0].depth_mm", "required"}},
      {"bad display", std::string("[display]\ngap_mm = 0.0\n") + kLayer, {"display.gap_mm", "0"}},
      {"bad lens count", std::string("[display]\nlens_count = [0, 5]\n") + kLayer, {"display.lens_count"}},
      {"bad supersample", std::string(kLayer) + "[effects]\nsupersample = 99\n", {"effects.supersample", "99"}},
      {"no layer", "[display]\ngap_mm = 3.0\n", {"layer", "at least one"}},
      {"syntax error", "[[layer]\nname = ", {"scene.toml:1:"}},
  };
  for (const BadCase& c : cases) {
    const std::string msg = error_of(c.text);
    ASSERT_FALSE(msg.empty()) << c.what << ": no error";
    EXPECT_NE(msg.find("scene.toml"), std::string::npos) << c.what << ": " << msg;
    for (const std::string& e : c.expect) EXPECT_NE(msg.find(e), std::string::npos) << c.what << ": " << msg;
  }
}

TEST_F(SceneFile, DeclaredEffectsThatLeaveOutANeedWarn) {
  const std::string two =
      std::string(kLayer) + "[[layer]]\nname=\"back\"\nimage=\"t.png\"\ndepth_mm=-5.0\nsize_mm=[40.0]\n";
  const LoadedScene inferred = load_scene(write(two));
  EXPECT_TRUE(inferred.effects.occlusion);
  EXPECT_TRUE(inferred.effects.alpha);
  EXPECT_TRUE(inferred.warnings.empty());
  const LoadedScene declared = load_scene(write(two + "[effects]\nalpha = true\nsupersample = 2\n"));
  EXPECT_FALSE(declared.effects.occlusion);  // the table is obeyed
  EXPECT_EQ(declared.effects.supersample, 2);
  ASSERT_EQ(declared.warnings.size(), 1u);
  EXPECT_NE(declared.warnings[0].find("effects.occlusion"), std::string::npos);
  EXPECT_NE(declared.warnings[0].find("'a' and 'back'"), std::string::npos);
}

TEST_F(SceneFile, ViewerDistanceEffectWithoutADistanceIsAnError) {
  const std::string msg = error_of(std::string(kLayer) + "[effects]\nviewer_distance = true\n");
  EXPECT_NE(msg.find("effects.viewer_distance"), std::string::npos) << msg;
}

// Issue 15: limits that a hostile scene hits before it costs time or memory.
TEST_F(SceneFile, LayerCountIsLimitedBeforeAnyImageIsRead) {
  std::string text;
  for (int i = 0; i < 65; ++i)
    text += "[[layer]]\nname = \"l" + std::to_string(i) + "\"\nimage = \"nope.png\"\ndepth_mm = 1.0\nsize_mm = [1.0]\n";
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("scene.toml: layer = 65 tables: more than the limit of 64 layers"), std::string::npos) << msg;
  // 64 is allowed (the images are read then: nope.png is the error).
  text.resize(text.rfind("[[layer]]"));
  EXPECT_NE(error_of(text).find("nope.png: image file not found"), std::string::npos);
}

TEST_F(SceneFile, LayerImagesAreCheckedFromTheirHeaders) {
  // A PNG header declaring 30000 x 30000 (grey), cut after it: never decoded.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR\0\0\x75\x30\0\0\x75\x30\x08\0\0\0\0", 21);
  std::ofstream(dir_ / "huge.png", std::ios::binary) << png;
  const std::string msg = error_of("[[layer]]\nname = \"a\"\nimage = \"huge.png\"\ndepth_mm = 1.0\nsize_mm = [1.0]\n");
  EXPECT_NE(msg.find("layer[0].image = 'huge.png'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("PNG of 30000 x 30000 pixels, more than the limit of 16384 pixels a side"), std::string::npos)
      << msg;
}

TEST_F(SceneFile, AllLayersTogetherAreLimited) {
  SceneLimits limits;
  limits.max_total_pixels = 63;  // a.png and t.png are 8 x 4 = 32 pixels each
  const std::string two =
      std::string(kLayer) + "[[layer]]\nname=\"b\"\nimage=\"t.png\"\ndepth_mm=-5.0\nsize_mm=[40.0]\n";
  std::string msg;
  try {
    load_scene(write(two), limits);
  } catch (const InputError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("layer[1].image = 't.png': the scene's images hold 64 pixels up to this one, more than the "
                     "limit of 63 pixels for a scene"),
            std::string::npos)
      << msg;
  limits.max_total_pixels = 64;
  EXPECT_EQ(load_scene(write(two), limits).scene.layers.size(), 2u);
}

TEST_F(SceneFile, DisplaySizeIsLimitedToWhatRealPanelsNeed) {
  // 8K UHD and the largest allowed panel load; the old limit (16384 px,
  // 8192 lenses a side) took 8 s and 2.2 GB to render a frame.
  EXPECT_NO_THROW(
      load_scene(write("[display]\npanel_px = [7680, 4320]\nlens_count = [4096, 4096]\n" + std::string(kLayer))));
  EXPECT_NO_THROW(load_scene(write("[display]\npanel_px = [5120, 8192]\n" + std::string(kLayer))));
  const std::vector<BadCase> cases = {
      {"panel side", "[display]\npanel_px = [16384, 100]\n", {"display.panel_px[0] = 16384", "1 and 8192"}},
      {"panel area",
       "[display]\npanel_px = [8192, 8192]\n",
       {"display.panel_px = [8192, 8192]", "67108864 pixels, more than the limit of 41943040"}},
      {"lenses", "[display]\nlens_count = [100, 8192]\n", {"display.lens_count[1] = 8192", "1 and 4096"}},
  };
  for (const BadCase& c : cases) {
    const std::string msg = error_of(c.text + kLayer);
    EXPECT_NE(msg.find("scene.toml"), std::string::npos) << c.what << ": " << msg;
    for (const std::string& e : c.expect) EXPECT_NE(msg.find(e), std::string::npos) << c.what << ": " << msg;
  }
}

TEST_F(SceneFile, LimitsTableRaisesOrLowersTheLimits) {
  const toml::table t = toml::parse(
      "image_file_mib = 128\nimage_px = 100000000\nlayers = 100\nscene_px = 300000000\nframe_samples = 1000\n"
      "scene_mib = 64\n");
  TomlReader r(t, "lippmannd.toml", "limits.");
  SceneLimits l;
  read_scene_limits(r, l);
  EXPECT_EQ(l.image.max_file_bytes, std::uint64_t(128) << 20);
  EXPECT_EQ(l.image.max_pixels, 100000000u);
  EXPECT_EQ(l.max_layers, 100);
  EXPECT_EQ(l.max_total_pixels, 300000000u);
  EXPECT_EQ(l.max_frame_samples, 1000u);
  EXPECT_EQ(l.max_scene_bytes, std::uint64_t(64) << 20);
  const toml::table bad = toml::parse("layers = 1000\n");
  TomlReader b(bad, "lippmannd.toml", "limits.");
  try {
    read_scene_limits(b, l);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lippmannd.toml: limits.layers = 1000: must be an integer between 1 and 256"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
// Issue 26, defect 1: a frame's work is panel pixels x rays a pixel x
// layers, refused past [limits] frame_samples with the figures.
TEST_F(SceneFile, AFramesWorkIsCountedAndAScenePastTheBudgetIsRefused) {
  render::Scene s;
  s.display.panel_w_px = 1024;
  s.display.panel_h_px = 768;
  s.layers.resize(64);
  render::Effects e;
  e.supersample = 16;
  EXPECT_EQ(frame_samples(s, e), 1024ULL * 768 * 256 * 64);  // 12.9 G: 21 s a frame
  e.supersample = 1;
  EXPECT_EQ(frame_samples(s, e), 1024ULL * 768 * 64);
  s.display.panel_w_px = 8192;
  s.display.panel_h_px = 5120;
  EXPECT_EQ(frame_samples(s, e), 8192ULL * 5120 * 64);  // 2.7 G: 3.6 s a frame
  LoadedScene loaded;
  loaded.file = "hostile/scene.toml";
  loaded.scene = s;
  loaded.effects = e;
  try {
    check_frame_cost(loaded, SceneLimits{});
    ADD_FAILURE() << "no error";
  } catch (const InputError& err) {
    EXPECT_EQ(std::string(err.what()),
              "hostile/scene.toml: layer = 64 layers x 1^2 rays x 8192 x 5120 pixels: a frame of 2684354560 samples, "
              "more than the limit of 536870912 ([limits] frame_samples: a frame must stay far inside the watchdog)");
  }
  // The seed's scene at supersample 16 fits the default budget; a raised limit admits more.
  loaded.scene.layers.resize(2);
  loaded.scene.display = render::DisplayParams{};
  loaded.effects.supersample = 16;
  EXPECT_NO_THROW(check_frame_cost(loaded, SceneLimits{}));
  loaded.scene.layers.resize(64);
  SceneLimits raised;
  raised.max_frame_samples = std::uint64_t(1) << 40;
  EXPECT_NO_THROW(check_frame_cost(loaded, raised));
}

}  // namespace lippmann::formats

namespace lippmann::formats {
namespace {

render::Layer sized_layer(int w, int h) {
  render::Layer l;
  l.image = std::make_shared<render::ImageRGBA8>(w, h);
  return l;
}

// Issue 26, defect 5: what a scene holds, by part, and the budget the
// memory limit leaves it.
TEST(SceneBytes, ImagesCopiesTablesAndTheGpusTexturesAreCounted) {
  render::Scene s;  // 1024 x 768, axis-aligned
  s.layers = {sized_layer(1000, 1000), sized_layer(2048, 2049), sized_layer(10, 10)};
  render::Effects e;
  const SceneBytes cpu = scene_bytes(s, e, false);
  EXPECT_EQ(cpu.images, 4ULL * (1000 * 1000 + 2048 * 2049 + 100));
  // The 2048 x 2049 layer is past the copies' budget after the first; the
  // third still fits (CpuRenderer's rule, in file order).
  EXPECT_EQ(cpu.copies, 16ULL * (1000 * 1000 + 100));
  EXPECT_EQ(cpu.tables, 4ULL * 1024 * 768 + 3ULL * (1024 + 768) * 24);
  EXPECT_EQ(cpu.gpu, 0u);
  const SceneBytes gpu = scene_bytes(s, e, true);
  EXPECT_EQ(gpu.gpu, 4ULL * 3 * 2048 * 2049 + 8ULL * 1024 * 768) << "every layer as large as the largest";
  s.display.rotation_deg = 1.0;
  EXPECT_GT(scene_bytes(s, e, true).gpu, gpu.gpu) << "a rotated grid's lens texture";
  EXPECT_GT(scene_bytes(s, e, false).tables, cpu.tables) << "a rotated grid's lens table";
  e.supersample = 4;
  EXPECT_GT(scene_bytes(s, e, false).tables, scene_bytes(s, render::Effects{}, false).tables);
}

TEST(SceneBytes, TheBudgetIsTheLimitOrHalfOfWhatTheMemoryLimitLeaves) {
  SceneLimits l;
  render::DisplayParams d;
  std::string why;
  EXPECT_EQ(scene_byte_budget(l, d, &why), std::uint64_t(1536) << 20);
  EXPECT_EQ(why, "[limits] scene_mib");
  l.memory_limit = std::uint64_t(24) << 30;  // plenty: the configured limit decides
  EXPECT_EQ(scene_byte_budget(l, d, &why), std::uint64_t(1536) << 20);
  l.memory_limit = std::uint64_t(1) << 30;
  const std::uint64_t frames = 16ULL * 1024 * 768;
  EXPECT_EQ(scene_byte_budget(l, d, &why), ((std::uint64_t(1) << 30) - kMemoryHeadroom - frames) / 2);
  EXPECT_NE(why.find("memory limit of 1024 MiB"), std::string::npos) << why;
  l.memory_limit = 1000;  // less than the headroom: nothing fits, no wrap-around
  EXPECT_EQ(scene_byte_budget(l, d), 0u);
}

TEST(SceneBytes, AScenePastTheBudgetIsRefusedWithItsFigureByPart) {
  LoadedScene loaded;
  loaded.file = "big/scene.toml";
  loaded.scene.layers = {sized_layer(4096, 4096)};
  SceneLimits l;
  l.max_scene_bytes = std::uint64_t(64) << 20;
  try {
    check_memory_cost(loaded, l);
    ADD_FAILURE() << "no error";
  } catch (const InputError& err) {
    EXPECT_EQ(std::string(err.what()),
              "big/scene.toml: layer = 1 layers: the scene would hold 68 MiB (images 64 MiB, float copies 0 MiB, "
              "tables 4 MiB), more than the 64 MiB a scene may hold under [limits] scene_mib");
  }
  l.max_scene_bytes = std::uint64_t(128) << 20;
  EXPECT_NO_THROW(check_memory_cost(loaded, l));
  l.count_gpu = true;  // the texture array doubles it
  EXPECT_THROW(check_memory_cost(loaded, l), InputError);
}

}  // namespace
}  // namespace lippmann::formats

// The lippmann program end to end: exit statuses, JSON outputs, files written.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "formats/image_io.h"
#include "tests/common/feature_libraries.h"
#include "tests/common/run_command.h"

namespace {

namespace fs = std::filesystem;

using Result = lippmann::test::CommandResult;
using lippmann::test::run_command;

Result run(const std::string& args) {
  return run_command(std::string(LIPPMANN_BIN) + " " + args);
}

const std::string kScenes = std::string(LIPPMANN_SOURCE_DIR) + "/scenes";

TEST(Cli, OpticsJsonHasTheDocumentedKeys) {
  const Result r = run("optics --json --scene " + kScenes + "/default/scene.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["viewing_angle_deg"].get<double>(), 20.41, 0.01);
  EXPECT_NEAR(j["pixels_per_lens"].get<double>(), 6.803, 0.001);
  EXPECT_EQ(j["mode"], "DPII");
  EXPECT_EQ(j["layers"].size(), 2u);
  EXPECT_TRUE(j["warnings"].empty());
}

TEST(Cli, OpticsWarnsAboutALayerOutsideTheSharpRange) {
  const fs::path dir = fs::temp_directory_path() / ("lippmann_cli_far_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(kScenes + "/default/boat.png", dir / "boat.png", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "s.toml") << "[[layer]]\nname=\"far\"\nimage=\"boat.png\"\ndepth_mm=60.0\nsize_mm=[20.0]\n";
  const Result r = run("optics --json --scene " + (dir / "s.toml").string());
  fs::remove_all(dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_FALSE(j["layers"][0]["sharp"].get<bool>());
  EXPECT_NE(r.err.find("'far'"), std::string::npos);
}

TEST(Cli, RenderEveryShippedSceneAndReconstruct) {
  const fs::path out = fs::temp_directory_path() / ("lippmann_cli_out_" + std::to_string(::getpid()));
  for (const char* scene : {"default", "fields", "tunnel", "text"}) {
    const std::string s = kScenes + "/" + scene + "/scene.toml";
    const fs::path eia = out / (std::string(scene) + ".png");
    Result r = run("render --scene " + s + " --out " + eia.string() + " --threads 2");
    ASSERT_EQ(r.status, 0) << scene << ": " << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;  // shipped scenes load without warnings
    const auto img = lippmann::formats::load_image(eia);
    EXPECT_EQ(img.width, 1024);
    EXPECT_EQ(img.height, 768);
    r = run("reconstruct --in " + eia.string() + " --scene " + s + " --view-deg 5,-3 --out " +
            (out / "view.png").string());
    EXPECT_EQ(r.status, 0) << r.err;
    r = run("reconstruct --in " + eia.string() + " --scene " + s + " --depth 8 --out " + (out / "plane.png").string());
    EXPECT_EQ(r.status, 0) << r.err;
  }
  const Result scan = run("reconstruct --in " + (out / "default.png").string() + " --scan 17,19,1");
  EXPECT_EQ(scan.status, 0) << scan.err;
  EXPECT_NE(scan.out.find("\"disagreement\""), std::string::npos);
  fs::remove_all(out);
}

TEST(Cli, ReconstructThroughTheSheetAsItSits) {
  // Rendered for an unturned sheet, seen through one turned 1 degree (given
  // as a key and as a file): the plane at the boat's depth changes, the same
  // way for both. What the error costs is measured in render_registration_test.
  const fs::path out = fs::temp_directory_path() / ("lippmann_cli_true_" + std::to_string(::getpid()));
  fs::create_directories(out);
  const fs::path eia = out / "eia.png";
  ASSERT_EQ(run("render --out " + eia.string() + " --threads 2").status, 0);
  auto plane = [&](const std::string& name, const std::string& extra) {
    const fs::path png = out / name;
    const Result r = run("reconstruct --in " + eia.string() + " --depth 18 --out " + png.string() + extra);
    EXPECT_EQ(r.status, 0) << r.err;
    return lippmann::formats::load_image(png);
  };
  const auto registered = plane("registered.png", "");
  const auto turned = plane("turned.png", " --true-rotation-deg 1");
  {
    std::ofstream f(out / "true.toml");
    f << "[display]\nrotation_deg = 1.0\n";
  }
  const auto from_file = plane("file.png", " --true-display " + (out / "true.toml").string());
  // The turned array's bounding box is larger: compare the centres.
  ASSERT_GE(turned.width, registered.width);
  const int dx = (turned.width - registered.width) / 2, dy = (turned.height - registered.height) / 2;
  double diff = 0;
  for (int r = registered.height / 4; r < 3 * registered.height / 4; ++r)
    for (int c = registered.width / 4; c < 3 * registered.width / 4; ++c)
      for (int k = 0; k < 3; ++k) diff += std::abs(registered.at(c, r)[k] - turned.at(c + dx, r + dy)[k]);
  EXPECT_GT(diff / (double(registered.width) * registered.height / 4.0 * 3.0), 5.0);  // mean levels per channel
  EXPECT_EQ(turned.pixels, from_file.pixels);
  {
    std::ofstream f(out / "bad.toml");
    f << "[display]\nlens_pitch_px = [0.5, 6.8]\n";
  }
  const Result bad =
      run("reconstruct --in " + eia.string() + " --scan 18,18,1 --true-display " + (out / "bad.toml").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.toml: display.lens_pitch_px[0] = 0.5"), std::string::npos) << bad.err;
  fs::remove_all(out);
}

TEST(Cli, MoveAndBenchPrintOneJsonLine) {
  const Result r = run("render --move boat=3,-2,15 --supersample 2 --threads 1 --bench 3");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["threads"], 1);
  EXPECT_EQ(j["supersample"], 2);
  EXPECT_GT(j["median_ms"].get<double>(), 0.0);
  EXPECT_TRUE(j.contains("move_median_ms"));
}

TEST(Cli, BadInputExitsTwoWithAMessage) {
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"render --scene /nonexistent/scene.toml --out /tmp/x.png", "/nonexistent/scene.toml"},
      {"render --move ship=1,2,3 --out /tmp/x.png", "no layer 'ship'"},
      {"render --move boat=1,nan,3 --out /tmp/x.png", "three finite numbers"},
      {"render --supersample 0 --out /tmp/x.png", "supersample"},
      {"render", "--out"},
      {"frobnicate", "frobnicate"},
      {"reconstruct --in /nonexistent.png --depth 3 --out /tmp/x.png", "/nonexistent.png"},
      {"reconstruct --in " + kScenes + "/default/boat.png --depth 3 --out /tmp/x.png", "display panel is 1024x768"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST(Cli, RuntimeFailureExitsOne) {
  // An output path that cannot be written is not bad input but a failure.
  const Result r = run("render --out /proc/lippmann_cannot_write.png");
  EXPECT_EQ(r.status, 1) << r.err;
}

TEST(Cli, HelpExitsZero) {
  EXPECT_EQ(run("--help").status, 0);
  EXPECT_EQ(run("render --help").status, 0);
}

// lippmann links no display, camera or GPU library; lippmann-hw runs the
// subcommands that need one (service/cli/hand_over.h).
const std::regex kHardwareLibrary("gbm|EGL|GLES|drm|camera|gpiod");

std::vector<std::string> hardware_libraries(const std::string& ldd_output) {
  std::vector<std::string> found;
  std::istringstream lines(ldd_output);
  for (std::string line; std::getline(lines, line);)
    if (std::regex_search(line, kHardwareLibrary)) found.push_back(line);
  return found;
}

TEST(CliHandOver, LippmannLinksNoDisplayCameraOrGpuLibrary) {
  const Result r = run_command("ldd " + std::string(LIPPMANN_BIN));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_NE(r.out.find("libc.so"), std::string::npos) << "not a listing of the program's libraries:\n" << r.out;
  const std::vector<std::string> found = hardware_libraries(r.out);
  EXPECT_TRUE(found.empty()) << found.size() << " of them, the first: " << found.front();
}

TEST(CliHandOver, TheSameCheckSeesThemInLippmannHw) {
  const Result r = run_command("ldd " + std::string(LIPPMANN_HW_BIN));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> found = hardware_libraries(r.out);
  std::vector<const char*> libs{"libdrm"};  // and those of the optional features built
  for (const lippmann::common::BuildFeature& f : lippmann::common::kBuildFeatures)
    if (f.built)
      for (const char* lib : lippmann::test::libraries_of(f)) libs.push_back(lib);
  for (const char* lib : libs)
    EXPECT_TRUE(std::any_of(found.begin(), found.end(), [&](const std::string& l) { return l.find(lib) != l.npos; }))
        << lib << " not found by the check in:\n"
        << r.out;
}

TEST(CliHandOver, HandedOverCommandsKeepTheirCommandLines) {
  const Result help = run("--help");
  for (const char* name : {"devices", "track", "render"})
    EXPECT_NE(help.out.find(std::string("\n  ") + name + " "), std::string::npos) << name << "\n" << help.out;
  // Options only lippmann-hw defines: its help came back.
  Result r = run("devices --help");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("--no-libcamera"), std::string::npos) << r.out;
  r = run("track --help");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("--rig"), std::string::npos) << r.out;
  r = run("devices --no-libcamera");
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* heading : {"V4L2 cameras:", "GPIO chips:", "DRM devices:"})
    EXPECT_NE(r.out.find(heading), std::string::npos) << heading << "\n" << r.out;
  // Exit statuses come back too.
  r = run("track --left x");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--rig"), std::string::npos) << r.err;
}

TEST(CliHandOver, WithoutLippmannHwTheMessageSaysWhatIsMissing) {
  const fs::path installed = fs::path(LIPPMANN_LIBEXEC_DIR) / "lippmann-hw";
  if (fs::exists(installed)) GTEST_SKIP() << installed << " is installed: lippmann would run it";
  const fs::path dir = fs::temp_directory_path() / ("lippmann_cli_alone_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(LIPPMANN_BIN, dir / "lippmann", fs::copy_options::overwrite_existing);
  for (const char* args : {"devices", "track --help", "render --gpu --bench 1"}) {
    const Result r = run_command((dir / "lippmann").string() + " " + args);
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_NE(r.err.find((dir / "lippmann-hw").string()), std::string::npos) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(installed.string()), std::string::npos) << args << "\n" << r.err;
  }
  EXPECT_EQ(run_command((dir / "lippmann").string() + " optics").status, 0);  // the rest needs no lippmann-hw
  fs::remove_all(dir);
}

}  // namespace

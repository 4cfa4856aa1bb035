// `lippmann render --gpu` end to end: the program writes the same elemental
// image array as the CPU path (within the bound of tests/gpu/gpu_compare.h) and
// `--bench` prints the CPU path's JSON keys plus gpu_renderer.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "tests/gpu/gpu_compare.h"

namespace lippmann {
namespace {

const std::string kLippmann = LIPPMANN_BINARY_DIR "/bin/lippmann";

// Runs a command; returns its stdout (and stderr when `with_stderr`) and sets
// `status` to its exit status.
std::string run(const std::string& cmd, int& status, bool with_stderr = false) {
  std::string out;
  FILE* p = popen((cmd + (with_stderr ? " 2>&1" : " 2>/dev/null")).c_str(), "r");
  if (!p) return out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int rc = pclose(p);
  status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return out;
}

std::string render_gpu_command(const std::string& scene, const std::filesystem::path& out, bool move) {
  return kLippmann + " render --gpu --scene " + scene + " --out " + out.string() + (move ? " --move boat=4,-2,16" : "");
}

TEST(RenderCli, GpuOutputMatchesTheCpuRendererOnEveryScene) {
  const auto tmp = std::filesystem::temp_directory_path() / ("lippmann_gpu_cli_" + std::to_string(getpid()));
  std::filesystem::create_directories(tmp);
  for (const std::string name : {"default", "fields", "text", "tunnel"}) {
    const std::string scene = LIPPMANN_SOURCE_DIR "/scenes/" + name + "/scene.toml";
    const auto out = tmp / (name + ".png");
    const bool move = name == "default";  // also a --move of the interactive boat
    int status = -1;
    run(render_gpu_command(scene, out, move), status);
    ASSERT_EQ(status, 0) << name;
    const formats::LoadedScene s = formats::load_scene(scene);
    render::CpuRenderer cpu(s.scene, s.effects);
    if (move) {
      ASSERT_TRUE(cpu.move_layer(render::find_layer(s.scene, "boat"), 4, -2, 16).ok);
    }
    cpu.render();
    const auto a = test::compare(cpu, formats::load_image(out));
    EXPECT_TRUE(a.ok()) << name << ": " << test::describe(a);
  }
  std::filesystem::remove_all(tmp);
}

TEST(RenderCli, GpuBenchPrintsTheCpuKeysAndTheGlRenderer) {
  int status = -1;
  const std::string gpu = run(kLippmann + " render --gpu --bench 2", status);
  ASSERT_EQ(status, 0);
  const std::string cpu = run(kLippmann + " render --bench 2", status);
  ASSERT_EQ(status, 0);
  const auto jg = nlohmann::json::parse(gpu), jc = nlohmann::json::parse(cpu);
  for (const auto& [key, value] : jc.items()) EXPECT_TRUE(jg.contains(key)) << key;
  EXPECT_EQ(jg["renderer"], "gpu");
  EXPECT_FALSE(jg["gpu_renderer"].get<std::string>().empty());
  EXPECT_EQ(jg["frames"], 2);
  EXPECT_GT(jg["median_ms"].get<double>(), 0.0);
}

TEST(RenderCli, WithoutAnEglVendorLibraryGpuFailsWithExitOneAndSaysWhy) {
  int status = -1;
  const std::string out =
      run("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/vendor.json " + kLippmann + " render --gpu --out /dev/null",
          status, true);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("no EGL implementation"), std::string::npos) << out;
}

}  // namespace
}  // namespace lippmann

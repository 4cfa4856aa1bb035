// The scene loader (formats/scene_file): load_scene on the bytes as
// scene.toml, in a directory that holds a small PNG under the name of every
// image of the shipped scenes (scenes/*/*.png), so that the seeds reach past
// their layers' images to the keys after them; then the daemon's cost checks
// (the frame's work, the bytes held).

#include <filesystem>
#include <string>

#include "formats/errors.h"
#include "formats/image_io.h"
#include "formats/scene_file.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

const std::filesystem::path& scene_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = lippmann::fuzz::scratch_dir() / "scene";
    std::filesystem::create_directories(d);
    lippmann::render::ImageRGBA8 img(6, 4);
    for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(i * 37);
    lippmann::formats::save_image(d / "a.png", img);
    std::error_code ec;
    for (const auto& s : std::filesystem::directory_iterator(LIPPMANN_SOURCE_DIR "/scenes", ec))
      for (const auto& f : std::filesystem::directory_iterator(s.path(), ec))
        if (f.path().extension() == ".png") std::filesystem::copy_file(d / "a.png", d / f.path().filename(), ec);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = scene_dir() / "scene.toml";
  lippmann::fuzz::write_input("scene/scene.toml", data, size);
  namespace formats = lippmann::formats;
  // The daemon's checks too (issue 26): the frame's work and the bytes the
  // scene holds, as under a 1 GiB memory limit with the GPU counted. A scene
  // they pass holds no more than its budget.
  formats::SceneLimits limits;
  limits.memory_limit = std::uint64_t(1) << 30;
  limits.count_gpu = true;
  try {
    const formats::LoadedScene s = formats::load_scene(file, limits);
    formats::check_frame_cost(s, limits);
    formats::check_memory_cost(s, limits);
    if (formats::scene_bytes(s.scene, s.effects, true).total() > formats::scene_byte_budget(limits, s.scene.display))
      __builtin_trap();
  } catch (const formats::InputError&) {
  }
  return 0;
}

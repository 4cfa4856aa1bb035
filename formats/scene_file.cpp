#include "formats/scene_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/format.h"
#include "formats/errors.h"
#include "formats/image_io.h"
#include "render/cpu_renderer.h"

namespace lippmann::formats {

void read_display(TomlReader& t, render::DisplayParams& d) {
  auto count = [&](const char* key, int& a, int& b) {
    if (auto v = t.integer_pair(key)) {
      for (long long x : *v)
        if (x < 1 || x > 100000) t.fail(key, "entries must be between 1 and 100000");
      a = int((*v)[0]);
      b = int((*v)[1]);
    }
  };
  count("panel_px", d.panel_w_px, d.panel_h_px);
  count("lens_count", d.lens_nx, d.lens_ny);
  if (auto v = t.number("pixel_pitch_mm")) d.pixel_pitch_mm = *v;
  if (auto v = t.number("lens_pitch_mm")) d.lens_pitch_mm = *v;
  if (auto v = t.number("focal_mm")) d.focal_mm = *v;
  if (auto v = t.number("gap_mm")) d.gap_mm = *v;
  if (auto v = t.numbers("panel_offset_mm", 2, 2)) {
    d.panel_offset_x_mm = (*v)[0];
    d.panel_offset_y_mm = (*v)[1];
  }
  if (auto v = t.number("viewer_distance_mm")) d.viewer_distance_mm = *v;
  // The sheet's registration (docs/registration.md); validate() checks ranges.
  if (auto v = t.number("rotation_deg")) d.rotation_deg = *v;
  if (auto v = t.numbers("lens_pitch_px", 2, 2)) d.lens_pitch_px = std::array<double, 2>{(*v)[0], (*v)[1]};
  t.reject_unknown();
}

void read_scene_limits(TomlReader& t, SceneLimits& l) {
  auto count = [&](const char* key, long long max) -> std::optional<long long> {
    auto v = t.integer(key);
    if (v && (*v < 1 || *v > max)) t.fail(key, "must be an integer between 1 and " + std::to_string(max));
    return v;
  };
  // The ceilings: OpenCV's own (2^30 pixels an image), a 4 GiB file, the
  // 256 layers of a GLES 3 texture array, 2^32 pixels (16 GiB) a scene.
  if (auto v = count("image_file_mib", 4096)) l.image.max_file_bytes = std::uint64_t(*v) << 20;
  if (auto v = count("image_px", 1LL << 30)) l.image.max_pixels = std::uint64_t(*v);
  if (auto v = count("layers", 256)) l.max_layers = int(*v);
  if (auto v = count("scene_px", 1LL << 32)) l.max_total_pixels = std::uint64_t(*v);
  // 2^40 samples: about ten minutes a frame; beyond that no watchdog helps.
  if (auto v = count("frame_samples", 1LL << 40)) l.max_frame_samples = std::uint64_t(*v);
  // 1 TiB: past any board; the memory limit bounds it anyway.
  if (auto v = count("scene_mib", 1LL << 20)) l.max_scene_bytes = std::uint64_t(*v) << 20;
  t.reject_unknown();
}

std::uint64_t frame_samples(const render::Scene& scene, const render::Effects& effects) {
  const auto ss = std::uint64_t(std::max(1, effects.supersample));
  return std::uint64_t(std::max(0, scene.display.panel_w_px)) * std::uint64_t(std::max(0, scene.display.panel_h_px)) *
         ss * ss * scene.layers.size();
}

void check_frame_cost(const LoadedScene& s, const SceneLimits& limits) {
  const std::uint64_t samples = frame_samples(s.scene, s.effects);
  if (samples <= limits.max_frame_samples) return;
  const render::DisplayParams& d = s.scene.display;
  throw_input(s.file, "layer",
              std::to_string(s.scene.layers.size()) + " layers x " + std::to_string(s.effects.supersample) +
                  "^2 rays x " + std::to_string(d.panel_w_px) + " x " + std::to_string(d.panel_h_px) + " pixels",
              "a frame of " + std::to_string(samples) + " samples, more than the limit of " +
                  std::to_string(limits.max_frame_samples) +
                  " ([limits] frame_samples: a frame must stay far inside the watchdog)");
}

SceneBytes scene_bytes(const render::Scene& scene, const render::Effects& effects, bool count_gpu) {
  using U = std::uint64_t;
  const render::DisplayParams& d = scene.display;
  const U w = U(std::max(0, d.panel_w_px)), h = U(std::max(0, d.panel_h_px));
  const U n = U(std::clamp(effects.supersample, 1, 16));
  const U lenses = U(std::max(0, d.lens_nx)) * U(std::max(0, d.lens_ny));
  const bool rotated = render::is_rotated(d);
  SceneBytes b;
  const std::vector<bool> copied = render::CpuRenderer::float_copied(scene);
  U max_w = 1, max_h = 1;
  for (std::size_t i = 0; i < scene.layers.size(); ++i) {
    const render::Layer& l = scene.layers[i];
    const U iw = l.image ? U(l.image->width) : 0, ih = l.image ? U(l.image->height) : 0;
    b.images += 4 * iw * ih;
    if (copied[i]) b.copies += 16 * iw * ih;
    max_w = std::max(max_w, iw);
    max_h = std::max(max_h, ih);
  }
  const U layers = scene.layers.size();
  // The frame; per layer and sub-ray column or row its taps, weights and
  // flags (AxisSampling, 13 bytes, and the packed taps, 8); a rotated grid's
  // lens index per pixel, per-lens texel terms per layer, lens centres.
  b.tables = 4 * w * h + layers * (w + h) * n * 24;
  if (rotated) b.tables += 4 * w * h + layers * lenses * 16 + lenses * 32 + (w + h) * n * 8 * (layers + 1);
  if (count_gpu) {
    // The texture array (every layer as large as the largest), the render
    // target and its read-back, a rotated grid's RGBA32F lens texture.
    b.gpu = 4 * layers * max_w * max_h + 8 * w * h;
    if (rotated) b.gpu += 16 * w * h;
  }
  return b;
}

std::uint64_t scene_byte_budget(const SceneLimits& limits, const render::DisplayParams& display, std::string* why) {
  if (why) *why = "[limits] scene_mib";
  std::uint64_t budget = limits.max_scene_bytes;
  if (limits.memory_limit > 0) {
    // The frames besides the scene's own: the screenshot's copy, its PNG,
    // the output's buffers.
    const std::uint64_t frames = std::uint64_t(16) * std::uint64_t(std::max(0, display.panel_w_px)) *
                                 std::uint64_t(std::max(0, display.panel_h_px));
    const std::uint64_t reserved = kMemoryHeadroom + frames;
    const std::uint64_t share = limits.memory_limit > reserved ? (limits.memory_limit - reserved) / 2 : 0;
    if (share < budget) {
      budget = share;
      if (why)
        *why = "the daemon's memory limit of " + std::to_string(limits.memory_limit >> 20) +
               " MiB (half of what its headroom and the panel's frames leave: the next scene loads while one is shown)";
    }
  }
  return budget;
}

void check_memory_cost(const LoadedScene& s, const SceneLimits& limits) {
  const SceneBytes b = scene_bytes(s.scene, s.effects, limits.count_gpu);
  std::string why;
  const std::uint64_t budget = scene_byte_budget(limits, s.scene.display, &why);
  if (b.total() <= budget) return;
  const auto mib = [](std::uint64_t v) { return std::to_string((v + (1 << 20) - 1) >> 20) + " MiB"; };
  std::string parts = "images " + mib(b.images) + ", float copies " + mib(b.copies) + ", tables " + mib(b.tables);
  if (limits.count_gpu) parts += ", GPU textures " + mib(b.gpu);
  throw_input(s.file, "layer", std::to_string(s.scene.layers.size()) + " layers",
              "the scene would hold " + mib(b.total()) + " (" + parts + "), more than the " + mib(budget) +
                  " a scene may hold under " + why);
}

namespace {

// `pixels` counts the pixels of the layers read so far, checked against the
// scene's limit from each image's header before it is decoded.
render::Layer read_layer(TomlReader& t, const std::filesystem::path& dir, const SceneLimits& limits,
                         std::uint64_t& pixels) {
  render::Layer l;
  auto name = t.string("name");
  if (!name) t.fail("name", "is required");
  l.name = *name;
  auto image = t.string("image");
  if (!image) t.fail("image", "is required (a PNG or JPEG path, relative to the scene file)");
  const std::filesystem::path path = dir / *image;
  ImageHeader h;
  try {
    h = probe_image(path, limits.image);
  } catch (const InputError& e) {
    t.fail("image", e.what());
  }
  pixels += std::uint64_t(h.width) * h.height;
  if (pixels > limits.max_total_pixels)
    t.fail("image", "the scene's images hold " + std::to_string(pixels) +
                        " pixels up to this one, more than the limit of " + std::to_string(limits.max_total_pixels) +
                        " pixels for a scene");
  // The images alone against what a scene may hold, before decoding (the
  // whole figure, on the display it is shown on, is checked after:
  // check_memory_cost): a scene refused for its bytes never held them.
  std::string why;
  render::DisplayParams no_panel;
  no_panel.panel_w_px = no_panel.panel_h_px = 0;
  const std::uint64_t budget = scene_byte_budget(limits, no_panel, &why);
  if (4 * pixels > budget)
    t.fail("image", "the scene's images hold " + std::to_string((4 * pixels) >> 20) +
                        " MiB up to this one, more than the " + std::to_string(budget >> 20) +
                        " MiB a scene may hold under " + why);
  try {
    l.image = std::make_shared<render::ImageRGBA8>(load_image(path, limits.image));
  } catch (const InputError& e) {
    t.fail("image", e.what());
  }
  auto depth = t.number("depth_mm");
  if (!depth) t.fail("depth_mm", "is required");
  l.depth_mm = *depth;
  auto size = t.numbers("size_mm", 1, 2);
  if (!size) t.fail("size_mm", "is required ([w, h] or [w] to keep the image's aspect)");
  l.width_mm = (*size)[0];
  l.height_mm = size->size() == 2 ? (*size)[1] : l.width_mm * l.image->height / double(l.image->width);
  if (auto c = t.numbers("center_mm", 2, 2)) {
    l.center_x_mm = (*c)[0];
    l.center_y_mm = (*c)[1];
  }
  if (auto v = t.boolean("interactive")) l.interactive = *v;
  t.reject_unknown();
  return l;
}

void read_effects(TomlReader& t, render::Effects& e) {
  if (auto v = t.boolean("occlusion")) e.occlusion = *v;
  if (auto v = t.boolean("alpha")) e.alpha = *v;
  if (auto v = t.boolean("viewer_distance")) e.viewer_distance = *v;
  if (auto v = t.integer("supersample")) {
    if (*v < 1 || *v > 16) t.fail("supersample", "must be between 1 and 16");
    e.supersample = int(*v);
  }
  t.reject_unknown();
}

}  // namespace

LoadedScene load_scene(const std::filesystem::path& file, const SceneLimits& limits) {
  const toml::table root = parse_toml_file(file);
  TomlReader t(root, file);
  render::Scene s;
  if (auto d = t.table("display")) read_display(*d, s.display);
  std::vector<TomlReader> layers = t.table_array("layer");
  // Counted before any image is read: 10,000 layers took 10 s and 1.8 GB.
  if (layers.size() > std::size_t(limits.max_layers))
    throw_input(file, "layer", std::to_string(layers.size()) + " tables",
                "more than the limit of " + std::to_string(limits.max_layers) + " layers for a scene");
  std::uint64_t pixels = 0;
  for (TomlReader& l : layers) s.layers.push_back(read_layer(l, file.parent_path(), limits, pixels));
  if (auto e = t.table("effects")) {
    read_effects(*e, s.effects);
    s.effects_declared = true;
  }
  t.reject_unknown();
  if (s.layers.empty()) throw_input(file, "layer", "", "a scene needs at least one [[layer]]");
  return finish_scene(std::move(s), file);
}

LoadedScene finish_scene(render::Scene s, const std::filesystem::path& origin) {
  const auto issues = render::validate(s);
  if (!issues.empty()) {
    const auto& i = issues.front();
    throw_input(origin, i.key, i.value, i.message);
  }
  LoadedScene out;
  out.file = origin;
  out.needs = render::needed_effects(s);
  if (s.effects_declared) {
    out.effects = s.effects;
    for (const auto& m : render::missing_effects(out.needs, s.effects))
      out.warnings.push_back(origin.string() + ": effects." + m.effect + " is not declared but the scene needs it (" +
                             m.reason + "); rendering without it");
  } else {
    out.effects = render::effects_from_needs(out.needs);
  }
  out.scene = std::move(s);
  return out;
}

void save_scene(const std::filesystem::path& dir, const render::Scene& scene, const std::string& description) {
  std::filesystem::create_directories(dir);
  std::ostringstream t;
  t << "# " << description << "\n# Written by `lippmann export-scenes` from synth/scene_art.cpp.\n";
  t << "# The display is the seed's panel (all [display] keys at their defaults).\n";
  for (const render::Layer& l : scene.layers) {
    const std::string png = l.name + ".png";
    save_image(dir / png, *l.image);
    t << "\n[[layer]]\nname = \"" << l.name << "\"\nimage = \"" << png << "\"\n"
      << "depth_mm = " << common::toml_float(l.depth_mm, 6) << "\nsize_mm = [" << common::toml_float(l.width_mm, 6)
      << "]\n"
      << "center_mm = [" << common::toml_float(l.center_x_mm, 6) << ", " << common::toml_float(l.center_y_mm, 6)
      << "]\n";
    if (l.interactive) t << "interactive = true\n";
  }
  std::ofstream out(dir / "scene.toml");
  out << t.str();
  if (!out) throw std::runtime_error("cannot write " + (dir / "scene.toml").string());
}

}  // namespace lippmann::formats

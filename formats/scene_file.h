#pragma once
// Scene files (TOML): an optional [display] table, [[layer]] entries and an
// optional [effects] table. Every problem is reported at load time with the
// file, the key and the value (docs/scenes.md).

#include <filesystem>
#include <string>
#include <vector>

#include "formats/limits.h"
#include "formats/toml_reader.h"
#include "render/effects.h"
#include "render/scene.h"

namespace lippmann::formats {

struct LoadedScene {
  std::filesystem::path file;  // empty for a built-in scene
  render::Scene scene;
  render::Effects effects;  // what to render with: the declared table, or the inferred needs
  std::vector<render::EffectNote> needs;
  std::vector<std::string> warnings;
};

/// Reads the keys of a [display] table into `d` (keys left out keep their value).
void read_display(TomlReader& table, render::DisplayParams& d);

/// Reads the keys of a [limits] table into `l` (keys left out keep their
/// value): image_file_mib, image_px, layers, scene_px, frame_samples
/// scene_mib (docs/scenes.md, "Limits").
void read_scene_limits(TomlReader& table, SceneLimits& l);

/// Loads and validates a scene file. Throws InputError, also when the scene
/// exceeds `limits` (checked before the images are decoded).
LoadedScene load_scene(const std::filesystem::path& file, const SceneLimits& limits = {});

/// Validates an in-memory scene (as load_scene does after parsing) and decides
/// its effects. `origin` names it in messages. Throws InputError.
LoadedScene finish_scene(render::Scene scene, const std::filesystem::path& origin);

/// The work of one frame as the renderers do it: panel pixels x rays a
/// pixel (supersample^2) x layers. An upper bound: every layer is charged
/// the whole panel, whatever part of it the layer covers.
std::uint64_t frame_samples(const render::Scene& scene, const render::Effects& effects);

/// Refuses a scene whose frame_samples exceed limits.max_frame_samples (the
/// daemon, on the display the scene is finally shown on): an InputError
/// naming the scene, the figure and the limit ([limits] frame_samples).
void check_frame_cost(const LoadedScene& scene, const SceneLimits& limits);

/// The bytes a scene holds while the daemon shows it, by part (an upper
/// bound, measured against the RSS in tests; docs/scenes.md, "What a scene
/// holds").
struct SceneBytes {
  std::uint64_t images = 0;  // the layers' RGBA8 images: 4 a texel
  std::uint64_t copies = 0;  // the CPU renderer's float copies (CpuRenderer::kFloatTextureBytes at most)
  std::uint64_t tables = 0;  // the frame, per-layer ray tables, a rotated grid's per-pixel lens table
  std::uint64_t gpu = 0;     // the GPU's layer array (layers x the largest layer), lens texture, target
  std::uint64_t total() const { return images + copies + tables + gpu; }
};
SceneBytes scene_bytes(const render::Scene& scene, const render::Effects& effects, bool count_gpu);

/// What one scene may hold under `limits`: max_scene_bytes, or less when the
/// memory limit leaves less (half of it after kMemoryHeadroom and four
/// frames of the panel, for the scene shown while the next one loads).
/// `why` (when given) names the bound that decided.
std::uint64_t scene_byte_budget(const SceneLimits& limits, const render::DisplayParams& display,
                                std::string* why = nullptr);

/// Refuses a scene whose scene_bytes exceed scene_byte_budget: an
/// InputError naming the scene, the figure by part and the bound.
void check_memory_cost(const LoadedScene& scene, const SceneLimits& limits);

/// Writes DIR/scene.toml and one PNG per layer (the [display] is left at its
/// defaults), with `description` as the file's first comment line.
void save_scene(const std::filesystem::path& dir, const render::Scene& scene, const std::string& description);

}  // namespace lippmann::formats

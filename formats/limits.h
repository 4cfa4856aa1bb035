#pragma once
// Limits on what an input file may make the program allocate or compute,
// checked before the work starts (docs/scenes.md, "Limits"). The defaults
// cover every real scene with a wide margin; a user who needs more raises
// them (the [limits] table, read_limits in scene_file.h).

#include <cstdint>

namespace lippmann::formats {

struct ImageLimits {
  /// Bytes of one image file: read whole before decoding. 64 MiB holds a
  /// photograph at the pixel limit as JPEG several times over.
  std::uint64_t max_file_bytes = std::uint64_t(64) << 20;
  /// Width and height each: the largest texture any GLES 3 GPU takes.
  int max_side_px = 16384;
  /// Width x height, from the PNG IHDR or JPEG SOF, before decoding:
  /// 8192 x 8192 (256 MiB as RGBA), 1.6 times the largest panel allowed
  /// (8192 x 5120); a layer sharper than the panel shows nothing more.
  std::uint64_t max_pixels = std::uint64_t(8192) * 8192;
};

struct SceneLimits {
  ImageLimits image;
  /// [[layer]] entries: 64 is what every GLES 3.0 GPU can render (224
  /// fragment uniform vectors, 3 a layer); the shipped scenes use at most 9.
  int max_layers = 64;
  /// Pixels of all layer images together (512 MiB as RGBA): two images at
  /// the pixel limit, or 64 layers of 2 Mpx each.
  std::uint64_t max_total_pixels = std::uint64_t(128) << 20;
  /// The daemon's work budget for one frame (frame_samples in
  /// scene_file.h: panel pixels x rays a pixel x layers). 512 Mi samples
  /// take 0.27 s on 2 cores of the development machine (1.9 G samples/s
  /// measured), a few times that on the board: a frame within the budget
  /// never comes near the unit's 5 s watchdog. The seed's scene at
  /// supersample 16 is 0.4 G; 64 layers at supersample 16 were 12.9 G (21 s a
  /// frame, issue 26).
  std::uint64_t max_frame_samples = std::uint64_t(512) << 20;
  /// The daemon's budget for the bytes a scene holds while shown
  /// (scene_bytes in scene_file.h: its images, the renderer's copies and
  /// tables, the frame, the GPU's textures). 1.5 GiB: two layers at the
  /// pixel limit on either backend. The daemon lowers it to what its memory
  /// limit leaves (memory_limit below).
  std::uint64_t max_scene_bytes = std::uint64_t(1536) << 20;
  /// The daemon's memory limit in bytes (its cgroup's, or the RAM; 0: none
  /// known), read at start and on each reload, not configured: a scene may
  /// then hold at most half of what is left after kMemoryHeadroom and the
  /// panel's frames, since the next scene is loaded while one is shown.
  std::uint64_t memory_limit = 0;
  /// The daemon may draw on the GPU (render.backend auto or gpu): the GPU's
  /// textures are counted too.
  bool count_gpu = false;
};

/// What the daemon holds besides its scenes: its code and libraries, the
/// cameras' buffers, the tracker (about 120 MiB measured, docs/hardening.md),
/// with room to spare.
inline constexpr std::uint64_t kMemoryHeadroom = std::uint64_t(256) << 20;

}  // namespace lippmann::formats

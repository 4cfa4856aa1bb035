#pragma once
// The CPU renderer's last step, a row of premultiplied colours to RGBA bytes,
// exposed for its test (tests/render/store_row_test.cpp): the vector path of
// the build's architecture (SSE2 on x86-64, NEON on aarch64) must give the
// portable path's bytes exactly.

#include <cstdint>

#include "render/cpu_renderer.h"

namespace lippmann::render::detail {

/// The vector path this build compiled into store_row: "sse2", "neon" or
/// "portable" (no vector path; store_row is store_row_portable).
extern const char* const kStoreRowPath;

/// `pixels` colours of `src` (each channel v >= 0) to RGBA bytes at `out`:
/// v * 255 * scale + 0.5 truncated (= rounded), clamped at 255, alpha 255.
void store_row(const RGBAf* src, int pixels, float scale, std::uint8_t* out);

/// The same, one channel at a time: the reference the vector paths match, and
/// their tail (the last pixels % 4).
void store_row_portable(const RGBAf* src, int pixels, float scale, std::uint8_t* out);

}  // namespace lippmann::render::detail

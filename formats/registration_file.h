#pragma once
// The lens sheet's registration on this unit's panel, STATE_DIR/
// display_registration.toml (docs/alignment.md), beside calibration.toml and
// saved the same way (write_file_atomically: a kill at any instant leaves
// the old file or the new one):
//
//   [registration]
//   rotation_deg = 0.0
//   lens_pitch_px = [6.803, 6.803]   # optional
//   panel_offset_mm = [0.0, 0.0]

#include <filesystem>
#include <string>

#include "render/display.h"
#include "render/registration.h"

namespace lippmann::formats {

/// STATE_DIR/display_registration.toml
std::filesystem::path registration_path(const std::filesystem::path& state_dir);

/// The file's text; reads back to exactly `r`.
std::string registration_text(const render::Registration& r);

/// Reads a registration file, strictly: [registration] with rotation_deg and
/// panel_offset_mm required, lens_pitch_px optional, no other key or table;
/// the values checked by render::validate on `nominal` with the registration
/// applied. Throws InputError naming the file, the key and the value.
render::Registration read_registration(const std::filesystem::path& file, const render::DisplayParams& nominal = {});

/// Atomic replace of `file` (write_file_atomically). Throws std::runtime_error
/// naming the path and the system error.
void save_registration(const std::filesystem::path& file, const render::Registration& r);

}  // namespace lippmann::formats

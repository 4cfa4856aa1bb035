#pragma once
// Rig files (TOML): the stereo rig ([rig], convergent or calibrated), skin
// segmentation overrides ([skin]) and tracking options ([tracking]). Every bad
// value is an InputError naming the file, the key and the value. See
// docs/vision.md for the keys; rigs/default.toml is the seed's rig.

#include <filesystem>
#include <string>

#include "vision/rig.h"
#include "vision/tracker.h"

namespace lippmann::formats {

class TomlReader;

struct RigFile {
  vision::Rig rig;
  vision::TrackerConfig tracker;  ///< defaults overridden by [skin] and [tracking]
};

RigFile load_rig_file(const std::filesystem::path& file);

/// Reads the chroma box keys of a [skin] table, `cb = [min, max]` and
/// `cr = [min, max]` (each optional), into s. Also used by the calibration file.
void read_skin_box(TomlReader& t, vision::SkinParams& s);

/// The TOML text of a rig (and, unless defaults, the tracker options), with
/// comment lines in front (each prefixed with "# ").
std::string rig_file_text(const vision::Rig& rig, const std::string& comment = "",
                          const vision::TrackerConfig* tracker = nullptr);

/// Writes rig_file_text() to file (creating its directory).
void save_rig_file(const std::filesystem::path& file, const vision::Rig& rig, const std::string& comment = "");

}  // namespace lippmann::formats

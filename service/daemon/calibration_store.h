#pragma once
// The persisted calibration: the rig-to-display transform and how it was
// obtained, in STATE_DIR/calibration.toml. Saved atomically (temporary file,
// fsync, rename, fsync of the directory), so a crash or a kill -9 at any
// instant leaves the old file or the new one, never a torn one.

#include <filesystem>
#include <optional>
#include <string>

#include "service/daemon/rig_to_display.h"

namespace lippmann::daemon {

struct Calibration {
  RigToDisplay transform = default_rig_to_display();
  std::string source = "default";  ///< "default" or the file it came from
  double rms_mm = 0;               ///< residual of the fit that produced it (0 for the default)
  int points = 0;
  std::string fitted_at;           ///< UTC, ISO 8601, when it was fitted
};

/// STATE_DIR/calibration.toml
std::filesystem::path calibration_path(const std::filesystem::path& state_dir);

/// The file's text (TOML).
std::string calibration_text(const Calibration& c);

/// Reads a calibration file. Throws InputError (file, key, value) when it is
/// unreadable, malformed or its rotation is not a rotation.
Calibration read_calibration(const std::filesystem::path& file);

/// What the daemon does at start: the file when it is good; the default plus
/// a warning (in `warning`) when it is missing or corrupt. Never throws.
Calibration load_calibration_or_default(const std::filesystem::path& file, std::string& warning);

/// Atomic replace of `file` (its directory is created). Throws std::runtime_error
/// naming the path and the system error.
void save_calibration(const std::filesystem::path& file, const Calibration& c);

/// Writes `text` to `file` atomically: FILE.tmp.PID, fsync, rename over FILE, fsync the directory.
void write_file_atomically(const std::filesystem::path& file, const std::string& text);

}  // namespace lippmann::daemon

#pragma once
// The persisted calibration: the rig-to-display transform and how it was
// obtained, and the skin model renewed from the user's hand, in
// STATE_DIR/calibration.toml. Saved atomically (temporary file,
// fsync, rename, fsync of the directory), so a crash or a kill -9 at any
// instant leaves the old file or the new one, never a torn one.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "calibration/rig_to_display.h"
#include "vision/skin.h"

namespace lippmann::formats {

struct Calibration {
  calibration::RigToDisplay transform = calibration::default_rig_to_display();
  std::string source = "default";  ///< "default" or the file it came from
  double rms_mm = 0;               ///< residual of the fit that produced it (0 for the default)
  int points = 0;
  std::string fitted_at;  ///< UTC, ISO 8601, when it was fitted
  /// The chroma box fitted to the user's hand (only its cb/cr ranges are
  /// used and saved); nothing: the rig file's (or the default) box applies.
  std::optional<vision::SkinParams> skin;
  long skin_samples = 0;  ///< hand pixels the box was fitted from
};

/// `base` with the calibration's chroma box, when it has one.
vision::SkinParams skin_with_calibration(vision::SkinParams base, const Calibration& c);

/// STATE_DIR/calibration.toml
std::filesystem::path calibration_path(const std::filesystem::path& state_dir);

/// The file's text (TOML).
std::string calibration_text(const Calibration& c);

/// Reads a calibration file. Throws InputError (file, key, value) when it is
/// unreadable, malformed, its rotation is not a rotation or its skin box is
/// not a box of chroma levels.
Calibration read_calibration(const std::filesystem::path& file);

/// What the daemon does at start: the file when it is good; the default plus
/// a warning (in `warning`) when it is missing or corrupt. Never throws.
Calibration load_calibration_or_default(const std::filesystem::path& file, std::string& warning);

/// Atomic replace of `file` (its directory is created). Throws std::runtime_error
/// naming the path and the system error.
void save_calibration(const std::filesystem::path& file, const Calibration& c);

/// What write_file_atomically does with a directory that is not there.
enum class MissingDirectory { create, refuse };

/// Writes `text` to `file` atomically: FILE.tmp.PID (created exclusively,
/// never through a symbolic link), fsync, rename over FILE, fsync the
/// directory. Files stay what they are: an existing FILE that is not a
/// regular file (a symbolic link, a device node, a FIFO, a socket, a
/// directory) is refused, never followed or replaced. A missing directory is
/// created (the daemon's state) or, `refuse`, an error naming it (a path a
/// user typed). Throws std::runtime_error naming the path and the reason.
void write_file_atomically(const std::filesystem::path& file, const std::string& text,
                           MissingDirectory missing = MissingDirectory::create);

/// Removes the temporary files write_file_atomically(file) left when its
/// process was killed mid-save: FILE.tmp.PID (PID all digits) beside `file`,
/// for a PID that is no live process, or this process's own (a leftover of an
/// earlier process that had its PID: call this before this process saves
/// `file`, at start). A temporary of another live process, maybe saving now,
/// stays. Returns how many were removed; never throws (a directory that cannot
/// be read removes nothing).
std::size_t remove_stale_temporaries(const std::filesystem::path& file);

}  // namespace lippmann::formats

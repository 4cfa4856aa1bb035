#pragma once
// The times of a recorded stereo sequence, for `lippmann track --timestamps`
// (docs/vision.md): one line per pair, the midpoints of the left and the
// right exposure in ns, as the daemon's frames carry them
// (drivers::Frame::exposure_mid_ns, CLOCK_MONOTONIC):
//
//   # left_ns      right_ns
//   5012345678000  5012360911000
//   5045678901000  5045694234000   # the right camera 15 ms behind
//
// Integers separated by whitespace; `#` starts a comment to the end of the
// line; blank lines are skipped. Each camera's times increase from one pair
// to the next: a time going backwards is an error, not a restart.

#include <filesystem>
#include <string_view>
#include <vector>

#include "vision/tracker.h"

namespace lippmann::formats {

struct PairTimesLine {
  vision::PairTimes times;
  int line = 0;  ///< where in the file, from 1: what an error names
};

/// The pairs' times in `text`; throws InputError naming `file`, the line and
/// the value (not an integer, not two of them, a time going backwards, none).
std::vector<PairTimesLine> parse_pair_times(std::string_view text, const std::filesystem::path& file);

/// The same from the file; throws InputError when it cannot be read.
std::vector<PairTimesLine> read_pair_times(const std::filesystem::path& file);

}  // namespace lippmann::formats

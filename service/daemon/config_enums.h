#pragma once
// The configuration's enums as the files spell them: one table per enum,
// which both reads a value (spelling_to) and prints it (spelling_of, and the
// to_string of config.h). "auto" is the one spelling of "choose for me"
// wherever a key offers it.

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "service/daemon/config.h"

namespace lippmann::daemon {

template <class E>
struct Spelling {
  std::string_view text;
  E value;
  /// An old spelling: still read, with a warning; never printed or offered.
  bool deprecated = false;
};

// The tables (config_enums.cpp). Each value's first spelling that is not
// deprecated is the one printed.
std::span<const Spelling<CameraConfig::Kind>> spellings(CameraConfig::Kind /*tag*/);
std::span<const Spelling<OutputConfig::Kind>> spellings(OutputConfig::Kind /*tag*/);
std::span<const Spelling<OutputConfig::Modeset>> spellings(OutputConfig::Modeset /*tag*/);
std::span<const Spelling<RenderConfig::Backend>> spellings(RenderConfig::Backend /*tag*/);
std::span<const Spelling<SimulationConfig::Path>> spellings(SimulationConfig::Path /*tag*/);
std::span<const Spelling<SimulationConfig::Jitter>> spellings(SimulationConfig::Jitter /*tag*/);
std::span<const Spelling<drivers::TimestampSource>> spellings(drivers::TimestampSource /*tag*/);
std::span<const Spelling<TestConfig::GpuFault>> spellings(TestConfig::GpuFault /*tag*/);
std::span<const Spelling<vision::TipEstimatorParams::Kind>> spellings(vision::TipEstimatorParams::Kind /*tag*/);
std::span<const Spelling<vision::ViewMotionParams::Model>> spellings(vision::ViewMotionParams::Model /*tag*/);

/// The spelling a value is printed with.
template <class E>
std::string_view spelling_of(E value) {
  for (const Spelling<E>& s : spellings(E{}))
    if (s.value == value && !s.deprecated) return s.text;
  return "?";
}

/// The entry for `text` (deprecated ones included), or nothing.
template <class E>
std::optional<Spelling<E>> spelling_to(std::string_view text) {
  for (const Spelling<E>& s : spellings(E{}))
    if (s.text == text) return s;
  return std::nullopt;
}

/// The spellings offered, quoted: "\"auto\", \"kms\" or \"headless\"".
template <class E>
std::string offered_spellings() {
  std::string out;
  const auto all = spellings(E{});
  std::size_t left = 0;
  for (const Spelling<E>& s : all) left += s.deprecated ? 0 : 1;
  for (const Spelling<E>& s : all) {
    if (s.deprecated) continue;
    out.append("\"").append(s.text).append("\"");
    --left;
    out.append(left > 1 ? ", " : left == 1 ? " or " : "");
  }
  return out;
}

}  // namespace lippmann::daemon

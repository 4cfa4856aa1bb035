#pragma once
// The optional libraries this build was configured with: each a CMake option,
// ON by default (docs/architecture.md, "Optional features"). Off, the code
// that uses the library is left out and a stand-in (drivers/gpio_absent.cpp and its kind) implements
// the same header, saying so in the words of none_built().
//
// Only the sources CMake names (LIPPMANN_FEATURE_DEFINITIONS: the stand-ins,
// the daemon's build report, `lippmann devices`, the tests that check them)
// get the options as LIPPMANN_WITH_*=0/1, so that the rest of the tree
// compiles alike with and without them.

#include <array>
#include <string>

#if !defined(LIPPMANN_WITH_LIBCAMERA) || !defined(LIPPMANN_WITH_GPU) || !defined(LIPPMANN_WITH_GPIOD)
#error "LIPPMANN_WITH_LIBCAMERA, _GPU, _GPIOD (1 or 0) come from CMake's LIPPMANN_FEATURE_DEFINITIONS"
#endif

namespace lippmann::common {

struct BuildFeature {
  const char* key;     ///< its name in status and --version: "libcamera", "gpu", "gpiod"
  const char* what;    ///< what a message calls it: "libcamera", "the GPU", "libgpiod"
  const char* option;  ///< the CMake option: "LIPPMANN_WITH_LIBCAMERA"
  bool built;
};

inline constexpr BuildFeature kLibcamera{"libcamera", "libcamera", "LIPPMANN_WITH_LIBCAMERA",
                                         LIPPMANN_WITH_LIBCAMERA != 0};
/// EGL + GLES 3 (render/gpu/) and GBM (the panel's scanout).
inline constexpr BuildFeature kGpu{"gpu", "the GPU", "LIPPMANN_WITH_GPU", LIPPMANN_WITH_GPU != 0};
inline constexpr BuildFeature kGpiod{"gpiod", "libgpiod", "LIPPMANN_WITH_GPIOD", LIPPMANN_WITH_GPIOD != 0};
inline constexpr std::array<BuildFeature, 3> kBuildFeatures{kLibcamera, kGpu, kGpiod};

/// "this build has none (LIPPMANN_WITH_GPU=OFF)": what a stand-in says after
/// the name of what it stands in for.
inline std::string none_built(const BuildFeature& f) {
  return std::string("this build has none (") + f.option + "=OFF)";
}
/// "the GPU: this build has none (LIPPMANN_WITH_GPU=OFF)".
inline std::string none_built_message(const BuildFeature& f) {
  return std::string(f.what) + ": " + none_built(f);
}

}  // namespace lippmann::common

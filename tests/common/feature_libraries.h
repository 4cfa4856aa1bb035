#pragma once
// The shared libraries each optional feature links (common/build_features.h),
// as `ldd` names them: what a build with the feature must show in lippmann-hw
// and a build without it must show nowhere.

#include <string_view>
#include <vector>

#include "common/build_features.h"

namespace lippmann::test {

inline std::vector<const char*> libraries_of(const common::BuildFeature& f) {
  const std::string_view key = f.key;
  if (key == common::kLibcamera.key) return {"libcamera"};
  if (key == common::kGpu.key) return {"libgbm", "libEGL", "libGLESv2"};
  if (key == common::kGpiod.key) return {"libgpiod"};
  return {};
}

}  // namespace lippmann::test

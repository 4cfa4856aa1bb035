// Run with __EGL_VENDOR_LIBRARY_FILENAMES pointing at no vendor file (see
// tests/gpu/CMakeLists.txt): libglvnd's libEGL then has no implementation
// behind it, as on a machine without libegl-mesa0. The context layer must say
// so instead of crashing or returning a dead context.

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "render/gpu/egl_context.h"

namespace lippmann::render::gpu {
namespace {

TEST(EglMissing, NoVendorLibraryIsAClearError) {
  ASSERT_NE(std::getenv("__EGL_VENDOR_LIBRARY_FILENAMES"), nullptr)
      << "this test runs with no EGL vendor library configured (see tests/gpu/CMakeLists.txt)";
  try {
    EglContext::headless();
    FAIL() << "a context appeared with no EGL vendor library";
  } catch (const GpuError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no EGL implementation"), std::string::npos) << m;
    EXPECT_NE(m.find("libegl-mesa0"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace lippmann::render::gpu

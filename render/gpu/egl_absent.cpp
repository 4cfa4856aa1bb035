// The EGL context in a build without the GPU (LIPPMANN_WITH_GPU=OFF,
// docs/architecture.md "Optional features"): egl_context.h, where every way
// to make a context fails as a machine without EGL does and names the option.
// No context can exist, so its other members are never reached; they are
// defined so that the header's every caller links.

#include "common/build_features.h"
#include "render/gpu/egl_context.h"

namespace lippmann::render::gpu {

namespace {

[[noreturn]] void no_gpu() {
  throw GpuError(common::none_built_message(common::kGpu));
}

}  // namespace

struct EglContext::Impl {};

EglContext::EglContext(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EglContext::~EglContext() = default;

std::unique_ptr<EglContext> EglContext::headless(const ContextOptions& /*opts*/) {
  no_gpu();
}

std::unique_ptr<EglContext> EglContext::on_platform(EglPlatform /*p*/, const ContextOptions& /*opts*/) {
  no_gpu();
}

std::unique_ptr<EglContext> EglContext::on_gbm(int /*drm_fd*/, const ContextOptions& /*opts*/) {
  no_gpu();
}

// NOLINTBEGIN(readability-convert-member-functions-to-static): the header's members, without a context to use

void EglContext::make_current() {
  no_gpu();
}

void* EglContext::gbm_device() const {
  return nullptr;
}

std::shared_ptr<void> EglContext::shared_gbm_device() const {
  return nullptr;
}

void EglContext::attach_window_surface(void* /*gbm_surface*/) {
  no_gpu();
}

void EglContext::detach_window_surface() {}

bool EglContext::has_window_surface() const {
  return false;
}

void EglContext::swap_buffers() {
  no_gpu();
}

// NOLINTEND(readability-convert-member-functions-to-static)

void check_gl(const char* /*what*/) {}

}  // namespace lippmann::render::gpu

// The scanout path on a real kernel: the GPU renderer draws the elemental
// image frame straight into the panel's buffers (drivers::GbmScanout + an EGL
// window surface on GBM, Mesa's kms_swrast on vkms), run by
// tests/vm/guest-suite.sh inside the VM. What the CRTC scans out is read back
// through vkms's writeback connector and compared with the CPU reference,
// on the atomic and on the legacy modesetting path. Skips loudly outside the VM.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "drivers/device_error.h"
#include "drivers/gbm_scanout.h"
#include "formats/scene_file.h"
#include "render/cpu_renderer.h"
#include "render/gpu/egl_context.h"
#include "render/gpu/gpu_renderer.h"
#include "synth/scene_art.h"
#include "tests/gpu/gpu_compare.h"
#include "tests/vm/vkms_writeback.h"

namespace lippmann::drivers {
namespace {

using render::gpu::EglContext;
using render::gpu::GpuRenderer;
using vmtest::figure;
using vmtest::settle;
using vmtest::Writeback;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The scanout, its EGL context on the same fd and the window surface, in the
/// order that tears them down right (the context, with the window surface and
/// its buffer objects, before the scanout).
struct Panel {
  GbmScanout scanout;
  std::unique_ptr<EglContext> ctx;
  Panel(const std::string& card, Modeset m) : scanout({{card, "", 0, 0}, m}) {
    ctx = EglContext::on_gbm(scanout.drm_fd());
    scanout.create_surface(ctx->shared_gbm_device());
    ctx->attach_window_surface(scanout.surface());
  }
};

/// The default scene (boat over beach) on a panel of the mode's size.
formats::LoadedScene scene_for(const GbmScanout& s) {
  render::Scene scene = synth::default_scene();
  scene.display.panel_w_px = s.width();
  scene.display.panel_h_px = s.height();
  return formats::finish_scene(std::move(scene), "default");
}

/// What the writeback connector captured (XRGB8888), as an RGBA frame.
render::ImageRGBA8 captured(const Writeback& wb, int w, int h) {
  render::ImageRGBA8 im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* s = wb.pixels() + std::size_t(y) * wb.pitch() + std::size_t(x) * 4;
      std::uint8_t* d = im.at(x, y);
      d[0] = s[2];
      d[1] = s[1];
      d[2] = s[0];
      d[3] = 255;
    }
  return im;
}

/// Draws the renderer's current state into the window surface, swaps and flips.
double draw_and_flip(Panel& p, GpuRenderer& gpu) {
  const auto t0 = Clock::now();
  gpu.draw(0);
  p.ctx->swap_buffers();
  const double draw_ms = ms_since(t0);
  p.scanout.flip_front_buffer();
  return draw_ms;
}

/// The scanned-out frame against the CPU's: PSNR >= 40 dB, at most one level
/// apart except where float and double disagree on a layer edge (the GPU
/// renderer's documented bound, docs/gpu.md; none there in practice).
void expect_scanout_matches(Writeback& wb, const GbmScanout& s, const render::CpuRenderer& cpu,
                            const std::string& what) {
  const auto err = wb.capture();
  ASSERT_FALSE(err) << *err;
  const render::ImageRGBA8 shown = captured(wb, s.width(), s.height());
  const test::Agreement a = test::compare(cpu, shown);
  std::printf("[scanout] %s (%s): %s\n", what.c_str(), s.atomic() ? "atomic" : "legacy", test::describe(a).c_str());
  EXPECT_GE(a.psnr_db, test::kMinPsnrDb) << what << ": " << test::describe(a);
  EXPECT_LE(a.max_diff_inner, 1) << what << ": " << test::describe(a);
  EXPECT_EQ(a.over, a.over_edge) << what << ": " << test::describe(a);
}

void scanout_path(const std::string& card, Modeset modeset) {
  Panel p(card, modeset);
  std::printf("scanout: %s; GL: %s\n", p.scanout.describe().c_str(), p.ctx->info().gl_renderer.c_str());
  const std::string path = modeset == Modeset::Legacy ? "legacy" : "atomic";
  EXPECT_EQ(p.scanout.atomic(), modeset != Modeset::Legacy);
  EXPECT_NE(p.scanout.describe().find(path), std::string::npos) << p.scanout.describe();
  EXPECT_EQ(p.scanout.connector_name(), "Virtual-1");
  const formats::LoadedScene s = scene_for(p.scanout);
  const int boat = render::interactive_layer(s.scene);
  ASSERT_GE(boat, 0);
  render::CpuRenderer cpu(s.scene, s.effects);
  GpuRenderer gpu(*p.ctx, s.scene, s.effects);
  Writeback wb(p.scanout);
  if (!wb.error().empty()) GTEST_SKIP() << "needs vkms's writeback connector: " << wb.error();

  // The default scene.
  ASSERT_TRUE(p.scanout.ready_for_frame());
  const double first_draw_ms = draw_and_flip(p, gpu);
  ASSERT_TRUE(settle(p.scanout)) << "the first frame did not reach the screen";
  EXPECT_EQ(p.scanout.flips_completed(), 1u);
  EXPECT_GT(p.scanout.last_flip_ns(), 0);
  cpu.render();
  expect_scanout_matches(wb, p.scanout, cpu, "default scene");
  // The boat moved (uniforms only).
  ASSERT_TRUE(gpu.move_layer(boat, 5, -3, 18).ok);
  ASSERT_TRUE(cpu.move_layer(boat, 5, -3, 18).ok);
  ASSERT_TRUE(p.scanout.ready_for_frame());
  draw_and_flip(p, gpu);
  ASSERT_TRUE(settle(p.scanout));
  cpu.render();
  expect_scanout_matches(wb, p.scanout, cpu, "boat moved");

  // The mailbox: while the flip is pending no frame is drawn; the moves made
  // meanwhile are drawn once, as the newest state, when it completes.
  ASSERT_TRUE(gpu.move_layer(boat, -20.5, 7.25, 21).ok);
  draw_and_flip(p, gpu);
  EXPECT_TRUE(p.scanout.flip_pending());
  EXPECT_FALSE(p.scanout.ready_for_frame());
  EXPECT_THROW(p.scanout.flip_front_buffer(), std::logic_error);
  ASSERT_TRUE(gpu.move_layer(boat, 0, 0, -20).ok);  // behind the beach
  ASSERT_TRUE(gpu.move_layer(boat, 12, 12, 0).ok);  // the newest
  EXPECT_FALSE(p.scanout.ready_for_frame());
  const std::uint64_t before = p.scanout.flips_completed();
  ASSERT_TRUE(settle(p.scanout));
  EXPECT_EQ(p.scanout.flips_completed(), before + 1);
  ASSERT_TRUE(p.scanout.ready_for_frame());
  draw_and_flip(p, gpu);
  ASSERT_TRUE(settle(p.scanout));
  ASSERT_TRUE(cpu.move_layer(boat, 12, 12, 0).ok);
  cpu.render();
  expect_scanout_matches(wb, p.scanout, cpu, "newest state after the mailbox");

  // Frames as fast as they come: draw whenever ready, the boat moving.
  const int frames = 12;
  std::vector<std::int64_t> flips;
  double draw_total_ms = 0;
  const auto t0 = Clock::now();
  for (int k = 0; k < frames; ++k) {
    ASSERT_TRUE(gpu.move_layer(boat, -10.0 + k, 2.0, 10.0).ok);
    draw_total_ms += draw_and_flip(p, gpu);
    ASSERT_TRUE(settle(p.scanout));
    flips.push_back(p.scanout.last_flip_ns());
  }
  const double elapsed_ms = ms_since(t0);
  for (std::size_t k = 1; k < flips.size(); ++k) EXPECT_GT(flips[k], flips[k - 1]) << "flip timestamps must increase";
  EXPECT_LE(p.scanout.framebuffers_created(), 4) << "one framebuffer per buffer object, made once";
  std::printf("framebuffers created: %d for %llu frames\n", p.scanout.framebuffers_created(),
              static_cast<unsigned long long>(p.scanout.flips_completed()));
  const std::string prefix = "vkms_gbm_" + path + "_";
  figure(prefix + "first_draw_ms", first_draw_ms, "ms");
  figure(prefix + "draw_ms", draw_total_ms / frames, "ms");
  figure(prefix + "flip_to_flip_ms", double(flips.back() - flips.front()) / 1e6 / double(frames - 1), "ms");
  figure(prefix + "frames_per_s", frames / (elapsed_ms / 1000.0), "frames/s");
}

TEST(VkmsGbm, AtomicScanoutShowsTheGpuFrame) {
  NEED_VKMS(card);
  scanout_path(card, Modeset::Atomic);
}

TEST(VkmsGbm, LegacyScanoutShowsTheGpuFrame) {
  NEED_VKMS(card);
  scanout_path(card, Modeset::Legacy);
}

TEST(VkmsGbm, AutomaticPicksAtomicOnVkms) {
  NEED_VKMS(card);
  GbmScanout s({{card, "", 0, 0}, Modeset::Automatic});
  EXPECT_TRUE(s.atomic()) << s.describe();
  EXPECT_FALSE(s.ready_for_frame()) << "no surface yet";
  EXPECT_THROW(s.flip_front_buffer(), std::logic_error);
}

TEST(VkmsGbm, AMissingConnectorIsAClearError) {
  NEED_VKMS(card);
  try {
    GbmScanout s({{card, "HDMI-A-9", 0, 0}, Modeset::Automatic});
    ADD_FAILURE() << "no error for a missing connector";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find(card), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("HDMI-A-9"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_modeset("fast"), std::invalid_argument);
  EXPECT_EQ(parse_modeset("legacy"), Modeset::Legacy);
}

}  // namespace
}  // namespace lippmann::drivers

// The presenter's GPU fallback in-process (issue 24): a GPU that fails while
// drawing leaves the CPU drawing the scene as it was moved. Its own program:
// it draws with Mesa, whose allocations LeakSanitizer reports at exit
// (tests/daemon/CMakeLists.txt).

#include <gtest/gtest.h>

#include "render/cpu_renderer.h"
#include "service/daemon/config.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/presenter.h"
#include "service/daemon/test_hooks.h"
#include "tests/daemon/headless_presenter.h"

namespace lippmann::daemon {
namespace {

TEST(Presenter, AGpuLostWhileDrawingLeavesTheCpuDrawingTheLayerWhereItWasMoved) {
  if (!test_hooks_built()) GTEST_SKIP() << "needs a build with the test hooks (LIPPMANN_TEST_HOOKS=ON)";
  EventLoop loop;
  TestHooks hooks;
  TestConfig t;
  t.hooks = true;
  t.gpu_fail = TestConfig::GpuFault::draw;
  hooks.configure(t);
  Presenter p(loop, nullptr, hooks, {});
  test::configure_headless(p, RenderConfig::Backend::gpu);
  if (p.report()["backend"] != "gpu")
    GTEST_SKIP() << "needs a headless EGL context with GLES 3 (Mesa's surfaceless or device platform): "
                 << p.report()["reason"];
  const render::Scene s = test::one_layer_scene();
  auto cpu = std::make_unique<render::CpuRenderer>(s, render::Effects{});
  cpu->render();
  p.show(std::move(cpu), s, render::Effects{});
  ASSERT_STREQ(p.scene_backend(), "gpu");
  ASSERT_TRUE(p.move_layer(0, 10, -5, 12).ok);
  for (int i = 0; i < 12; ++i) ASSERT_EQ(p.present_scene(0), Presenter::Result::presented) << i;
  EXPECT_STREQ(p.scene_backend(), "cpu");
  EXPECT_EQ(p.report()["backend"], "cpu");
  EXPECT_NE(p.report()["reason"].get<std::string>().find("the GPU failed"), std::string::npos) << p.report();

  render::Scene moved = s;
  moved.layers[0].center_x_mm = 10;
  moved.layers[0].center_y_mm = -5;
  moved.layers[0].depth_mm = 12;
  render::CpuRenderer reference(moved, render::Effects{});
  reference.render();
  EXPECT_EQ(p.output().sink().shown().pixels, reference.frame().pixels) << "the CPU did not take the moved layer";
}

}  // namespace
}  // namespace lippmann::daemon

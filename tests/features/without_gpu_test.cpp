// A build without the GPU (LIPPMANN_WITH_GPU=OFF): no EGL context can be
// made and the error says why, `lippmann render --gpu` fails with that
// reason, a panel the GPU would draw into is fed through dumb buffers, and a
// daemon asked for the GPU draws on the CPU with the reason in
// status.render, as on a machine without a usable GPU.

#include <gtest/gtest.h>

#include <csignal>
#include <string>

#include "render/gpu/egl_context.h"
#include "service/daemon/event_loop.h"
#include "service/daemon/output.h"
#include "tests/common/run_command.h"
#include "tests/daemon/daemon_process.h"

namespace lippmann::test {
namespace {

using nlohmann::json;

const std::string kNone = "this build has none (LIPPMANN_WITH_GPU=OFF)";

TEST(WithoutGpu, NoEglContextCanBeMadeAndTheErrorSaysWhy) {
  using render::gpu::EglContext;
  for (const auto& make : {+[] { return EglContext::headless(); }, +[] { return EglContext::on_gbm(-1); }}) {
    try {
      make();
      FAIL() << "an EGL context in a build without the GPU";
    } catch (const render::gpu::GpuError& e) {
      EXPECT_EQ(e.what(), "the GPU: " + kNone);
    }
  }
}

TEST(WithoutGpu, RenderGpuFailsWithTheReason) {
  const CommandResult r = run_command(std::string(LIPPMANN_BIN) + " render --gpu --bench 1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.err.find("--gpu: the GPU: " + kNone + "; without --gpu the CPU renders"), std::string::npos) << r.err;
}

TEST(WithoutGpu, APanelForTheGpuIsOpenedThroughDumbBuffers) {
  daemon::EventLoop loop;
  daemon::Output output(loop, {});
  daemon::OutputConfig kms;
  kms.kind = daemon::OutputConfig::Kind::kms;
  kms.device = "/dev/dri/lippmann-no-such-card";
  output.open(kms, true, 0.5, 10);
  EXPECT_EQ(output.gpu_note(), "no GBM scanout on the panel: the GPU: " + kNone);
  EXPECT_EQ(output.gpu_target(), nullptr);
  // The dumb buffers were tried next: they found no such card.
  EXPECT_TRUE(output.failed());
  EXPECT_NE(output.error().find("/dev/dri/lippmann-no-such-card"), std::string::npos) << output.error();
}

TEST(WithoutGpu, ADaemonAskedForTheGpuDrawsOnTheCpuWithTheReason) {
  for (const std::string backend : {"gpu", "auto"}) {
    SCOPED_TRACE("render.backend = " + backend);
    daemon::test::DaemonProcess d("without_gpu_" + backend);
    d.write_config(d.config_text("[render]\nbackend = \"" + backend + "\"\n"));
    d.start({"--simulate"});
    const json s = d.wait_for([](const json& j) { return j["frames"].get<int>() >= 3; }, 30);
    ASSERT_FALSE(s.is_null()) << d.log();
    EXPECT_EQ(s["render"]["backend"], "cpu");
    EXPECT_EQ(s["render"]["requested"], backend);
    const std::string reason = ("render.backend = " + backend).append(", but the GPU cannot be used: ").append(kNone);
    EXPECT_EQ(s["render"]["reason"], reason);
    EXPECT_TRUE(s["degraded"].is_null()) << s["degraded"];  // nothing is missing: the CPU draws
    EXPECT_NE(d.log().find("renderer: cpu (" + reason + ")"), std::string::npos) << d.log();
    d.signal(SIGTERM);
    EXPECT_EQ(d.wait(20), 0) << d.log();
  }
}

}  // namespace
}  // namespace lippmann::test

#pragma once
// The panel: presented frames go to a DRM/KMS output (drivers/kms_output.h),
// page flips complete through the daemon's event loop, and a copy of the last
// frame is kept for screenshots.

#include <memory>

#include "drivers/kms_output.h"
#include "service/daemon/frame_sink.h"

namespace lippmann::daemon {

class KmsSink final : public FrameSink {
 public:
  explicit KmsSink(const drivers::KmsOutputConfig& config) : out_(config) {}

  std::string describe() const override { return out_.describe(); }
  void present(const render::ImageRGBA8& frame, std::uint64_t) override {
    out_.present({frame.pixels.data(), frame.width, frame.height, std::size_t(frame.width) * 4});
    shown_ = frame;
  }
  const render::ImageRGBA8& shown() const override { return shown_; }
  int poll_fd() const override { return out_.poll_fd(); }
  void handle_events() override { out_.handle_events(); }
  const drivers::KmsOutput& output() const { return out_; }

 private:
  drivers::KmsOutput out_;
  render::ImageRGBA8 shown_;
};

}  // namespace lippmann::daemon

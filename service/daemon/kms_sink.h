#pragma once
// The panel: presented frames go to a DRM/KMS output (drivers/kms_output.h),
// page flips complete through the daemon's event loop; a screenshot reads the
// buffer on screen back (only when asked: nothing is copied per frame).

#include <memory>

#include "drivers/kms_output.h"
#include "service/daemon/frame_sink.h"

namespace lippmann::daemon {

class KmsSink final : public FrameSink {
 public:
  explicit KmsSink(const drivers::KmsOutputConfig& config) : KmsSink(std::make_unique<drivers::KmsOutput>(config)) {}

  std::string describe() const override { return out_->describe(); }
  void present(const render::ImageRGBA8& frame, const FrameTag& tag) override {
    out_->present({frame.pixels.data(), frame.width, frame.height, std::size_t(frame.width) * 4}, tag.capture_ns);
  }
  /// The buffer on screen, read back as RGBA.
  const render::ImageRGBA8& shown() const override {
    shown_ = xrgb_to_rgba(out_->front_pixels(), out_->pitch(), out_->width(), out_->height());
    return shown_;
  }
  int poll_fd() const override { return out_->poll_fd(); }
  std::vector<Scanout> handle_events() override {
    out_->handle_events();
    std::vector<Scanout> done;
    for (const drivers::KmsOutput::Flip& f : out_->take_flips()) done.push_back({f.tag, f.flip_ns});
    return done;
  }

 private:
  explicit KmsSink(std::unique_ptr<drivers::KmsOutput> out)
      : FrameSink({out->width(), out->height()}), out_(std::move(out)) {}

  std::unique_ptr<drivers::KmsOutput> out_;
  mutable render::ImageRGBA8 shown_;  // the last screenshot
};

}  // namespace lippmann::daemon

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
  explicit KmsSink(const drivers::KmsOutputConfig& config) : out_(config) {}

  std::string describe() const override { return out_.describe(); }
  void present(const render::ImageRGBA8& frame, std::uint64_t /*frame_index*/) override {
    out_.present({frame.pixels.data(), frame.width, frame.height, std::size_t(frame.width) * 4}, capture_ns_);
  }
  void note_capture(std::int64_t capture_ns) override { capture_ns_ = capture_ns; }
  std::vector<Scanout> take_scanouts() override {
    std::vector<Scanout> out;
    for (const drivers::KmsOutput::Flip& f : out_.take_flips()) out.push_back({f.tag, f.flip_ns});
    return out;
  }
  /// The buffer on screen, XRGB8888 read back as RGBA.
  const render::ImageRGBA8& shown() const override {
    shown_ = render::ImageRGBA8(out_.width(), out_.height());
    for (int y = 0; y < out_.height(); ++y) {
      const std::uint8_t* src = out_.front_pixels() + std::size_t(y) * out_.pitch();
      std::uint8_t* dst = shown_.row(y);
      for (int x = 0; x < out_.width(); ++x) {
        const std::uint8_t* s = src + std::size_t(x) * 4;
        std::uint8_t* d = dst + std::size_t(x) * 4;
        d[0] = s[2];
        d[1] = s[1];
        d[2] = s[0];
        d[3] = 255;
      }
    }
    return shown_;
  }
  int poll_fd() const override { return out_.poll_fd(); }
  void handle_events() override { out_.handle_events(); }
  std::optional<std::pair<int, int>> mode_px() const override { return std::pair{out_.width(), out_.height()}; }

 private:
  drivers::KmsOutput out_;
  mutable render::ImageRGBA8 shown_;  // the last screenshot
  std::int64_t capture_ns_ = 0;       // of the frame presented next
};

}  // namespace lippmann::daemon

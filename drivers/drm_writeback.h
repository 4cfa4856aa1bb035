#pragma once
// A DRM writeback connector: what the CRTC really composes, captured into a
// buffer of ours (docs/drivers.md, "Writeback"). It is how a screenshot of a
// panel that the GPU draws into is taken without reading the GPU's buffers,
// and how the VM tests compare what vkms scans out with the CPU renderer.
//
// Needs an atomic driver with writeback connectors (vkms with
// enable_writeback=1; some display controllers). vkms's encoders cannot be
// cloned (the kernel's clone check refuses the panel's connector and the
// writeback one on one CRTC), so a capture moves the CRTC to the writeback
// connector for one frame and back: the panel misses that frame. The fd must
// be the output's own (the DRM master).

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace lippmann::drivers {

class DrmWriteback {
 public:
  /// Any output with poll_fd(), crtc_id(), connector_id(), width(), height()
  /// (drivers::KmsOutput, drivers::GbmScanout).
  template <class Output>
  explicit DrmWriteback(const Output& out)
      : DrmWriteback(out.poll_fd(), out.crtc_id(), out.connector_id(), out.width(), out.height()) {}
  /// `fd`: the output's own DRM fd; the output drives `crtc` through
  /// `connector` in a w x h mode. Never throws: error() says why it cannot work.
  DrmWriteback(int fd, std::uint32_t crtc, std::uint32_t connector, int w, int h);
  ~DrmWriteback();
  DrmWriteback(const DrmWriteback&) = delete;
  DrmWriteback& operator=(const DrmWriteback&) = delete;

  /// Empty when captures can be made.
  const std::string& error() const { return error_; }

  /// One composed frame into pixels() (XRGB8888, pitch() bytes a row), or
  /// why not (a refused commit: the errno text; no fence within 5 s).
  std::optional<std::string> capture();
  const std::uint8_t* pixels() const { return map_; }
  std::uint32_t pitch() const { return pitch_; }
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  int fd_;
  std::uint32_t crtc_, conn_ = 0, out_conn_ = 0, out_crtc_prop_ = 0;
  int w_, h_;
  std::map<std::string, std::uint32_t> prop_;
  std::uint32_t handle_ = 0, pitch_ = 0, fb_ = 0;
  std::uint64_t size_ = 0;
  const std::uint8_t* map_ = nullptr;
  std::string error_;
};

}  // namespace lippmann::drivers

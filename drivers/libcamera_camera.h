#pragma once
// A camera through libcamera (0.0.3, Debian bookworm): CSI sensors on the
// board, vimc in the VM tests. Completed requests are handed from libcamera's
// thread to the caller's event loop through an eventfd; the frame is copied
// and the request requeued on the caller's thread, never on libcamera's.
// libcamera's objects are named here but owned through types defined in the
// source (LibcameraManager::Impl, LibcameraCamera::Buffers), so that this
// header needs none of libcamera's definitions: a build without it
// (LIPPMANN_WITH_LIBCAMERA=OFF) compiles libcamera_absent.cpp against it.

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/unique_fd.h"
#include "drivers/camera_source.h"

namespace libcamera {
class Camera;  // NOLINT(cppcoreguidelines-virtual-class-destructor): libcamera's own class, reported here
class CameraManager;
class Request;
class Stream;
}  // namespace libcamera

namespace lippmann::drivers {

/// libcamera allows one CameraManager a process: the caller owns this and
/// hands it to every LibcameraCamera, which must not outlive it.
class LibcameraManager {
 public:
  /// Starts libcamera's camera manager. Throws DeviceError when it cannot.
  LibcameraManager();
  ~LibcameraManager();
  LibcameraManager(const LibcameraManager&) = delete;
  LibcameraManager& operator=(const LibcameraManager&) = delete;

  std::vector<std::string> camera_ids() const;
  libcamera::CameraManager& manager();

 private:
  struct Impl;  // the started libcamera::CameraManager
  std::unique_ptr<Impl> impl_;
};

struct LibcameraConfig {
  /// The camera's libcamera id, or a part of it ("Sensor B"); empty: the first.
  std::string camera;
  int width = 640;  ///< 0 with height 0: the camera's default size
  int height = 480;
  int buffer_count = 4;
};

class LibcameraCamera final : public CameraSource {
 public:
  /// Acquires, configures (YUYV preferred, else 24-bit BGR) and starts the
  /// camera. Throws DeviceError naming the camera and the format on failure.
  LibcameraCamera(LibcameraManager& manager, const LibcameraConfig& config);
  ~LibcameraCamera() override;
  LibcameraCamera(const LibcameraCamera&) = delete;
  LibcameraCamera& operator=(const LibcameraCamera&) = delete;

  const std::string& name() const override { return id_; }
  int poll_fd() const override { return event_.get(); }
  CaptureEvent next() override;

  int width() const { return width_; }
  int height() const { return height_; }
  common::PixelFormat format() const { return format_; }
  const std::string& timestamp_note() const override { return timestamp_note_; }
  /// AeEnable, ExposureTime, AnalogueGain, AwbEnable, ColourGains where the
  /// camera's ControlInfoMap has them (libcamera 0.0.3 has no flicker
  /// control to set). Values are the last completed request's metadata;
  /// a set goes with the next request queued.
  CameraControls* controls() override;

 private:
  struct Buffers;  // the frame buffer allocator, one request and one mapping per buffer
  void open(LibcameraManager& manager, const LibcameraConfig& config);
  void teardown();
  void on_request_completed(libcamera::Request* request);  // libcamera's thread
  void on_disconnected();                                  // libcamera's thread
  void notify();

  std::string id_;
  std::shared_ptr<libcamera::Camera> camera_;
  std::unique_ptr<Buffers> buffers_;
  class Controls;  // drivers::CameraControls over the camera's ControlInfoMap
  std::unique_ptr<Controls> controls_;
  libcamera::Stream* stream_ = nullptr;
  int width_ = 0, height_ = 0;
  unsigned stride_ = 0;
  common::PixelFormat format_ = common::PixelFormat::yuyv;
  bool acquired_ = false, started_ = false;
  std::string timestamp_note_;
  common::UniqueFd event_;

  std::mutex mutex_;  // guards completed_ and disconnected_ across the two threads
  std::deque<libcamera::Request*> completed_;
  bool disconnected_ = false;
};

}  // namespace lippmann::drivers

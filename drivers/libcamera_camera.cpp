#include "drivers/libcamera_camera.h"

#include <libcamera/libcamera.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "drivers/camera_clock.h"
#include "drivers/device_error.h"

namespace lippmann::drivers {

struct LibcameraManager::Impl {
  libcamera::CameraManager manager;
};

LibcameraManager::LibcameraManager() : impl_(std::make_unique<Impl>()) {
  const int r = impl_->manager.start();
  if (r != 0) throw DeviceError("libcamera", errno_message("cannot start the camera manager", -r));
}

LibcameraManager::~LibcameraManager() {
  impl_->manager.stop();
}

libcamera::CameraManager& LibcameraManager::manager() {
  return impl_->manager;
}

std::vector<std::string> LibcameraManager::camera_ids() const {
  std::vector<std::string> ids;
  for (const auto& c : impl_->manager.cameras()) ids.push_back(c->id());
  return ids;
}

struct LibcameraCamera::Buffers {
  struct Mapping {
    void* data = nullptr;
    std::size_t length = 0;
  };
  std::unique_ptr<libcamera::FrameBufferAllocator> allocator;
  std::vector<std::unique_ptr<libcamera::Request>> requests;
  std::vector<Mapping> mappings;  // one per request, same index
};

// The controls where the camera's ControlInfoMap has them. libcamera has no
// "get": the values are the completed requests' metadata (free, no device
// round trip), and a set is carried by the next request queued.
class LibcameraCamera::Controls final : public CameraControls {
 public:
  Controls(std::string id, const libcamera::ControlInfoMap& map) : id_(std::move(id)) {
    namespace lc = libcamera::controls;
    auto add = [&](Control c, const libcamera::ControlId& native) {
      const auto it = map.find(&native);
      if (it == map.end()) return;
      ControlInfo info;
      info.control = c;
      info.native = native.name();
      info.minimum = number(it->second.min());
      info.maximum = number(it->second.max());
      info.default_value = number(it->second.def());
      if (c == Control::auto_exposure || c == Control::auto_white_balance) {
        info.minimum = 0;
        info.maximum = 1;
        info.value = 1;  // libcamera's algorithms start in auto
      }
      info_.push_back(info);
    };
    add(Control::auto_exposure, lc::AeEnable);
    add(Control::exposure, lc::ExposureTime);
    add(Control::gain, lc::AnalogueGain);
    add(Control::auto_white_balance, lc::AwbEnable);
    add(Control::red_gain, lc::ColourGains);
    add(Control::blue_gain, lc::ColourGains);
    for (ControlInfo& i : info_)
      if (i.control == Control::blue_gain)
        i.native = "ColourGains[1]";
      else if (i.control == Control::red_gain)
        i.native = "ColourGains[0]";
  }

  const std::vector<ControlInfo>& available() const override { return info_; }

  Read get(Control c) override {
    ControlInfo* i = entry(c);
    if (!i) return {std::nullopt, id_ + ": has no " + std::string(to_string(c)) + " control"};
    if (!i->value) return {std::nullopt, id_ + ": " + i->native + " not reported in a request's metadata yet"};
    return {i->value, {}};
  }

  std::string set(Control c, double v) override {
    namespace lc = libcamera::controls;
    ControlInfo* i = entry(c);
    if (!i) return id_ + ": has no " + std::string(to_string(c)) + " control";
    if (!std::isfinite(v) || (i->maximum > i->minimum && (v < i->minimum || v > i->maximum)))
      return id_ + ": " + i->native + ": " + std::to_string(v) + " out of range " + std::to_string(i->minimum) + ".." +
             std::to_string(i->maximum);
    switch (c) {
      case Control::auto_exposure:
        pending_.set(lc::AeEnable.id(), libcamera::ControlValue(v != 0));
        break;
      case Control::auto_white_balance:
        pending_.set(lc::AwbEnable.id(), libcamera::ControlValue(v != 0));
        break;
      case Control::exposure:
        pending_.set(lc::ExposureTime.id(), libcamera::ControlValue(static_cast<std::int32_t>(std::lround(v))));
        break;
      case Control::gain:
        pending_.set(lc::AnalogueGain.id(), libcamera::ControlValue(static_cast<float>(v)));
        break;
      case Control::red_gain:
      case Control::blue_gain: {
        gains_[c == Control::red_gain ? 0 : 1] = static_cast<float>(v);
        pending_.set(lc::ColourGains.id(), libcamera::ControlValue(libcamera::Span<const float, 2>(gains_)));
        break;
      }
      default:
        return id_ + ": cannot set " + std::string(to_string(c));
    }
    i->value = v;
    return {};
  }

  /// The completed request's metadata: the values the algorithms chose.
  void observe(const libcamera::ControlList& md) {
    namespace lc = libcamera::controls;
    if (auto e = md.get(lc::ExposureTime)) remember(Control::exposure, double(*e));
    if (auto g = md.get(lc::AnalogueGain)) remember(Control::gain, double(*g));
    if (auto g = md.get(lc::ColourGains)) {
      gains_ = {(*g)[0], (*g)[1]};
      remember(Control::red_gain, double((*g)[0]));
      remember(Control::blue_gain, double((*g)[1]));
    }
  }

  /// What was set since the last request: moved into `request`'s controls.
  void apply(libcamera::Request& request) {
    if (pending_.empty()) return;
    for (const auto& [id, value] : pending_) request.controls().set(id, value);
    pending_.clear();
  }

 private:
  static double number(const libcamera::ControlValue& v) {
    if (v.isNone() || v.isArray()) return 0;
    switch (v.type()) {
      case libcamera::ControlTypeBool:
        return v.get<bool>() ? 1 : 0;
      case libcamera::ControlTypeInteger32:
        return v.get<std::int32_t>();
      case libcamera::ControlTypeInteger64:
        return double(v.get<std::int64_t>());
      case libcamera::ControlTypeFloat:
        return v.get<float>();
      default:
        return 0;
    }
  }
  ControlInfo* entry(Control c) {
    for (ControlInfo& i : info_)
      if (i.control == c) return &i;
    return nullptr;
  }
  void remember(Control c, double v) {
    if (ControlInfo* i = entry(c)) i->value = v;
  }

  std::string id_;
  std::vector<ControlInfo> info_;
  std::array<float, 2> gains_{1, 1};
  libcamera::ControlList pending_;
};

CameraControls* LibcameraCamera::controls() {
  return controls_.get();
}

namespace {

std::string size_label(const libcamera::StreamConfiguration& s) {
  return s.pixelFormat.toString() + " " + std::to_string(s.size.width) + "x" + std::to_string(s.size.height);
}

}  // namespace

LibcameraCamera::LibcameraCamera(LibcameraManager& manager, const LibcameraConfig& config)
    : buffers_(std::make_unique<Buffers>()) {
  try {
    open(manager, config);
  } catch (...) {
    teardown();  // a constructor that throws runs no destructor: release what was taken
    throw;
  }
}

void LibcameraCamera::open(LibcameraManager& manager, const LibcameraConfig& config) {
  auto cameras = manager.manager().cameras();
  std::string known;
  for (const auto& c : cameras) {
    known += (known.empty() ? "" : ", ") + c->id();
    if (!camera_ && (config.camera.empty() || c->id().find(config.camera) != std::string::npos)) camera_ = c;
  }
  const std::string want = config.camera.empty() ? "(first libcamera camera)" : config.camera;
  if (!camera_)
    throw DeviceError(want,
                      "no such libcamera camera (cameras: " + (known.empty() ? std::string("none") : known) + ")");
  id_ = camera_->id();
  if (camera_->acquire() != 0) throw DeviceError(id_, "busy: another process holds it");
  acquired_ = true;

  auto cfg = camera_->generateConfiguration({libcamera::StreamRole::VideoRecording});
  if (!cfg || cfg->size() != 1) throw DeviceError(id_, "cannot generate a video configuration");
  libcamera::StreamConfiguration& sc = cfg->at(0);
  // libcamera's RGB888 is DRM's: bytes B, G, R in memory, our Bgr24.
  const auto& offered = sc.formats().pixelformats();
  auto has = [&](const libcamera::PixelFormat& f) {
    return std::find(offered.begin(), offered.end(), f) != offered.end();
  };
  if (has(libcamera::formats::YUYV)) {
    sc.pixelFormat = libcamera::formats::YUYV;
    format_ = common::PixelFormat::yuyv;
  } else if (has(libcamera::formats::RGB888)) {
    sc.pixelFormat = libcamera::formats::RGB888;
    format_ = common::PixelFormat::bgr8;
  } else {
    std::string list;
    for (const auto& f : offered) list += (list.empty() ? "" : ", ") + f.toString();
    throw DeviceError(id_, "offers neither YUYV nor RGB888 (it offers: " + list + ")");
  }
  if (config.width > 0 && config.height > 0)
    sc.size = libcamera::Size(static_cast<unsigned>(config.width), static_cast<unsigned>(config.height));
  sc.bufferCount = static_cast<unsigned>(config.buffer_count);
  const std::string asked = size_label(sc);
  if (cfg->validate() == libcamera::CameraConfiguration::Invalid) throw DeviceError(id_, asked + " is invalid");
  if ((config.width > 0 && sc.size.width != static_cast<unsigned>(config.width)) ||
      (config.height > 0 && sc.size.height != static_cast<unsigned>(config.height)) ||
      sc.pixelFormat.toString() != asked.substr(0, asked.find(' ')))
    throw DeviceError(id_, "format " + asked + " not supported: the camera offers " + size_label(sc) + " instead");
  if (camera_->configure(cfg.get()) != 0) throw DeviceError(id_, "format " + asked + " refused by configure()");
  stream_ = sc.stream();
  width_ = static_cast<int>(sc.size.width);
  height_ = static_cast<int>(sc.size.height);
  stride_ = sc.stride;
  controls_ = std::make_unique<Controls>(id_, camera_->controls());

  event_.reset(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC | EFD_SEMAPHORE));
  if (!event_.valid()) throw DeviceError(id_, errno_message("eventfd", errno));

  Buffers& b = *buffers_;
  b.allocator = std::make_unique<libcamera::FrameBufferAllocator>(camera_);
  if (b.allocator->allocate(stream_) < 0) throw DeviceError(id_, "cannot allocate frame buffers");
  for (const auto& buffer : b.allocator->buffers(stream_)) {
    auto request = camera_->createRequest(b.requests.size());
    if (!request || request->addBuffer(stream_, buffer.get()) != 0) throw DeviceError(id_, "cannot create a request");
    // Map the buffer's first plane from its dmabuf once; frames are copied out.
    const auto& plane = buffer->planes()[0];
    const std::size_t length = plane.offset + plane.length;
    void* p = ::mmap(nullptr, length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (p == MAP_FAILED) throw DeviceError(id_, errno_message("cannot mmap a frame buffer", errno));
    b.mappings.push_back({p, length});
    b.requests.push_back(std::move(request));
  }
  camera_->requestCompleted.connect(this, &LibcameraCamera::on_request_completed);
  camera_->disconnected.connect(this, &LibcameraCamera::on_disconnected);
  if (camera_->start() != 0) throw DeviceError(id_, "format " + asked + ": cannot start");
  started_ = true;
  for (auto& r : b.requests)
    if (camera_->queueRequest(r.get()) != 0) throw DeviceError(id_, "cannot queue a request");
}

LibcameraCamera::~LibcameraCamera() {
  teardown();
}

void LibcameraCamera::teardown() {
  if (started_) camera_->stop();
  started_ = false;
  if (camera_) {
    camera_->requestCompleted.disconnect(this);
    camera_->disconnected.disconnect(this);
  }
  for (auto& m : buffers_->mappings) ::munmap(m.data, m.length);
  buffers_->mappings.clear();
  buffers_->requests.clear();
  buffers_->allocator.reset();
  if (acquired_) camera_->release();
  acquired_ = false;
  camera_.reset();
}

void LibcameraCamera::notify() {
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto n = ::write(event_.get(), &one, sizeof one);
}

void LibcameraCamera::on_request_completed(libcamera::Request* request) {
  if (request->status() == libcamera::Request::RequestCancelled) return;  // stop() in progress
  {
    std::lock_guard lock(mutex_);
    completed_.push_back(request);
  }
  notify();
}

void LibcameraCamera::on_disconnected() {
  {
    std::lock_guard lock(mutex_);
    disconnected_ = true;
  }
  notify();
}

CaptureEvent LibcameraCamera::next() {
  CaptureEvent event;
  std::uint64_t count = 0;
  if (::read(event_.get(), &count, sizeof count) != sizeof count) return event;  // EAGAIN: nothing
  libcamera::Request* request = nullptr;
  {
    std::lock_guard lock(mutex_);
    if (disconnected_) {
      event.kind = CaptureEvent::Kind::Lost;
      event.message = id_ + ": camera disconnected";
      notify();  // stays readable: the caller learns it on every call
      return event;
    }
    if (completed_.empty()) return event;
    request = completed_.front();
    completed_.pop_front();
  }
  libcamera::FrameBuffer* buffer = request->buffers().begin()->second;
  const libcamera::FrameMetadata& md = buffer->metadata();
  if (md.status == libcamera::FrameMetadata::FrameSuccess) {
    const Buffers::Mapping& m = buffers_->mappings[request->cookie()];
    const auto& plane = buffer->planes()[0];
    const std::size_t need = static_cast<std::size_t>(stride_) * static_cast<std::size_t>(height_);
    if (plane.length < need || plane.offset + need > m.length) {
      event.kind = CaptureEvent::Kind::Lost;
      event.message = id_ + ": buffer of " + std::to_string(plane.length) + " bytes, " + to_string(format_) + " " +
                      std::to_string(width_) + "x" + std::to_string(height_) + " needs " + std::to_string(need);
      return event;
    }
    Frame& f = event.frame;
    f.width = width_;
    f.height = height_;
    f.stride_bytes = static_cast<int>(stride_);
    f.format = format_;
    f.chroma = format_ == common::PixelFormat::yuyv ? common::ChromaFidelity::half_width : common::ChromaFidelity::full;
    const libcamera::ControlList& result = request->metadata();
    const MonotonicStamp stamp = decode_libcamera_stamp(result.get(libcamera::controls::SensorTimestamp),
                                                        static_cast<std::int64_t>(md.timestamp), sample_clocks());
    if (stamp.how != MonotonicStamp::How::as_reported && timestamp_note_.empty())
      timestamp_note_ =
          describe_conversion(stamp, id_ + ": " +
                                         (result.contains(libcamera::controls::SensorTimestamp.id())
                                              ? "SensorTimestamp stamps"
                                              : "buffer timestamps (no SensorTimestamp in the metadata)"));
    f.timestamp_ns = stamp.timestamp_ns;
    f.timestamp_source = stamp.source;
    // Where the pipeline reports them (an IPA with AE: the Raspberry Pi's;
    // vimc reports neither): both in microseconds.
    f.exposure_ns = std::int64_t{result.get(libcamera::controls::ExposureTime).value_or(0)} * 1000;
    if (controls_) controls_->observe(result);
    f.frame_period_ns = result.get(libcamera::controls::FrameDuration).value_or(0) * 1000;
    f.sequence = md.sequence;
    const auto* src = static_cast<const std::uint8_t*>(m.data) + plane.offset;
    f.data.assign(src, src + need);
    event.kind = CaptureEvent::Kind::Frame;
  }
  request->reuse(libcamera::Request::ReuseBuffers);
  if (controls_) controls_->apply(*request);
  if (camera_->queueRequest(request) != 0) {
    event.kind = CaptureEvent::Kind::Lost;
    event.message = id_ + ": cannot requeue a request (camera gone?)";
  }
  return event;
}

}  // namespace lippmann::drivers

// --- listing (device_inventory.h) -------------------------------------------

#include "drivers/device_inventory.h"

namespace lippmann::drivers {

std::vector<CameraInfo> list_libcamera_cameras() {
  std::vector<CameraInfo> out;
  try {
    LibcameraManager manager;
    for (const auto& cam : manager.manager().cameras()) {
      CameraInfo info;
      info.interface = "libcamera";
      info.id = cam->id();
      auto cfg = cam->generateConfiguration({libcamera::StreamRole::VideoRecording});
      if (!cfg || cfg->empty()) {
        info.error = "no video configuration";
      } else {
        const libcamera::StreamFormats& formats = cfg->at(0).formats();
        for (const auto& f : formats.pixelformats()) {
          CameraFormatInfo fi{f.toString(), {}};
          const libcamera::SizeRange range = formats.range(f);
          fi.sizes.push_back(range.min.toString() + "-" + range.max.toString());
          info.formats.push_back(std::move(fi));
        }
      }
      out.push_back(std::move(info));
    }
  } catch (const std::exception& e) {
    CameraInfo info;
    info.interface = "libcamera";
    info.error = e.what();
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace lippmann::drivers

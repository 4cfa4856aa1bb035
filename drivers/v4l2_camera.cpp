#include "drivers/v4l2_camera.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/clock.h"
#include "drivers/camera_clock.h"
#include "drivers/device_error.h"
#include "drivers/mjpeg_decoder.h"
#include "drivers/v4l2_query.h"

namespace lippmann::drivers {

using v4l2::xioctl;

std::string fourcc_to_string(std::uint32_t fourcc) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>((fourcc >> (8 * i)) & 0xff);
  return s;
}

std::string resolve_v4l2_device(const std::string& name) {
  if (name.empty()) throw DeviceError("(camera)", "no device named in the configuration");
  if (name.find('/') != std::string::npos) return name;
  const std::string candidates[] = {"/dev/v4l/by-id/" + name, "/dev/v4l/by-path/" + name, "/dev/" + name};
  struct stat st {};
  for (const auto& c : candidates) {
    if (::stat(c.c_str(), &st) == 0) return c;
  }
  throw DeviceError(name, "no such camera: looked for /dev/v4l/by-id/" + name + ", /dev/v4l/by-path/" + name +
                              " and /dev/" + name + " (is it plugged in? `lippmann devices` lists cameras)");
}

namespace {

std::uint32_t choice_fourcc(V4l2FormatChoice c) {
  switch (c) {
    case V4l2FormatChoice::Yuyv:
      return V4L2_PIX_FMT_YUYV;
    case V4l2FormatChoice::Mjpeg:
      return V4L2_PIX_FMT_MJPEG;
    case V4l2FormatChoice::Bgr24:
      return V4L2_PIX_FMT_BGR24;
    case V4l2FormatChoice::Auto:
      break;
  }
  return 0;
}

// A UVC control read is a USB control transfer on the loop's thread: the
// exposure is refreshed this often, never per frame.
constexpr std::int64_t kExposureReadPeriodNs = 1'000'000'000;

struct ControlName {
  std::uint32_t id;
  const char* name;
};
constexpr ControlName kControlNames[] = {
    {V4L2_CID_EXPOSURE_AUTO, "auto_exposure"},
    {V4L2_CID_EXPOSURE_ABSOLUTE, "exposure_time_absolute"},
    {V4L2_CID_AUTO_WHITE_BALANCE, "white_balance_automatic"},
    {V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white_balance_temperature"},
};

std::string control_name(std::uint32_t id) {
  for (const auto& c : kControlNames)
    if (c.id == id) return c.name;
  return "control 0x" + [id] {
    char buf[16];
    static_cast<void>(std::snprintf(buf, sizeof buf, "%08x", id));
    return std::string(buf);
  }();
}

}  // namespace

V4l2Camera::V4l2Camera(const V4l2Config& config) : config_(config) {
  path_ = resolve_v4l2_device(config.device);
  fd_.reset(::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
  if (!fd_.valid()) throw DeviceError(path_, errno_message("cannot open", errno));

  v4l2_capability cap{};
  if (xioctl(fd_.get(), VIDIOC_QUERYCAP, &cap) != 0)
    throw DeviceError(path_, errno_message("not a V4L2 device (VIDIOC_QUERYCAP)", errno));
  card_ = reinterpret_cast<const char*>(cap.card);
  driver_ = reinterpret_cast<const char*>(cap.driver);
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
    throw DeviceError(path_, "'" + card_ + "' (" + driver_ + ") is not a video capture device");
  if (!(caps & V4L2_CAP_STREAMING))
    throw DeviceError(path_, "'" + card_ + "' (" + driver_ + ") cannot stream (no V4L2_CAP_STREAMING)");

  negotiate_format();
  negotiate_rate();
  apply_controls();
  controls_ = std::make_unique<V4l2Controls>(fd_.get(), path_);
  v4l2_queryctrl q{};
  q.id = V4L2_CID_EXPOSURE_ABSOLUTE;
  has_exposure_control_ = xioctl(fd_.get(), VIDIOC_QUERYCTRL, &q) == 0 && !(q.flags & V4L2_CTRL_FLAG_DISABLED);
  if (has_exposure_control_) read_exposure(common::monotonic_now_ns());  // after apply_controls set it
  start_streaming();
}

V4l2Camera::~V4l2Camera() {
  if (streaming_ && !dead_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_.get(), VIDIOC_STREAMOFF, &type);
  }
  for (auto& b : buffers_)
    if (b.data) ::munmap(b.data, b.length);
}

std::string V4l2Camera::format_label() const {
  return "format " + fourcc_to_string(fourcc_) + " " + std::to_string(width_) + "x" + std::to_string(height_);
}

void V4l2Camera::negotiate_format() {
  const auto formats = v4l2::capture_formats(fd_.get());
  auto offered = [&](std::uint32_t f) {
    for (const auto& x : formats)
      if (x.fourcc == f) return true;
    return false;
  };
  std::string offered_list;
  for (const auto& x : formats) offered_list += (offered_list.empty() ? "" : ", ") + fourcc_to_string(x.fourcc);
  if (offered_list.empty()) offered_list = "none";

  std::uint32_t want = choice_fourcc(config_.format);
  if (want == 0) {
    for (std::uint32_t f : {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_BGR24})
      if (offered(f)) {
        want = f;
        break;
      }
    if (want == 0) throw DeviceError(path_, "offers none of YUYV, MJPG, BGR3 (it offers: " + offered_list + ")");
  } else if (!offered(want)) {
    throw DeviceError(path_, "format " + fourcc_to_string(want) + " not offered (it offers: " + offered_list + ")");
  }

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(config_.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(config_.height);
  fmt.fmt.pix.pixelformat = want;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  const std::string asked =
      "format " + fourcc_to_string(want) + " " + std::to_string(config_.width) + "x" + std::to_string(config_.height);
  if (xioctl(fd_.get(), VIDIOC_S_FMT, &fmt) != 0) throw DeviceError(path_, errno_message(asked + " refused", errno));
  fourcc_ = fmt.fmt.pix.pixelformat;
  width_ = static_cast<int>(fmt.fmt.pix.width);
  height_ = static_cast<int>(fmt.fmt.pix.height);
  stride_bytes_ = fmt.fmt.pix.bytesperline;
  image_bytes_ = fmt.fmt.pix.sizeimage;
  if (fourcc_ != want || width_ != config_.width || height_ != config_.height)
    throw DeviceError(path_, asked + " not supported: the driver offers " + format_label() +
                                 " instead (see `lippmann devices` for its sizes)");
  const std::uint32_t min_stride = static_cast<std::uint32_t>(width_) * (want == V4L2_PIX_FMT_YUYV ? 2u : 3u);
  if (want != V4L2_PIX_FMT_MJPEG && stride_bytes_ < min_stride) stride_bytes_ = min_stride;
}

void V4l2Camera::negotiate_rate() {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (config_.fps > 0) {
    if (xioctl(fd_.get(), VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
      parm.parm.capture.timeperframe.numerator = 1;
      parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(config_.fps);
      xioctl(fd_.get(), VIDIOC_S_PARM, &parm);  // the driver rounds; we read back below
    }
  }
  parm = {};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_.get(), VIDIOC_G_PARM, &parm) != 0) parm = {};
  const v4l2_fract& tpf = parm.parm.capture.timeperframe;
  if (tpf.numerator != 0) fps_ = static_cast<double>(tpf.denominator) / static_cast<double>(tpf.numerator);
  frame_period_ns_ = drivers::frame_period_ns(tpf.numerator, tpf.denominator, config_.fps);
}

void V4l2Camera::set_control(std::uint32_t id, std::int32_t value) {
  v4l2_queryctrl q{};
  q.id = id;
  if (xioctl(fd_.get(), VIDIOC_QUERYCTRL, &q) != 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED))
    throw DeviceError(path_, "'" + card_ + "' has no control " + control_name(id));
  v4l2_control c{};
  c.id = id;
  c.value = value;
  if (xioctl(fd_.get(), VIDIOC_S_CTRL, &c) != 0)
    throw DeviceError(path_, errno_message(control_name(id) + " = " + std::to_string(value) + " refused (range " +
                                               std::to_string(q.minimum) + ".." + std::to_string(q.maximum) + ")",
                                           errno));
}

std::int32_t V4l2Camera::get_control(std::uint32_t id) const {
  v4l2_control c{};
  c.id = id;
  if (xioctl(fd_.get(), VIDIOC_G_CTRL, &c) != 0)
    throw DeviceError(path_, errno_message("cannot read " + control_name(id), errno));
  return c.value;
}

void V4l2Camera::apply_controls() {
  if (config_.auto_exposure)
    set_control(V4L2_CID_EXPOSURE_AUTO,
                *config_.auto_exposure ? V4L2_EXPOSURE_APERTURE_PRIORITY : V4L2_EXPOSURE_MANUAL);
  if (config_.exposure_100us) set_control(V4L2_CID_EXPOSURE_ABSOLUTE, *config_.exposure_100us);
  if (config_.auto_white_balance) set_control(V4L2_CID_AUTO_WHITE_BALANCE, *config_.auto_white_balance ? 1 : 0);
  if (config_.white_balance_kelvin) set_control(V4L2_CID_WHITE_BALANCE_TEMPERATURE, *config_.white_balance_kelvin);
}

void V4l2Camera::read_exposure(std::int64_t now_ns) {
  exposure_read_ns_ = now_ns;
  v4l2_control c{};
  c.id = V4L2_CID_EXPOSURE_ABSOLUTE;
  // A failed read keeps the last value: a camera going away is dequeue's to report.
  if (xioctl(fd_.get(), VIDIOC_G_CTRL, &c) == 0 && c.value > 0)
    exposure_ns_ = static_cast<std::int64_t>(c.value) * 100'000;  // 100 us units
}

void V4l2Camera::start_streaming() {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(config_.buffer_count);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_.get(), VIDIOC_REQBUFS, &req) != 0)
    throw DeviceError(path_, errno_message(format_label() + ": cannot allocate mmap buffers", errno));
  if (req.count < 2)
    throw DeviceError(path_, format_label() + ": driver gave " + std::to_string(req.count) + " buffers, need 2");
  buffers_.resize(req.count);
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd_.get(), VIDIOC_QUERYBUF, &b) != 0) throw DeviceError(path_, errno_message("VIDIOC_QUERYBUF", errno));
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), b.m.offset);
    if (p == MAP_FAILED) throw DeviceError(path_, errno_message("cannot mmap capture buffer", errno));
    buffers_[i] = {p, b.length};
    if (xioctl(fd_.get(), VIDIOC_QBUF, &b) != 0) throw DeviceError(path_, errno_message("VIDIOC_QBUF", errno));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_.get(), VIDIOC_STREAMON, &type) != 0)
    throw DeviceError(path_, errno_message(format_label() + ": cannot start streaming", errno));
  streaming_ = true;
}

CaptureEvent V4l2Camera::lost(const std::string& what, int errno_value) {
  dead_ = true;
  CaptureEvent e;
  e.kind = CaptureEvent::Kind::Lost;
  e.message = path_ + ": " + errno_message(what, errno_value);
  return e;
}

CaptureEvent V4l2Camera::next() {
  CaptureEvent event;
  if (dead_) return lost("device lost earlier", ENODEV);
  if (has_exposure_control_) {
    const std::int64_t now_ns = common::monotonic_now_ns();
    if (now_ns - exposure_read_ns_ >= kExposureReadPeriodNs) read_exposure(now_ns);
  }
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_.get(), VIDIOC_DQBUF, &b) != 0) {
    if (errno == EAGAIN) return event;
    return lost("capture failed (VIDIOC_DQBUF)", errno);
  }
  const ClockSample dequeued = sample_clocks();
  struct Requeue {  // the buffer goes back to the driver whatever happens below
    V4l2Camera* self;
    v4l2_buffer* b;
    bool done = false;
    void now() {
      if (done) return;
      done = true;
      if (xioctl(self->fd_.get(), VIDIOC_QBUF, b) != 0 && (errno == ENODEV || errno == EIO)) self->dead_ = true;
    }
    ~Requeue() { now(); }
  } requeue{this, &b};

  if (b.index >= buffers_.size()) return lost("driver returned buffer index " + std::to_string(b.index), EIO);
  if (b.flags & V4L2_BUF_FLAG_ERROR) {
    ++dropped_;
    return event;
  }
  const auto* bytes = static_cast<const std::uint8_t*>(buffers_[b.index].data);
  Frame& f = event.frame;
  const MonotonicStamp stamp = decode_v4l2_stamp(b.flags,
                                                 static_cast<std::int64_t>(b.timestamp.tv_sec) * 1'000'000'000 +
                                                     static_cast<std::int64_t>(b.timestamp.tv_usec) * 1000,
                                                 dequeued);
  if (stamp.how != MonotonicStamp::How::as_reported && timestamp_note_.empty())
    timestamp_note_ =
        describe_conversion(stamp, path_ + ": V4L2 timestamps " +
                                       ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_COPY
                                            ? std::string("copied from a writer (V4L2_BUF_FLAG_TIMESTAMP_COPY)")
                                            : std::string("of no named clock (no V4L2_BUF_FLAG_TIMESTAMP_ flag)")));
  f.timestamp_ns = stamp.timestamp_ns;
  f.timestamp_source = stamp.source;
  f.exposure_ns = exposure_ns_;
  f.frame_period_ns = frame_period_ns_;
  f.sequence = b.sequence;
  f.width = width_;
  f.height = height_;
  if (fourcc_ == V4L2_PIX_FMT_MJPEG) {
    // Copy the compressed frame and give the buffer back before decoding:
    // decoding takes milliseconds, and a driver that writes into buffers it
    // considers free (v4l2loopback's write()) would tear the image meanwhile.
    const std::vector<std::uint8_t> jpeg(bytes, bytes + std::min<std::size_t>(b.bytesused, buffers_[b.index].length));
    requeue.now();
    DecodedImage decoded;
    std::string why;
    // The negotiated size goes in: a header claiming another is refused
    // before the decoder allocates for it. A refused frame is skipped and
    // counted (USB cameras send the odd corrupt JPEG); a camera that sends
    // only such frames stops pairing and is lost after cameras.stall_s.
    if (!decode_mjpeg(jpeg.data(), jpeg.size(), decoded, why, width_, height_)) {
      ++rejected_;
      last_rejection_ = why;
      return event;
    }
    f.format = common::PixelFormat::bgr8;
    f.chroma = common::ChromaFidelity::lossy;  // 4:2:0 in 8 x 8 blocks, whatever the quality
    f.stride_bytes = width_ * 3;
    f.data = std::move(decoded.bgr);
  } else {
    const std::size_t need = static_cast<std::size_t>(stride_bytes_) * static_cast<std::size_t>(height_);
    if (b.bytesused < need) {
      return lost(format_label() + ": delivered " + std::to_string(b.bytesused) + " bytes, the format needs " +
                      std::to_string(need),
                  EIO);
    }
    f.format = fourcc_ == V4L2_PIX_FMT_YUYV ? common::PixelFormat::yuyv : common::PixelFormat::bgr8;
    f.chroma = fourcc_ == V4L2_PIX_FMT_YUYV ? common::ChromaFidelity::half_width : common::ChromaFidelity::full;
    f.stride_bytes = static_cast<int>(stride_bytes_);
    f.data.assign(bytes, bytes + need);
  }
  event.kind = CaptureEvent::Kind::Frame;
  return event;
}

}  // namespace lippmann::drivers

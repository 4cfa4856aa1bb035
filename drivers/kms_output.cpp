#include "drivers/kms_output.h"

#include <drm_fourcc.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "common/errno_text.h"
#include "drivers/device_error.h"
#include "drivers/drm_output_select.h"

namespace lippmann::drivers {

static_assert(sizeof(drmModeModeInfo) == 68, "KmsOutput keeps the mode as 68 opaque bytes");

KmsOutput::KmsOutput(const KmsOutputConfig& config) {
  detail::DrmOutput o = detail::select_drm_output(config);
  path_ = std::move(o.path);
  connector_name_ = std::move(o.connector_name);
  fd_ = std::move(o.fd);
  connector_id_ = o.connector_id;
  crtc_id_ = o.crtc_id;
  mode_ = o.mode;
  width_ = o.width;
  height_ = o.height;
  refresh_hz_ = o.refresh_hz;

  saved_crtc_ = detail::save_crtc(fd_.get(), crtc_id_);
  for (Buffer& b : buffers_) create_buffer(b);
  fill(buffers_[0], {});
  auto* mode = reinterpret_cast<drmModeModeInfo*>(mode_.data());
  if (drmModeSetCrtc(fd_.get(), crtc_id_, buffers_[0].fb, 0, 0, &connector_id_, 1, mode) != 0) {
    const int e = errno;
    for (Buffer& b : buffers_) destroy_buffer(b);
    if (saved_crtc_) drmModeFreeCrtc(static_cast<drmModeCrtcPtr>(saved_crtc_));
    saved_crtc_ = nullptr;
    throw detail::modeset_error(path_, connector_name_, width_, height_, e);
  }
  front_ = 0;
}

KmsOutput::~KmsOutput() {
  detail::restore_crtc(fd_.get(), static_cast<drmModeCrtcPtr>(saved_crtc_), connector_id_);
  for (Buffer& b : buffers_) destroy_buffer(b);
}

void KmsOutput::create_buffer(Buffer& b) {
  if (drmModeCreateDumbBuffer(fd_.get(), std::uint32_t(width_), std::uint32_t(height_), 32, 0, &b.handle, &b.pitch,
                              &b.size) != 0)
    throw DeviceError(path_, errno_message("cannot create a " + std::to_string(width_) + "x" + std::to_string(height_) +
                                               " dumb buffer",
                                           errno));
  const std::uint32_t handles[4] = {b.handle, 0, 0, 0}, pitches[4] = {b.pitch, 0, 0, 0}, offsets[4] = {0, 0, 0, 0};
  if (drmModeAddFB2(fd_.get(), std::uint32_t(width_), std::uint32_t(height_), DRM_FORMAT_XRGB8888, handles, pitches,
                    offsets, &b.fb, 0) != 0)
    throw DeviceError(path_, errno_message("cannot add an XRGB8888 framebuffer", errno));
  std::uint64_t offset = 0;
  if (drmModeMapDumbBuffer(fd_.get(), b.handle, &offset) != 0)
    throw DeviceError(path_, errno_message("cannot map a dumb buffer", errno));
  void* p = ::mmap(nullptr, b.size, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), off_t(offset));
  if (p == MAP_FAILED) throw DeviceError(path_, errno_message("cannot mmap a dumb buffer", errno));
  b.map = static_cast<std::uint8_t*>(p);
}

void KmsOutput::destroy_buffer(Buffer& b) {
  if (b.map) ::munmap(b.map, b.size);
  if (b.fb) drmModeRmFB(fd_.get(), b.fb);
  if (b.handle) drmModeDestroyDumbBuffer(fd_.get(), b.handle);
  b = Buffer{};
}

void KmsOutput::fill(Buffer& b, const RgbaView& f) const {
  // XRGB8888 is little-endian B, G, R, X in memory. The frame is centred:
  // the panel's pixel grid is the lens array's, so it is never scaled.
  const int ox = (width_ - f.width) / 2, oy = (height_ - f.height) / 2;
  for (int y = 0; y < height_; ++y) {
    std::uint8_t* dst = b.map + std::size_t(y) * b.pitch;
    const int sy = y - oy;
    if (!f.data || sy < 0 || sy >= f.height) {
      std::memset(dst, 0, std::size_t(width_) * 4);
      continue;
    }
    const int x0 = std::max(0, ox), x1 = std::min(width_, ox + f.width);
    if (x0 > 0) std::memset(dst, 0, std::size_t(x0) * 4);
    if (x1 < width_) std::memset(dst + std::size_t(std::max(x1, 0)) * 4, 0, std::size_t(width_ - std::max(x1, 0)) * 4);
    const std::uint8_t* src = f.data + std::size_t(sy) * f.stride_bytes;
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* s = src + std::size_t(x - ox) * 4;
      std::uint8_t* d = dst + std::size_t(x) * 4;
      d[0] = s[2];
      d[1] = s[1];
      d[2] = s[0];
      d[3] = 0xff;
    }
  }
}

void KmsOutput::flip_to(int index) {
  if (drmModePageFlip(fd_.get(), crtc_id_, buffers_[std::size_t(index)].fb, DRM_MODE_PAGE_FLIP_EVENT, this) != 0)
    throw DeviceError(path_, errno_message("page flip on " + connector_name_ + " failed", errno));
  pending_ = index;
}

void KmsOutput::present(const RgbaView& frame, std::int64_t tag) {
  if (pending_ < 0) {
    const int b = (front_ + 1) % 3;
    fill(buffers_[std::size_t(b)], frame);
    tags_[std::size_t(b)] = tag;
    flip_to(b);
    return;
  }
  // A flip is pending: the buffer that is neither on screen nor pending waits.
  int b = 0;
  while (b == front_ || b == pending_) ++b;
  if (waiting_ >= 0) ++replaced_;
  fill(buffers_[std::size_t(b)], frame);
  tags_[std::size_t(b)] = tag;
  waiting_ = b;
}

void KmsOutput::on_flip(int /*fd*/, unsigned int /*sequence*/, unsigned int sec, unsigned int usec, void* data) {
  auto* self = static_cast<KmsOutput*>(data);
  self->front_ = self->pending_;
  self->pending_ = -1;
  ++self->flips_;
  // The kernel's timestamp of the flip (CLOCK_MONOTONIC): the frame on the glass.
  self->flipped_.push_back(
      {self->tags_[std::size_t(self->front_)], std::int64_t(sec) * 1'000'000'000 + std::int64_t(usec) * 1000});
  if (self->flipped_.size() > 256) self->flipped_.erase(self->flipped_.begin());
}

void KmsOutput::handle_events() {
  drmEventContext ctx{};
  ctx.version = 2;
  ctx.page_flip_handler = &KmsOutput::on_flip;
  if (drmHandleEvent(fd_.get(), &ctx) != 0 && errno != EAGAIN)
    throw DeviceError(path_, errno_message("reading display events failed", errno));
  if (pending_ < 0 && waiting_ >= 0) flip_to(std::exchange(waiting_, -1));
}

std::string KmsOutput::describe() const {
  return "kms " + path_ + " " + connector_name_ + " " + std::to_string(width_) + "x" + std::to_string(height_) + "@" +
         std::to_string(refresh_hz_);
}

}  // namespace lippmann::drivers

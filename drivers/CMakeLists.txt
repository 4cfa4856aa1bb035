# drivers/: one operating-system interface per file pair (V4L2, libcamera,
# GPIO, DRM). Each driver owns its fds, exposes a pollable fd and a
# non-blocking "what happened" call, and knows nothing of what the frames or
# presses mean. The pure pieces (stereo pairing, press detection) live here
# too because they define what the drivers hand over. Frames come in the
# pixel layouts of common/image.h, which the tracker reads, so that no one
# converts them; a driver depends on no other project library but common/ and
# the codecs (the MJPEG decoder's JPEG).
pkg_check_modules(GPIODCXX REQUIRED IMPORTED_TARGET libgpiodcxx)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
pkg_check_modules(LIBDRM REQUIRED IMPORTED_TARGET libdrm)
pkg_check_modules(LIBGBM REQUIRED IMPORTED_TARGET gbm)

add_library(lippmann_drivers STATIC
  device_error.cpp
  device_monitor.cpp
  drm_inventory.cpp
  drm_output_select.cpp
  frame.cpp
  gbm_scanout.cpp
  gpio_buttons.cpp
  gpio_inventory.cpp
  kms_output.cpp
  drm_writeback.cpp
  libcamera_camera.cpp
  mjpeg_decoder.cpp
  press_detector.cpp
  stereo_pairer.cpp
  v4l2_camera.cpp
  v4l2_inventory.cpp
  v4l2_query.cpp
)
target_include_directories(lippmann_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_drivers
  PUBLIC lippmann_common
  PRIVATE PkgConfig::GPIODCXX PkgConfig::LIBCAMERA PkgConfig::LIBDRM PkgConfig::LIBGBM lippmann_codecs lippmann_warnings)

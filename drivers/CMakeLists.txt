# drivers/: one operating-system interface per file pair (V4L2, libcamera,
# GPIO, DRM). Each driver owns its fds, exposes a pollable fd and a
# non-blocking "what happened" call, and knows nothing of what the frames or
# presses mean. The pure pieces (stereo pairing, press detection) live here
# too because they define what the drivers hand over. Frames come in the
# pixel layouts of common/image.h, which the tracker reads, so that no one
# converts them; a driver depends on no other project library but common/ and
# the codecs (the MJPEG decoder's JPEG).
pkg_check_modules(LIBDRM REQUIRED IMPORTED_TARGET libdrm)

# The optional libraries (CMakeLists.txt, LIPPMANN_WITH_*): the driver, or a
# stand-in that implements its header and says the build has none. GBM has
# none: only the GPU's code (the daemon's GbmSink, the VM tests) opens a
# GbmScanout, and that code is left out with it.
#   optional_driver(FEATURE PKG_MODULE SOURCES... [STAND_IN SOURCE])
set(optional_sources "")
set(optional_libs "")
set(stand_ins "")
function(optional_driver feature module)
  cmake_parse_arguments(D "" "STAND_IN" "SOURCES" ${ARGN})
  if(LIPPMANN_WITH_${feature})
    pkg_check_modules(${feature} REQUIRED IMPORTED_TARGET ${module})
    set(optional_sources ${optional_sources} ${D_SOURCES} PARENT_SCOPE)
    set(optional_libs ${optional_libs} PkgConfig::${feature} PARENT_SCOPE)
  else()
    set(stand_ins ${stand_ins} ${D_STAND_IN} PARENT_SCOPE)
  endif()
endfunction()
optional_driver(GPIOD libgpiodcxx SOURCES gpio_buttons.cpp gpio_inventory.cpp STAND_IN gpio_absent.cpp)
optional_driver(LIBCAMERA libcamera SOURCES libcamera_camera.cpp STAND_IN libcamera_absent.cpp)
optional_driver(GPU gbm SOURCES gbm_scanout.cpp)
set_property(SOURCE ${stand_ins} APPEND PROPERTY COMPILE_DEFINITIONS ${LIPPMANN_FEATURE_DEFINITIONS})

add_library(lippmann_drivers STATIC
  camera_clock.cpp
  camera_controls.cpp
  device_error.cpp
  device_monitor.cpp
  drm_inventory.cpp
  drm_output_select.cpp
  frame.cpp
  kms_output.cpp
  drm_writeback.cpp
  mjpeg_decoder.cpp
  press_detector.cpp
  stereo_pairer.cpp
  v4l2_camera.cpp
  v4l2_controls.cpp
  v4l2_inventory.cpp
  v4l2_query.cpp
  ${optional_sources}
  ${stand_ins}
)
target_include_directories(lippmann_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_drivers
  PUBLIC lippmann_common
  PRIVATE ${optional_libs} PkgConfig::LIBDRM lippmann_codecs lippmann_warnings)

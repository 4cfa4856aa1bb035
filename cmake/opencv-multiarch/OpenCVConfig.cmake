# OpenCV for a multiarch cross build (docs/arm64.md). Debian ships OpenCV's
# own CMake config in libopencv-dev, which is not Multi-Arch (it holds the
# opencv_* tools): libopencv-dev:arm64 does not co-install with the native
# libopencv-dev. The per-module packages (libopencv-core-dev:arm64, ...) are
# Multi-Arch: same and do, with the headers in /usr/include/opencv4 (the same
# files for every architecture), cvconfig.h in /usr/include/<triplet>/opencv4
# and the library in /usr/lib/<triplet>. This config makes the same imported
# targets as OpenCV's own (opencv_core, ...) from what those installed.
#
# A module whose -dev package is not installed (its libopencv_MODULE.so link
# is missing) is not found: imgcodecs, videoio and calib3d cannot be installed
# for arm64 beside the native OpenCV in bookworm (imgcodecs depends on GDAL and
# GDCM, neither Multi-Arch). Asked for as REQUIRED it fails the configure; as
# OPTIONAL_COMPONENTS the targets that link it are left out of the build.
set(OpenCV_VERSION 4.6.0)
set(OpenCV_VERSION_MAJOR 4)
set(OpenCV_FOUND TRUE)
set(OpenCV_INCLUDE_DIRS /usr/include/opencv4)
if(CMAKE_LIBRARY_ARCHITECTURE)
  list(APPEND OpenCV_INCLUDE_DIRS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/opencv4)
endif()
set(OpenCV_LIBS "")

# What each module of ours links against itself (OpenCV's own interface links).
set(_lippmann_cv_deps_core "")
set(_lippmann_cv_deps_imgproc core)
set(_lippmann_cv_deps_imgcodecs core imgproc)
set(_lippmann_cv_deps_video core imgproc)
set(_lippmann_cv_deps_videoio core imgproc imgcodecs)
set(_lippmann_cv_deps_calib3d core imgproc)

foreach(_c IN LISTS OpenCV_FIND_COMPONENTS)
  string(REGEX REPLACE "^opencv_" "" _m "${_c}")
  if(NOT TARGET opencv_${_m})
    find_library(OpenCV_${_m}_LIBRARY NAMES libopencv_${_m}.so NO_CACHE)
    if(OpenCV_${_m}_LIBRARY AND EXISTS /usr/include/opencv4/opencv2/${_m}.hpp)
      add_library(opencv_${_m} SHARED IMPORTED)
      set(_links "")
      foreach(_d IN LISTS _lippmann_cv_deps_${_m})
        if(TARGET opencv_${_d})
          list(APPEND _links opencv_${_d})
        endif()
      endforeach()
      set_target_properties(opencv_${_m} PROPERTIES IMPORTED_LOCATION "${OpenCV_${_m}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIRS}" INTERFACE_LINK_LIBRARIES "${_links}")
    endif()
  endif()
  if(TARGET opencv_${_m})
    set(OpenCV_${_c}_FOUND TRUE)
    list(APPEND OpenCV_LIBS opencv_${_m})
  else()
    set(OpenCV_${_c}_FOUND FALSE)
    if(OpenCV_FIND_REQUIRED_${_c})
      set(OpenCV_FOUND FALSE)
      set(OpenCV_NOT_FOUND_MESSAGE "OpenCV module ${_m} for ${CMAKE_LIBRARY_ARCHITECTURE} is not installed "
                                   "(libopencv-${_m}-dev:<arch>; docs/arm64.md)")
    endif()
  endif()
endforeach()

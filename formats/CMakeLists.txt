# The project's files, read with errors that name the file, the key and the
# value (InputError), and written so that they read back: TOML, scenes, rig
# files, the calibration, images.
# The PNG and JPEG codecs on memory (libpng, libjpeg-turbo): the image files
# and the MJPEG cameras' (drivers/), with nothing else linked.
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(LIBJPEG REQUIRED IMPORTED_TARGET libjpeg)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
add_library(lippmann_codecs STATIC codecs.cpp)
target_include_directories(lippmann_codecs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_codecs PRIVATE PkgConfig::LIBPNG PkgConfig::LIBJPEG PkgConfig::ZLIB lippmann_warnings)

add_library(lippmann_formats STATIC
  calibration_file.cpp
  image_io.cpp
  pair_times_file.cpp
  registration_file.cpp
  rig_file.cpp
  scene_file.cpp
  toml_reader.cpp
)
target_include_directories(lippmann_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_formats
  PUBLIC lippmann_render lippmann_vision lippmann_calibration lippmann_common tomlplusplus::tomlplusplus
  PRIVATE lippmann_codecs lippmann_warnings)

# Any image OpenCV reads (BMP, TIFF, ...), for the command-line tools: the
# daemon does not link it (imgcodecs pulls GDAL; docs/packaging.md).
add_library(lippmann_formats_any STATIC image_io_any.cpp)
target_link_libraries(lippmann_formats_any PUBLIC lippmann_formats
  PRIVATE lippmann_warnings opencv_core opencv_imgcodecs)
target_include_directories(lippmann_formats_any SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

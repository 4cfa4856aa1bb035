# The project's files, read with errors that name the file, the key and the
# value (InputError), and written so that they read back: TOML, scenes, rig
# files, the calibration, images.
add_library(lippmann_formats STATIC
  calibration_file.cpp
  image_io.cpp
  registration_file.cpp
  rig_file.cpp
  scene_file.cpp
  toml_reader.cpp
)
target_include_directories(lippmann_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_formats
  PUBLIC lippmann_render lippmann_vision lippmann_calibration lippmann_common tomlplusplus::tomlplusplus
  PRIVATE lippmann_warnings opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(lippmann_formats SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Data drawn by code, pure computation: the synthetic stereo hand and its
# test sets, the chessboard for stereo calibration, and the shipped scenes'
# pictures. What the simulated cameras, the tests and `lippmann synth` see.
add_library(lippmann_synth STATIC
  chessboard.cpp
  hand.cpp
  scene_art.cpp
  sets.cpp
  webcam.cpp
)
target_include_directories(lippmann_synth PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_synth
  PUBLIC lippmann_vision lippmann_render lippmann_common
  PRIVATE lippmann_codecs lippmann_warnings opencv_core opencv_imgproc)
target_include_directories(lippmann_synth SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

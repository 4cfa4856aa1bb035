# Pure computation for fingertip tracking: skin segmentation, the hand region,
# fingertip candidates, stereo triangulation, filtering. No I/O, no threads,
# no globals (the background model is state a caller owns). The synthetic rig and hands that test it are in synth/.
add_library(lippmann_vision STATIC
  background.cpp
  blob.cpp
  fingertip.cpp
  one_euro.cpp
  rig.cpp
  skin.cpp
  skin_fit.cpp
  tip_estimator.cpp
  tracker.cpp
  triangulate.cpp
  view_motion.cpp
  volume.cpp
)
target_include_directories(lippmann_vision PUBLIC ${PROJECT_SOURCE_DIR})
# OpenCV's background subtractor (video) learns the room behind the hand.
# The images are common's (common/image.h).
target_link_libraries(lippmann_vision PUBLIC lippmann_common
  PRIVATE lippmann_warnings opencv_core opencv_imgproc opencv_video)
target_include_directories(lippmann_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

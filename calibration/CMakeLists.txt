# Pure computation for the rig-to-display calibration: the rigid fit of the
# touches (Kabsch / Umeyama), the guided procedure's state machine, and the
# session that shows its markers and learns the hand's colour.
add_library(lippmann_calibration STATIC
  procedure.cpp
  session.cpp
  rig_to_display.cpp
)
target_include_directories(lippmann_calibration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_calibration
  PUBLIC lippmann_vision lippmann_render lippmann_common
  PRIVATE lippmann_warnings opencv_core)
target_include_directories(lippmann_calibration SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

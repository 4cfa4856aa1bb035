lippmann_add_gtest(vision_triangulate_test SOURCES triangulate_test.cpp
  LIBS lippmann_vision lippmann_synth rapidcheck rapidcheck_gtest)
lippmann_add_gtest(vision_segmentation_test SOURCES skin_test.cpp blob_test.cpp
  LIBS lippmann_vision lippmann_synth opencv_core opencv_imgproc)
lippmann_add_gtest(vision_fingertip_test SOURCES fingertip_test.cpp one_euro_test.cpp synth_test.cpp
  room_hard_cases_test.cpp
  LIBS lippmann_vision lippmann_synth)
lippmann_add_gtest(vision_motion_test SOURCES motion_test.cpp LIBS lippmann_vision lippmann_synth)
lippmann_add_gtest(vision_webcam_test SOURCES webcam_test.cpp LIBS lippmann_vision lippmann_synth)
lippmann_add_gtest(vision_skin_fit_test SOURCES skin_fit_test.cpp
  LIBS lippmann_vision lippmann_synth rapidcheck rapidcheck_gtest)
lippmann_add_gtest(vision_accuracy_test SOURCES accuracy_test.cpp
  LIBS lippmann_vision lippmann_synth lippmann_formats lippmann_synth lippmann_thread_pool)
lippmann_add_gtest(vision_cli_test SOURCES cli_test.cpp
  LIBS lippmann_vision lippmann_synth lippmann_formats lippmann_synth lippmann_thread_pool nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
  opencv_videoio)
add_dependencies(vision_cli_test lippmann)

# Tracking in real rooms (issue 10): the walls, runs and figures shared by
# rooms_test (a small version) and tests/bench/rooms_eval (the full set).
add_library(lippmann_rooms STATIC rooms.cpp)
target_include_directories(lippmann_rooms PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_rooms PUBLIC lippmann_vision lippmann_synth lippmann_formats PRIVATE lippmann_warnings)
lippmann_add_gtest(vision_rooms_test SOURCES rooms_test.cpp
  LIBS lippmann_rooms lippmann_thread_pool)
add_dependencies(vision_rooms_test lippmann)  # a run's command is checked against its frames

# The tip through MJPEG and motion blur (issue 22); LIPPMANN_CODEC_EVAL=1 prints the full table.
lippmann_add_gtest(vision_codec_test SOURCES codec_test.cpp
  LIBS lippmann_vision lippmann_synth lippmann_drivers lippmann_thread_pool)

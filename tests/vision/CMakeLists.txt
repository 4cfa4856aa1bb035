lippmann_add_gtest(vision_triangulate_test SOURCES triangulate_test.cpp
  LIBS lippmann_vision rapidcheck rapidcheck_gtest)
lippmann_add_gtest(vision_segmentation_test SOURCES skin_test.cpp blob_test.cpp
  LIBS lippmann_vision opencv_core opencv_imgproc)
lippmann_add_gtest(vision_fingertip_test SOURCES fingertip_test.cpp one_euro_test.cpp synth_test.cpp
  LIBS lippmann_vision)
lippmann_add_gtest(vision_skin_fit_test SOURCES skin_fit_test.cpp
  LIBS lippmann_vision rapidcheck rapidcheck_gtest)
lippmann_add_gtest(vision_accuracy_test SOURCES accuracy_test.cpp
  LIBS lippmann_vision lippmann_service)
lippmann_add_gtest(vision_cli_test SOURCES cli_test.cpp
  LIBS lippmann_vision lippmann_service nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
  opencv_videoio)
add_dependencies(vision_cli_test lippmann)

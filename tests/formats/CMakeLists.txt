lippmann_add_gtest(formats_scene_file_test SOURCES scene_file_test.cpp LIBS lippmann_formats)
# Decodes what encode_png wrote with OpenCV itself.
lippmann_add_gtest(formats_image_io_test SOURCES image_io_test.cpp LIBS lippmann_formats opencv_core opencv_imgcodecs)
target_include_directories(formats_image_io_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

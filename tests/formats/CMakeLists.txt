lippmann_add_gtest(formats_scene_file_test SOURCES scene_file_test.cpp LIBS lippmann_formats)
lippmann_add_gtest(formats_calibration_file_test SOURCES calibration_file_test.cpp plausibility_test.cpp LIBS lippmann_formats)
# Decodes what encode_png wrote with OpenCV itself.
lippmann_add_gtest(formats_image_io_test SOURCES image_io_test.cpp image_io_bgr_test.cpp image_limits_test.cpp LIBS lippmann_formats lippmann_formats_any opencv_core opencv_imgcodecs)
target_include_directories(formats_image_io_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
lippmann_add_gtest(formats_toml_reader_test SOURCES toml_reader_test.cpp LIBS lippmann_formats)
lippmann_add_gtest(formats_registration_file_test SOURCES registration_file_test.cpp LIBS lippmann_formats)
# The codecs against OpenCV's imgcodecs (the oracle: the decoder used before),
# with files written by libpng and libjpeg themselves.
pkg_check_modules(TEST_LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(TEST_LIBJPEG REQUIRED IMPORTED_TARGET libjpeg)
lippmann_add_gtest(formats_codecs_test SOURCES codecs_test.cpp
  LIBS lippmann_codecs opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::TEST_LIBPNG PkgConfig::TEST_LIBJPEG)
target_include_directories(formats_codecs_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
lippmann_add_gtest(formats_pair_times_file_test SOURCES pair_times_file_test.cpp LIBS lippmann_formats)

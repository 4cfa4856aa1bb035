lippmann_add_gtest(drivers_unit_tests
  SOURCES camera_clock_test.cpp frame_test.cpp stereo_pairer_test.cpp press_detector_test.cpp mjpeg_decoder_test.cpp device_monitor_test.cpp
  LIBS lippmann_drivers rapidcheck rapidcheck_gtest)

# The VM suite: the drivers on Debian's real kernel under qemu (see
# docs/vm-tests.md). The test programs here are run inside the guest by
# guest-suite.sh, not discovered by ctest on the host.
add_executable(vm_drivers_test vm_drivers_test.cpp)
target_link_libraries(vm_drivers_test PRIVATE lippmann_drivers lippmann_vision lippmann_daemon nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main lippmann_warnings)
add_dependencies(vm_drivers_test lippmannd)

# Renders the synthetic hand frames on the host, before the VM boots.
add_executable(lippmann_vm_render_hand render_hand_frames.cpp)
target_link_libraries(lippmann_vm_render_hand PRIVATE lippmann_vision lippmann_synth lippmann_warnings)

# The accelerator probe and the qemu watchdog every VM test runs under
# (accel.sh), against real boots of the guest kernel (about 20 s under TCG).
add_test(NAME vm_accel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test-accel.sh)
set_tests_properties(vm_accel PROPERTIES LABELS vm TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

add_test(NAME vm_suite COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-suite.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(vm_suite PROPERTIES LABELS vm TIMEOUT 1500 SKIP_RETURN_CODE 77
  DEPENDS "" RUN_SERIAL TRUE)

add_executable(vm_libcamera_test vm_libcamera_test.cpp)
target_link_libraries(vm_libcamera_test PRIVATE lippmann_drivers GTest::gtest GTest::gtest_main lippmann_warnings)

# The display driver on vkms (KMS, page flips, writeback read-back).
pkg_check_modules(VM_LIBDRM REQUIRED IMPORTED_TARGET libdrm)
add_executable(vm_display_test vm_display_test.cpp)
target_link_libraries(vm_display_test PRIVATE lippmann_drivers PkgConfig::VM_LIBDRM GTest::gtest GTest::gtest_main
  lippmann_warnings)

# The scanout path on vkms: GpuRenderer into a GBM surface, GbmScanout's flips
# (atomic and legacy), writeback read-back against the CPU renderer.
add_executable(vm_gbm_test vm_gbm_test.cpp)
target_link_libraries(vm_gbm_test PRIVATE lippmann_drivers lippmann_render_gpu lippmann_formats lippmann_synth
  PkgConfig::VM_LIBDRM GTest::gtest GTest::gtest_main lippmann_warnings)

execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE LIPPMANN_DEB_ARCH OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET)
# The board image (docs/image.md): packaging/build-image.sh's disk booted under
# qemu with systemd as PID 1; the appliance checked as installed, then updated
# through its slots with the faults (about 12 min warm; a cold Debian base
# adds up to 10: hence 40 min).
add_test(NAME vm_image COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-image-test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
# The .debs daemon_package built and checked (fixture lippmann_debs), not a second package build.
set_tests_properties(vm_image PROPERTIES LABELS vm TIMEOUT 2400 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
  FIXTURES_REQUIRED lippmann_debs
  ENVIRONMENT "LIPPMANN_IMAGE_DEBS=${PROJECT_BINARY_DIR}/package/lippmannd_${PROJECT_VERSION}_${LIPPMANN_DEB_ARCH}.deb ${PROJECT_BINARY_DIR}/package/lippmann-tools_${PROJECT_VERSION}_${LIPPMANN_DEB_ARCH}.deb")

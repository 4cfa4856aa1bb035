# GPU renderer tests (label gpu): headless EGL (Mesa llvmpipe in CI). They fail,
# never skip, when no headless context can be made; only the GBM test skips
# without a DRM device.
# Under the sanitizer preset, LeakSanitizer reports Mesa's own allocations (in
# llvmpipe's JIT code, no module to suppress by name); the address and UB
# checks stay on.
set(gpu_env "")
if(LIPPMANN_SANITIZE)
  set(gpu_env "ASAN_OPTIONS=detect_leaks=0")
endif()
lippmann_add_gtest(gpu_test
  SOURCES egl_context_test.cpp gpu_renderer_test.cpp gpu_vs_cpu_test.cpp gpu_rotated_test.cpp image_blit_test.cpp
  LIBS lippmann_render_gpu lippmann_formats lippmann_synth lippmann_thread_pool rapidcheck rapidcheck_gtest
  LABELS gpu ENV ${gpu_env})

# The same context layer with libglvnd pointed at no vendor library: the error
# a machine without libegl-mesa0 gets.
add_executable(gpu_egl_missing_test egl_missing_test.cpp)
target_link_libraries(gpu_egl_missing_test PRIVATE lippmann_render_gpu GTest::gtest
  GTest::gtest_main lippmann_warnings)
add_test(NAME gpu_egl_missing_test COMMAND gpu_egl_missing_test)
set_tests_properties(gpu_egl_missing_test PROPERTIES LABELS gpu
  ENVIRONMENT "__EGL_VENDOR_LIBRARY_FILENAMES=${CMAKE_CURRENT_BINARY_DIR}/no-such-vendor.json;${gpu_env}")

# The program itself: lippmann render --gpu against the CPU renderer.
lippmann_add_gtest(gpu_render_cli_test
  SOURCES render_cli_test.cpp
  LIBS lippmann_formats lippmann_synth lippmann_thread_pool nlohmann_json::nlohmann_json
  LABELS gpu ENV ${gpu_env})
add_dependencies(gpu_render_cli_test lippmann)

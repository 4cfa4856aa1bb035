
# GPU renderer (issue 4): draw + readback on headless EGL against the CPU renderer.
if(LIPPMANN_WITH_GPU)
  add_executable(gpu_renderer_bench gpu_renderer_bench.cpp)
  target_link_libraries(gpu_renderer_bench PRIVATE lippmann_render_gpu lippmann_formats lippmann_synth
    lippmann_thread_pool benchmark::benchmark lippmann_warnings)
  target_compile_definitions(gpu_renderer_bench PRIVATE LIPPMANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME gpu_renderer_bench_smoke COMMAND gpu_renderer_bench --benchmark_min_time=0.01)
  set_tests_properties(gpu_renderer_bench_smoke PROPERTIES LABELS "bench;gpu")
  if(LIPPMANN_SANITIZE)  # Mesa's own allocations: see tests/gpu/CMakeLists.txt
    set_tests_properties(gpu_renderer_bench_smoke PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

# CPU renderer (issue 2): against the scalar baseline, threads, move, effects, supersampling.
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE lippmann_formats lippmann_synth lippmann_thread_pool benchmark::benchmark lippmann_warnings)
add_test(NAME render_bench_smoke COMMAND render_bench --benchmark_min_time=0.01
  --benchmark_filter=FullFrame|Move|Effects|Registration)
set_tests_properties(render_bench_smoke PROPERTIES LABELS bench)

# Fingertip tracking (issue 3): our pipeline and its options against the plain OpenCV pipeline.
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE lippmann_vision lippmann_synth opencv_core opencv_imgproc benchmark::benchmark
  lippmann_warnings)
target_include_directories(vision_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_test(NAME vision_bench_smoke COMMAND vision_bench --benchmark_min_time=0.01
  --benchmark_filter=OpenCvBaseline|FullFrame$|Roi$)
set_tests_properties(vision_bench_smoke PROPERTIES LABELS bench)

# Time-correct tracking (issue 21): the tip estimators' and the view motion's
# cost per frame; scripts/bench-motion.py adds the simulator's accuracy.
add_executable(motion_bench motion_bench.cpp)
target_link_libraries(motion_bench PRIVATE lippmann_vision benchmark::benchmark lippmann_warnings)
add_test(NAME motion_bench_smoke COMMAND motion_bench --benchmark_min_time=0.01)
set_tests_properties(motion_bench_smoke PROPERTIES LABELS bench)

# Tracking in real rooms (issue 10): the tracker over photographed walls, hand-free
# frames and runs without a hand; scripts/bench-rooms.py writes docs/bench/rooms.md.
add_executable(rooms_eval rooms_eval.cpp)
target_link_libraries(rooms_eval PRIVATE lippmann_rooms lippmann_thread_pool nlohmann_json::nlohmann_json
  lippmann_warnings)
target_compile_definitions(rooms_eval PRIVATE LIPPMANN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME rooms_eval_smoke COMMAND rooms_eval --walls fruits.jpg,plain --paths sweep --frames 6 --hand-free 2
  --no-hand-frames 3)
set_tests_properties(rooms_eval_smoke PROPERTIES LABELS bench)

# The daemon (issue 5): the whole simulated loop, per stage, fps, peak RSS.
add_executable(daemon_loop_bench daemon_loop_bench.cpp)
target_link_libraries(daemon_loop_bench PRIVATE lippmann_daemon benchmark::benchmark lippmann_warnings)
add_test(NAME daemon_loop_bench_smoke COMMAND daemon_loop_bench --benchmark_min_time=0.01
  --benchmark_filter=SimulatedCamerasAlone/1)
set_tests_properties(daemon_loop_bench_smoke PROPERTIES LABELS bench)

# The lens sheet's registration (issue 13): depth and sharpness of a layer seen
# through a sheet whose registration differs from the renderer's (docs/bench/registration.md).
add_executable(registration_eval registration_eval.cpp)
target_link_libraries(registration_eval PRIVATE lippmann_render lippmann_warnings)
target_include_directories(registration_eval PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME registration_eval_smoke COMMAND registration_eval --small)
set_tests_properties(registration_eval_smoke PROPERTIES LABELS bench)

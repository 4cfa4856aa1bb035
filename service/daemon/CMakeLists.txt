# The appliance daemon: event loop, its parts, sinks and sources, the control
# socket's server (its protocol and client are lippmann_control), systemd
# integration (lippmann_daemon), and the lippmannd program.

# What the daemon makes on the GPU (gpu_factory.h): the GBM sink and the GPU
# renderer, or without the GPU (LIPPMANN_WITH_GPU=OFF) the stand-in that says
# there is none. build_info.cpp reports the build's options (status.build).
if(LIPPMANN_WITH_GPU)
  set(gpu_sources gbm_sink.cpp gpu_factory.cpp)
else()
  set(gpu_sources gpu_factory_absent.cpp)
endif()
set_property(SOURCE gpu_factory_absent.cpp build_info.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  ${LIPPMANN_FEATURE_DEFINITIONS})
set_property(SOURCE build_info.cpp APPEND PROPERTY COMPILE_DEFINITIONS LIPPMANN_VERSION="${PROJECT_VERSION}")

add_library(lippmann_daemon STATIC
  alignment.cpp
  build_info.cpp
  buttons.cpp
  calibration_controller.cpp
  camera_control_policy.cpp
  camera_pair_source.cpp
  cameras.cpp
  command_router.cpp
  config.cpp
  config_enums.cpp
  config_schema.cpp
  config_values.cpp
  control_socket.cpp
  daemon.cpp
  daemon_state.cpp
  device_events.cpp
  event_loop.cpp
  follower.cpp
  frame_sink.cpp
  frame_stats.cpp
  gpu_crash_guard.cpp
  headless_sink.cpp
  latency_stats.cpp
  log.cpp
  memory_limit.cpp
  output.cpp
  photon_clock.cpp
  presenter.cpp
  reload_coalescer.cpp
  render_backend.cpp
  scene_library.cpp
  scene_loader.cpp
  scene_player.cpp
  screenshot_cache.cpp
  sd_notify.cpp
  signals.cpp
  simulated_path.cpp
  simulated_controls.cpp
  simulated_stereo.cpp
  simulated_timing.cpp
  slot_report.cpp
  test_hooks.cpp
  tracking_pipeline.cpp
  ${gpu_sources}
)
target_include_directories(lippmann_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_daemon
  PUBLIC lippmann_formats lippmann_calibration lippmann_synth lippmann_vision lippmann_drivers
    lippmann_thread_pool lippmann_control nlohmann_json::nlohmann_json
  PRIVATE lippmann_render_gpu lippmann_warnings opencv_core opencv_imgproc)
target_include_directories(lippmann_daemon SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The [test] section's hooks (docs/daemon.md): off in the Debian package
# (debian/rules), whose configuration then refuses them (test_hooks_built()).
target_compile_definitions(lippmann_daemon PRIVATE LIPPMANN_TEST_HOOKS=$<BOOL:${LIPPMANN_TEST_HOOKS}>)

add_executable(lippmannd main.cpp)
target_link_libraries(lippmannd PRIVATE lippmann_daemon lippmann_ctl lippmann_warnings CLI11::CLI11)
install(TARGETS lippmannd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
set_target_properties(lippmannd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

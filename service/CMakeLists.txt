# All wiring lives here: file formats, the thread pool, the programs.
add_library(lippmann_service STATIC
  image_io.cpp
  scene_art.cpp
  scene_file.cpp
  thread_pool.cpp
  toml_reader.cpp
)
target_include_directories(lippmann_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_service
  PUBLIC lippmann_render tomlplusplus::tomlplusplus Threads::Threads
  PRIVATE lippmann_warnings opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(lippmann_service SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(lippmann
  lippmann_main.cpp
  cli/devices_cmd.cpp
  cli/export_scenes_cmd.cpp
  cli/optics_cmd.cpp
  cli/reconstruct_cmd.cpp
  cli/render_cmd.cpp
  cli/scene_option.cpp
)
target_link_libraries(lippmann PRIVATE lippmann_service lippmann_render_gpu lippmann_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_link_libraries(lippmann PRIVATE lippmann_drivers)
# Fingertip tracking (vision/): rig files and the track, synth and calibrate-stereo commands.
target_sources(lippmann_service PRIVATE rig_file.cpp)
target_link_libraries(lippmann_service PUBLIC lippmann_vision)
target_sources(lippmann PRIVATE cli/track_cmd.cpp cli/synth_cmd.cpp cli/calibrate_stereo_cmd.cpp)
target_link_libraries(lippmann PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d)
target_include_directories(lippmann SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
install(TARGETS lippmann RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The appliance daemon (issue 5): event loop, state machine, calibration,
# control socket, systemd integration; the lippmannd program and lippmann ctl.
add_library(lippmann_daemon STATIC
  daemon/calibration_procedure.cpp
  daemon/calibration_store.cpp
  daemon/camera_pair_source.cpp
  daemon/config.cpp
  daemon/control_socket.cpp
  daemon/daemon.cpp
  daemon/headless_sink.cpp
  daemon/latency_stats.cpp
  daemon/log.cpp
  daemon/rig_to_display.cpp
  daemon/scene_library.cpp
  daemon/sd_notify.cpp
  daemon/simulated_stereo.cpp
)
target_include_directories(lippmann_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_daemon
  PUBLIC lippmann_service lippmann_vision lippmann_drivers nlohmann_json::nlohmann_json
  PRIVATE lippmann_warnings opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(lippmann_daemon SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_executable(lippmannd lippmannd_main.cpp)
target_link_libraries(lippmannd PRIVATE lippmann_daemon lippmann_warnings CLI11::CLI11)
target_sources(lippmann PRIVATE cli/ctl_cmd.cpp)
target_link_libraries(lippmann PRIVATE lippmann_daemon)
install(TARGETS lippmannd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})

# The lippmann tool: one file per subcommand, main.cpp only wires them.
add_executable(lippmann
  main.cpp
  calibrate_stereo_cmd.cpp
  ctl_cmd.cpp
  devices_cmd.cpp
  export_scenes_cmd.cpp
  optics_cmd.cpp
  reconstruct_cmd.cpp
  render_cmd.cpp
  scene_option.cpp
  synth_cmd.cpp
  track_cmd.cpp
)
target_link_libraries(lippmann PRIVATE
  lippmann_formats lippmann_formats_any lippmann_synth lippmann_thread_pool lippmann_render_gpu lippmann_drivers lippmann_daemon
  CLI11::CLI11 nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d
  lippmann_warnings)
target_include_directories(lippmann SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(lippmann PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# OPTIONAL: a cross build without OpenCV imgcodecs/videoio/calib3d for the
# target leaves lippmann out (cmake/exclude-unbuildable.cmake, docs/arm64.md);
# its install then installs the daemon alone.
install(TARGETS lippmann RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)

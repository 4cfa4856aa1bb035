# The lippmann tool: one file per subcommand, main.cpp only wires them. It
# links no display, camera or GPU library: devices, track and render --gpu
# are run by a second program, lippmann-hw, which lippmann execs with the same
# command line (hand_over.h; docs/packaging.md says where it is installed).

# What both programs share: the command-line runner (messages, exit
# statuses) and `render`, whose --gpu lippmann-hw does.
add_library(lippmann_cli STATIC
  command_line.cpp
  render_cmd.cpp
  scene_option.cpp
)
target_include_directories(lippmann_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_cli
  PUBLIC lippmann_formats lippmann_render CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE lippmann_synth lippmann_thread_pool lippmann_warnings)
# Built for the programs only: a build that leaves them out (the arm64 cross
# build) has no use for it.
set_target_properties(lippmann_cli PROPERTIES EXCLUDE_FROM_ALL TRUE)

# `ctl`, the control socket's verbs: in lippmann and in lippmannd (ctl_cmd.h),
# so built in every tree, the cross build's too.
add_library(lippmann_ctl STATIC ctl_cmd.cpp)
target_include_directories(lippmann_ctl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_ctl
  PUBLIC CLI11::CLI11
  PRIVATE lippmann_control lippmann_formats nlohmann_json::nlohmann_json lippmann_warnings)

add_executable(lippmann
  main.cpp
  calibrate_stereo_cmd.cpp
  export_scenes_cmd.cpp
  hand_over.cpp
  optics_cmd.cpp
  reconstruct_cmd.cpp
  synth_cmd.cpp
)
target_link_libraries(lippmann PRIVATE
  lippmann_cli lippmann_ctl lippmann_formats lippmann_formats_any lippmann_synth lippmann_thread_pool
  CLI11::CLI11 nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
  lippmann_warnings)
target_include_directories(lippmann SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Where the installed lippmann finds lippmann-hw; the build tree's is beside it.
target_compile_definitions(lippmann PRIVATE LIPPMANN_LIBEXEC_DIR="${CMAKE_INSTALL_FULL_LIBEXECDIR}/lippmann")
set_target_properties(lippmann PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Building lippmann builds all of it: its hardware half comes along.
add_dependencies(lippmann lippmann-hw)

# render --gpu without the GPU (LIPPMANN_WITH_GPU=OFF): a stand-in that says
# the build has none. `devices` says which listing the build cannot make.
if(LIPPMANN_WITH_GPU)
  set(render_gpu_source render_gpu.cpp)
else()
  set(render_gpu_source render_gpu_absent.cpp)
endif()
set_property(SOURCE devices_cmd.cpp render_gpu_absent.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  ${LIPPMANN_FEATURE_DEFINITIONS})
add_executable(lippmann-hw
  hw_main.cpp
  devices_cmd.cpp
  ${render_gpu_source}
  track_cmd.cpp
)
target_link_libraries(lippmann-hw PRIVATE
  lippmann_cli lippmann_drivers lippmann_render_gpu lippmann_formats lippmann_formats_any lippmann_vision
  CLI11::CLI11 nlohmann_json::nlohmann_json
  opencv_core opencv_videoio
  lippmann_warnings)
target_include_directories(lippmann-hw SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(lippmann-hw PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# OPTIONAL: a cross build without OpenCV imgcodecs/videoio/calib3d for the
# target leaves both out (cmake/exclude-unbuildable.cmake, docs/arm64.md);
# its install then installs the daemon alone.
install(TARGETS lippmann RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
install(TARGETS lippmann-hw RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/lippmann OPTIONAL)

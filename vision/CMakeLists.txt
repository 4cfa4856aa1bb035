# Pure computation for fingertip tracking: skin segmentation, the hand region,
# fingertip candidates, stereo triangulation, filtering. No I/O, no threads,
# no globals. The synthetic rig and hands that test it are in synth/.
add_library(lippmann_vision STATIC
  blob.cpp
  fingertip.cpp
  one_euro.cpp
  rig.cpp
  skin.cpp
  skin_fit.cpp
  tracker.cpp
  triangulate.cpp
)
target_include_directories(lippmann_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_vision PRIVATE lippmann_warnings)

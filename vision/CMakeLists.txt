# Pure computation for fingertip tracking: skin segmentation, the hand region,
# fingertip candidates, stereo triangulation, filtering, and the synthetic
# stereo rig. No I/O, no threads, no globals.
add_library(lippmann_vision STATIC
  blob.cpp
  fingertip.cpp
  one_euro.cpp
  rig.cpp
  skin.cpp
  skin_fit.cpp
  synth_chessboard.cpp
  synth_hand.cpp
  synth_sets.cpp
  tracker.cpp
  triangulate.cpp
)
target_include_directories(lippmann_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_vision PRIVATE lippmann_warnings)

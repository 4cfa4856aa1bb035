# Pure computation: display model, scenes, the CPU renderer, reconstruction.
# Depends on nothing in drivers/ or service/ and does no I/O.
add_library(lippmann_render STATIC
  alignment_pattern.cpp
  cpu_renderer.cpp
  display.cpp
  effects.cpp
  image.cpp
  layer_sampling.cpp
  optics.cpp
  ray_geometry.cpp
  reconstruct.cpp
  reference_renderer.cpp
  registration.cpp
  scene.cpp
)
target_include_directories(lippmann_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_render PUBLIC lippmann_common PRIVATE lippmann_warnings)

add_subdirectory(gpu)

# What the libraries share without depending on each other, header-only: the
# parallel-for the pure libraries take as an argument, the number formatter,
# the image views and images the drivers hand to the tracker, the owned file
# descriptor.
add_library(lippmann_common INTERFACE)
target_include_directories(lippmann_common INTERFACE ${PROJECT_SOURCE_DIR})

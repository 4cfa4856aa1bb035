# What render/, vision/ and the rest share without depending on each other:
# the parallel-for the pure libraries take as an argument, the number formatter.
add_library(lippmann_common INTERFACE)
target_include_directories(lippmann_common INTERFACE ${PROJECT_SOURCE_DIR})

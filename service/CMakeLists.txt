# All wiring: the thread pool (the one place computation threads start), the
# control socket's protocol and client (control/), the lippmann tool (cli/)
# and the appliance daemon (daemon/).
add_library(lippmann_thread_pool STATIC thread_pool.cpp)
target_include_directories(lippmann_thread_pool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_thread_pool PUBLIC lippmann_common Threads::Threads PRIVATE lippmann_warnings)

add_subdirectory(control)
add_subdirectory(daemon)
add_subdirectory(cli)

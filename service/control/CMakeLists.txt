# The control socket's protocol and its client: what a program needs to talk
# to lippmannd (lippmann ctl, lippmannd --reload), with nothing of the daemon
# linked. The server is the daemon's (service/daemon/control_socket.h).
add_library(lippmann_control STATIC
  control_client.cpp
  control_protocol.cpp
  socket_address.cpp
)
target_include_directories(lippmann_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lippmann_control
  PUBLIC lippmann_common nlohmann_json::nlohmann_json
  PRIVATE lippmann_warnings)

# tools/view: swarm_view, the live bridge DDS -> Foxglove WebSocket protocol + web page.
#   swarm_view_lib: the protocol logic, the swarm model and the scene (no DDS runtime: the
#                   unit tests drive it) and the Boost.Beast server.
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Beast / Asio
add_library(swarm_view_lib STATIC src/protocol.cpp src/model.cpp src/server.cpp src/replay.cpp)
target_include_directories(swarm_view_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarm_view_lib
  PUBLIC swarm_msgs swarm_metrics nlohmann_json::nlohmann_json Boost::headers Threads::Threads
  PRIVATE flight_core flight_node_lib)  # flight_node_lib: its wire codec (mission_codec.hpp)
swarm_warnings(swarm_view_lib)
# Asio's scheduler and nlohmann::json, inlined at -O2, trip -Wnull-dereference (false
# positives inside their headers).
set_source_files_properties(src/server.cpp src/model.cpp src/replay.cpp src/protocol.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
set_source_files_properties(swarm_view_main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# The web folder: index.html, app.js, and what `npm install` (tools/setup) puts there.
set(SWARM_VIEW_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web CACHE INTERNAL "")
add_executable(swarm_view swarm_view_main.cpp)
# swarm_process: the readiness-pipe protocol (swarm_app/child_process.hpp).
target_link_libraries(swarm_view PRIVATE swarm_view_lib swarm_dds swarm_process CLI11::CLI11)
target_compile_definitions(swarm_view PRIVATE SWARM_VIEW_WEB_DIR="${SWARM_VIEW_WEB_DIR}")
swarm_warnings(swarm_view)

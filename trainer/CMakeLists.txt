# trainer/: networks, replay, MADDPG (trainer_nn: Eigen only, unit-testable without Simbody),
# the in-process environment (trainer_env: sim + flight core) and the swarm_train program.
add_library(trainer_nn STATIC src/layers.cpp src/networks.cpp src/replay.cpp)
target_include_directories(trainer_nn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trainer_nn PUBLIC Eigen3::Eigen)
# Eigen's own asserts cost ~2x in the update loop; RelWithDebInfo already defines NDEBUG.
swarm_warnings(trainer_nn)

if(TARGET swarm_sim_lib AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/env.cpp)
  add_library(trainer_lib STATIC src/env.cpp src/maddpg.cpp src/config.cpp src/export.cpp)
  target_link_libraries(trainer_lib PUBLIC trainer_nn swarm_sim_lib flight_core yaml-cpp
                        nlohmann_json::nlohmann_json fmt::fmt)
  swarm_warnings(trainer_lib)
  add_executable(swarm_train apps/swarm_train.cpp)
  target_link_libraries(swarm_train PRIVATE trainer_lib CLI11::CLI11)
  swarm_warnings(swarm_train)
endif()

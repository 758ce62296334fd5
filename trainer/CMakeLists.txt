# trainer/: networks, replay, MADDPG learner (trainer_nn: Eigen only, unit-testable without
# Simbody), weight export (trainer_export: + flight core writer), the in-process environment
# and training loop (trainer_lib: + sim) and the swarm_train program.
add_library(trainer_nn STATIC src/layers.cpp src/networks.cpp src/replay.cpp src/maddpg.cpp src/config.cpp)
target_include_directories(trainer_nn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# flight_core for the observation/normalisation types the configs carry (header use only).
target_link_libraries(trainer_nn PUBLIC Eigen3::Eigen flight_core PRIVATE swarm_yaml)
swarm_warnings(trainer_nn)

add_library(trainer_export STATIC src/export.cpp src/actor_init.cpp)
target_link_libraries(trainer_export PUBLIC trainer_nn flight_core)
swarm_warnings(trainer_export)

if(TARGET swarm_sim_lib)
  add_library(trainer_lib STATIC src/env.cpp src/train_loop.cpp)
  target_link_libraries(trainer_lib PUBLIC trainer_export swarm_sim_lib yaml-cpp
                        nlohmann_json::nlohmann_json fmt::fmt)
  swarm_warnings(trainer_lib)
  add_executable(swarm_train apps/swarm_train.cpp)
  target_link_libraries(swarm_train PRIVATE trainer_lib CLI11::CLI11)
  swarm_warnings(swarm_train)
endif()

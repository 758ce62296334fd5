# Closed-loop flight of the shipped PER-MADDPG-GAT weights (flight core reader + int8 actor
# + in-process Simbody sim).
swarm_functional_test(trainer_shipped_weights_test test_shipped_weights.cpp)
target_link_libraries(trainer_shipped_weights_test PRIVATE swarm_sim_lib flight_core)
target_compile_definitions(trainer_shipped_weights_test PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# kill -9 during training, then --resume (docs/reliability.md).
swarm_functional_test(trainer_kill_resume_test test_kill_resume.cpp)
target_link_libraries(trainer_kill_resume_test PRIVATE nlohmann_json::nlohmann_json swarm_process)
target_compile_definitions(trainer_kill_resume_test PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SWARM_TRAIN_BIN="$<TARGET_FILE:swarm_train>")
add_dependencies(trainer_kill_resume_test swarm_train)

# Varying swarm size in the training env (real Simbody).
swarm_functional_test(trainer_varying_n_test test_varying_n.cpp)
target_link_libraries(trainer_varying_n_test PRIVATE trainer_lib)
swarm_functional_test(trainer_topology_events_test test_topology_events.cpp)
target_link_libraries(trainer_topology_events_test PRIVATE trainer_lib)

# Learning from scratch: algo.teacher none never calls the PID; initial states,
# termination, privileged critic state, action history.
swarm_functional_test(trainer_scratch_test test_teacher.cpp test_scratch_env.cpp test_transit_env.cpp
                      test_pretrain.cpp)
target_link_libraries(trainer_scratch_test PRIVATE trainer_lib)

# Collision replay: a forced collision's snapshot, restarts from it (real Simbody).
swarm_functional_test(trainer_collision_replay_test test_collision_replay.cpp)
target_link_libraries(trainer_collision_replay_test PRIVATE trainer_lib)

# algo.threads 2 (collector and learner overlapped) == threads 1 on the chunked-lag schedule.
swarm_functional_test(trainer_overlap_test test_overlap.cpp)
target_link_libraries(trainer_overlap_test PRIVATE trainer_lib nlohmann_json::nlohmann_json)

swarm_unit_test(trainer_unit_tests
  test_layers.cpp test_networks.cpp test_replay.cpp test_optim.cpp test_reward.cpp test_learner.cpp
  test_export.cpp test_config.cpp test_actor_init.cpp test_run_phases.cpp)
target_compile_definitions(trainer_unit_tests PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(trainer_unit_tests PRIVATE trainer_export)

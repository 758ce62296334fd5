swarm_unit_test(trainer_unit_tests
  test_layers.cpp test_networks.cpp test_replay.cpp test_optim.cpp test_reward.cpp test_learner.cpp
  test_export.cpp)
target_link_libraries(trainer_unit_tests PRIVATE trainer_export)

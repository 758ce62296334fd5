# swarm_plot end to end: runs the real binary on synthetic run folders.
swarm_functional_test(tools_swarm_plot_test swarm_plot_test.cpp)
target_link_libraries(tools_swarm_plot_test PRIVATE swarm_plot_lib opencv_imgcodecs opencv_videoio opencv_imgproc)
target_include_directories(tools_swarm_plot_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../unit/tools)
target_compile_definitions(tools_swarm_plot_test PRIVATE SWARM_PLOT_BIN="$<TARGET_FILE:swarm_plot>")
add_dependencies(tools_swarm_plot_test swarm_plot)

# swarm_eval: the batch evaluator, real Simbody, no DDS.
if(TARGET swarm_eval)
  swarm_functional_test(tools_swarm_eval_test swarm_eval_test.cpp)
  target_link_libraries(tools_swarm_eval_test PRIVATE swarm_eval_lib nlohmann_json::nlohmann_json)
  target_compile_definitions(tools_swarm_eval_test PRIVATE SWARM_EVAL_BIN="$<TARGET_FILE:swarm_eval>")
  add_dependencies(tools_swarm_eval_test swarm_eval)
endif()

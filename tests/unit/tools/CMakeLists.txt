# Unit tests of the metrics library and the plots' numeric parts (no DDS, no Simbody).
swarm_unit_test(tools_metrics_test metrics_test.cpp welch_test.cpp)
target_link_libraries(tools_metrics_test PRIVATE swarm_metrics flight_core)
target_include_directories(tools_metrics_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

swarm_unit_test(tools_plot_test plot_math_test.cpp figures_test.cpp)
target_link_libraries(tools_plot_test PRIVATE swarm_plot_lib)
target_include_directories(tools_plot_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(TARGET swarm_eval_stats)
  swarm_unit_test(tools_eval_stats_test eval_stats_test.cpp)
  target_link_libraries(tools_eval_stats_test PRIVATE swarm_eval_stats)
endif()

if(TARGET swarm_view_lib)
  swarm_unit_test(tools_view_test view_test.cpp view_replay_test.cpp)
  target_link_libraries(tools_view_test PRIVATE swarm_view_lib)
  target_compile_definitions(tools_view_test PRIVATE
    SWARM_VIEW_LAYOUT="${PROJECT_SOURCE_DIR}/tools/view/foxglove-layout.json")
endif()

if(TARGET swarm_process)
  swarm_unit_test(tools_child_process_test child_process_test.cpp)
  target_link_libraries(tools_child_process_test PRIVATE swarm_process)
endif()

if(TARGET swarm_run_logic)
  swarm_unit_test(tools_supervisor_test supervisor_test.cpp)
  target_link_libraries(tools_supervisor_test PRIVATE swarm_run_logic)
endif()

# tools/plot: the metrics library (tools/metrics, no DDS, no Simbody; scenarios through
# swarm_scenario) and swarm_plot.
# The metrics sources live in their own folder so swarm_run can link swarm_metrics alone.
set(_metrics_dir ${CMAKE_CURRENT_SOURCE_DIR}/../metrics)
find_package(Boost REQUIRED)  # header-only Boost.Math (students_t) for Welch's t-test

add_library(swarm_metrics STATIC
  ${_metrics_dir}/src/trajectory.cpp
  ${_metrics_dir}/src/run_metrics.cpp
  ${_metrics_dir}/src/welch.cpp
  ${_metrics_dir}/src/formation_geometry.cpp)
target_include_directories(swarm_metrics PUBLIC ${_metrics_dir}/include
  # header-only trajectory.csv reader/writer; the sim library itself (Simbody) is not linked
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../sim/include)
target_link_libraries(swarm_metrics
  # swarm_scenario: the scenario a run flew (sim::Scenario) is the metrics' input;
  # flight_core: frames.hpp constants in the API
  PUBLIC swarm_scenario nlohmann_json::nlohmann_json flight_core
  PRIVATE fmt::fmt Boost::headers)
swarm_warnings(swarm_metrics)

add_library(swarm_plot_lib STATIC
  src/axes.cpp
  src/training_figure.cpp
  src/error_figure.cpp
  src/levels_figure.cpp
  src/trajectory_figure.cpp
  src/run_video.cpp
  src/image_io.cpp)
target_include_directories(swarm_plot_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(swarm_plot_lib
  PUBLIC swarm_metrics opencv_core opencv_imgproc
  PRIVATE opencv_imgcodecs opencv_videoio fmt::fmt)
swarm_warnings(swarm_plot_lib)

add_executable(swarm_plot src/main.cpp)
target_link_libraries(swarm_plot PRIVATE swarm_plot_lib CLI11::CLI11 fmt::fmt)
swarm_warnings(swarm_plot)

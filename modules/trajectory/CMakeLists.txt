# Minimum-snap trajectories, time allocation, feasibility and flatness (pure core), and the
# 20 Hz trajectory module.
add_library(roost_trajectory_core core/trajectory.cc)
target_include_directories(roost_trajectory_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_trajectory_core PUBLIC Eigen3::Eigen roost_math_core)
roost_test(trajectory_core_test SOURCES tests/trajectory_test.cc LIBS roost_trajectory_core)

add_library(roost_trajectory trajectory_module.cc)
target_link_libraries(roost_trajectory PUBLIC roost_runtime roost_trajectory_core roost_estimator_core)

add_library(roost_trajectory_bench bench/trajectory_bench.cc)
target_link_libraries(roost_trajectory_bench PUBLIC roost_trajectory_core benchmark::benchmark)
roost_test(trajectory_module_test SOURCES tests/generator_module_test.cc LIBS roost_trajectory)

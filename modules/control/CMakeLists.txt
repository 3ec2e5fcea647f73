# Cascaded flight control (pure core) and its module adapters.
add_library(roost_control_core core/control.cc)
target_include_directories(roost_control_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_control_core PUBLIC Eigen3::Eigen roost_math_core)
roost_test(control_core_test SOURCES tests/control_test.cc LIBS roost_control_core roost_sim_core)

add_library(roost_control control_modules.cc)
target_link_libraries(roost_control PUBLIC roost_runtime roost_control_core roost_estimator_core)

add_library(roost_control_bench bench/control_bench.cc)
target_link_libraries(roost_control_bench PUBLIC roost_control_core benchmark::benchmark)

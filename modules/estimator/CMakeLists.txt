# The GPS-inertial error-state EKF (paper §III-A): a pure core and its module adapter.
add_library(roost_estimator_core
  core/eskf.cc core/eskf_math.cc core/propagation.cc core/init.cc core/health.cc
  core/aid_sources/gnss.cc core/aid_sources/barometer.cc core/aid_sources/magnetometer.cc
  core/aid_sources/pad.cc core/aid_sources/drag.cc core/aid_sources/flow.cc)
target_include_directories(roost_estimator_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_estimator_core PUBLIC Eigen3::Eigen roost_math_core)

roost_test(estimator_core_test SOURCES tests/jacobian_test.cc tests/filter_test.cc
           LIBS roost_estimator_core roost_sim_core PkgConfig::GEOGRAPHICLIB)

add_library(roost_estimator estimator_module.cc)
target_link_libraries(roost_estimator PUBLIC roost_runtime roost_estimator_core)

add_library(roost_estimator_bench bench/eskf_bench.cc)
target_link_libraries(roost_estimator_bench PUBLIC roost_estimator_core roost_sim_core benchmark::benchmark PkgConfig::GEOGRAPHICLIB)

# The autonomy engine (paper §II, §III-C): master state machine, autopilots, health monitor and
# battery state of charge (pure core), and their module adapters.
add_library(roost_autonomy_core core/autopilots.cc core/battery_monitor.cc core/failure_detector.cc core/health.cc core/machine.cc
  core/master.cc core/mission_manager.cc core/supervisors.cc)
target_include_directories(roost_autonomy_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_autonomy_core PUBLIC Eigen3::Eigen roost_math_core)
roost_test(autonomy_core_test SOURCES tests/autonomy_core_test.cc tests/failure_detector_test.cc
  tests/mission_manager_test.cc LIBS roost_autonomy_core)

add_library(roost_autonomy autonomy_modules.cc pilot_modules.cc)
target_link_libraries(roost_autonomy PUBLIC roost_runtime roost_autonomy_core roost_mission roost_estimator_core)

# The simulated world: pure cores (no runtime includes) and, later, the world module adapters.
add_library(roost_sim_core core/battery.cc core/vehicle.cc core/sensors.cc core/camera.cc)
target_include_directories(roost_sim_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_sim_core PUBLIC Eigen3::Eigen roost_math_core
  apriltag::apriltag apriltag::apriltag-utils)

roost_test(sim_core_test SOURCES tests/battery_test.cc tests/vehicle_test.cc tests/sensors_test.cc
  tests/camera_test.cc LIBS roost_sim_core)

add_library(roost_sim sim_modules.cc faults.cc campaign.cc airframe.cc)
target_link_libraries(roost_sim PUBLIC roost_runtime roost_sim_core)
roost_test(sim_world_test SOURCES tests/world_test.cc tests/faults_test.cc tests/campaign_test.cc tests/airframe_test.cc LIBS roost_sim roost_alloc_counter roost_io roost_link)

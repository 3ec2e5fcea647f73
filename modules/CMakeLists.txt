# One folder per module: core/ (pure library), adapter, README, tests.
add_subdirectory(math)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(hover1d)
add_subdirectory(estimator)
add_subdirectory(trajectory)
add_subdirectory(control)
add_subdirectory(mission)
add_subdirectory(vision)
add_subdirectory(autonomy)
add_subdirectory(calibration)
add_subdirectory(link)
add_subdirectory(mavlink)

# The explicit list of every module type the schedules may name.
add_library(roost_modules registry.cc)
target_link_libraries(roost_modules PUBLIC roost_runtime roost_hover1d roost_sim roost_estimator
  roost_trajectory roost_control roost_mission roost_vision roost_autonomy roost_io roost_link)

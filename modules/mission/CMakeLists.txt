# Mission files: parsing, validation and feasibility (flown by modules/autonomy).
add_library(roost_mission mission_file.cc)
target_link_libraries(roost_mission PUBLIC roost_runtime roost_trajectory_core roost_estimator_core
  yaml-cpp)

roost_test(mission_file_test SOURCES tests/mission_file_test.cc LIBS roost_mission)

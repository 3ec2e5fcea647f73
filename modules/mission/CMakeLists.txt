# Mission files and the sortie sequencer (flies on GPS alone until the autonomy engine exists).
add_library(roost_mission mission_file.cc sortie_module.cc)
target_link_libraries(roost_mission PUBLIC roost_runtime roost_trajectory_core roost_estimator_core
  yaml-cpp PkgConfig::GEOGRAPHICLIB)

roost_test(mission_file_test SOURCES tests/mission_file_test.cc LIBS roost_mission)

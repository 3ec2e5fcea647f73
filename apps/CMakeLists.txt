add_library(roost_app roost/commands.cc roost/log_commands.cc roost/bench_log.cc roost/system_setup.cc
  roost/flight_report.cc roost/sortie_report.cc roost/checkpoint.cc
  roost/bench_vision.cc roost/bench_landing.cc roost/bench_calibration.cc roost/report.cc
  roost/bench_campaign.cc roost/foxglove_export.cc roost/campaign.cc roost/calibrate.cc roost/calibrate_camera.cc roost/base.cc roost/bench_link.cc)
target_link_libraries(roost_app PUBLIC roost_modules roost_link roost_mavlink roost_vision_core roost_calibration_core opencv_imgcodecs roost_runtime roost_logs roost_replay
  CLI11::CLI11 benchmark::benchmark)
target_compile_definitions(roost_app PRIVATE ROOST_BUILD_FLAGS="${ROOST_BUILD_FLAGS}" ROOST_VERSION="${PROJECT_VERSION}")
target_include_directories(roost_app PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(roost_app roost_git_hash)

add_executable(roost roost/main.cc)
# The benchmarks register themselves statically; keep them all in the binary.
target_link_libraries(roost PRIVATE roost_app
  -Wl,--whole-archive roost_runtime_bench roost_estimator_bench roost_control_bench
  roost_trajectory_bench -Wl,--no-whole-archive)
# `build/roost` next to the build root, so the README's commands are short.
set_target_properties(roost PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# Module plugins (runtime/plugin.h) bind to the runtime inside this binary: export its symbols,
# and keep every runtime object in it, so that a plugin finds whatever of the SDK it uses.
set_target_properties(roost PROPERTIES ENABLE_EXPORTS ON)
target_link_libraries(roost PRIVATE -Wl,--whole-archive roost_runtime -Wl,--no-whole-archive)

add_library(roost_app roost/commands.cc roost/system_setup.cc roost/flight_report.cc)
target_link_libraries(roost_app PUBLIC roost_modules roost_runtime CLI11::CLI11
  benchmark::benchmark)

add_executable(roost roost/main.cc)
# The benchmarks register themselves statically; keep them all in the binary.
target_link_libraries(roost PRIVATE roost_app
  -Wl,--whole-archive roost_runtime_bench -Wl,--no-whole-archive)
# `build/roost` next to the build root, so the README's commands are short.
set_target_properties(roost PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The deterministic tick runtime: time, rate groups, reflection, ports, modules, schedules,
# graphs, the input boundary and output sinks, and the lockstep and real-time executors.
add_library(roost_runtime
  data_path.cc
  graph.cc
  io_facility.cc
  let_executor.cc
  module.cc
  plugin.cc
  params.cc
  rate_group.cc
  realtime.cc
  schedule.cc
  stream_endpoint.cc
  system.cc
  wire.cc
)
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/runtime/version.h @ONLY)
target_include_directories(roost_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_runtime PUBLIC Eigen3::Eigen yaml-cpp PkgConfig::XXHASH ${CMAKE_DL_LIBS})

# Test-only: counts heap allocations, so tests can assert that a 1 kHz step() allocates nothing.
add_library(roost_alloc_counter testing/alloc_counter.cc)
target_include_directories(roost_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})

roost_test(runtime_test
  SOURCES tests/rate_group_test.cc tests/reflect_test.cc tests/params_test.cc
          tests/graph_test.cc tests/realtime_test.cc tests/io_facility_test.cc tests/let_test.cc
          tests/stream_endpoint_test.cc
  LIBS roost_runtime roost_alloc_counter)

add_library(roost_runtime_bench bench/scheduler_bench.cc)
target_link_libraries(roost_runtime_bench PUBLIC roost_runtime benchmark::benchmark)
add_executable(runtime_bench bench/bench_main.cc)
target_link_libraries(runtime_bench PRIVATE
  -Wl,--whole-archive roost_runtime_bench -Wl,--no-whole-archive benchmark::benchmark)

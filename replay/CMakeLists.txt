# The replay engine: rebuild from the log, feed inputs at their ticks, compare bit for bit.
add_library(roost_replay replay.cc)
target_link_libraries(roost_replay PUBLIC roost_logs roost_runtime)
target_compile_definitions(roost_replay PRIVATE ROOST_GIT_HASH="${ROOST_GIT_HASH}"
  ROOST_BUILD_FLAGS="${ROOST_BUILD_FLAGS}")

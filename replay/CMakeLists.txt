# The replay engine: rebuild from the log, feed inputs at their ticks, compare bit for bit.
add_library(roost_replay replay.cc)
target_link_libraries(roost_replay PUBLIC roost_logs roost_runtime)
target_compile_definitions(roost_replay PRIVATE ROOST_BUILD_FLAGS="${ROOST_BUILD_FLAGS}")
target_include_directories(roost_replay PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(roost_replay roost_git_hash)

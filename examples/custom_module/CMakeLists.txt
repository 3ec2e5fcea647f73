# A module from outside Roost's tree, built as a plugin against the installed SDK:
#   cmake -S . -B build && cmake --build build
#   ROOST_PLUGIN_PATH=$PWD/build roost sim --schedule wind_stack.yaml --hours 0.1
# (Roost's own build also builds it, from the tree, for its tests.)
cmake_minimum_required(VERSION 3.25)
project(roost_wind_plugin LANGUAGES CXX)

if(NOT TARGET Roost::plugin)
  find_package(Roost REQUIRED)
endif()

# MODULE: a library to dlopen, not to link. The core is its own static library, testable alone.
add_library(roost_wind_core STATIC core/wind_estimator.cc)
target_include_directories(roost_wind_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(roost_wind_core PUBLIC Roost::plugin)
set_target_properties(roost_wind_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(roost_wind MODULE wind_module.cc)
target_link_libraries(roost_wind PRIVATE roost_wind_core Roost::plugin)
# The file name the schedule names: libroost_wind.so.
set_target_properties(roost_wind PROPERTIES PREFIX "lib")

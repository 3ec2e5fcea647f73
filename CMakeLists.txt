cmake_minimum_required(VERSION 3.25)
project(roost VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Determinism (DESIGN.md §3 rule 7): no fast-math, no fused multiply-add contraction, so the
# same source gives the same bits on every x86-64 build of this compiler.
set(ROOST_DETERMINISM_FLAGS -ffp-contract=off -fno-fast-math)
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g")
add_compile_options(-Wall -Wextra ${ROOST_DETERMINISM_FLAGS})
string(REPLACE ";" " " ROOST_BUILD_FLAGS "${CMAKE_CXX_FLAGS_${CMAKE_BUILD_TYPE}};-Wall;-Wextra;${ROOST_DETERMINISM_FLAGS}")

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Dependencies)
include(RoostModule)

enable_testing()
include(GoogleTest)

# Build identity, recorded in every log header (DESIGN.md §3 rule 7): the commit, refreshed at
# every build into generated/roost_git_hash.h (rewritten only when it changes, so only the three
# files that include it recompile after a commit).
add_custom_target(roost_git_hash ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUT=${PROJECT_BINARY_DIR}/generated/roost_git_hash.h -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/GitHash.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/roost_git_hash.h
  COMMENT "git hash")

include_directories(${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(runtime)
add_subdirectory(logs)
add_subdirectory(replay)
add_subdirectory(modules)
add_subdirectory(apps)
add_subdirectory(tests)
include(RoostInstall)
# The plugin example, built from the tree for tests/plugin_test.sh (CI also builds it against
# the installed package).
add_subdirectory(examples/custom_module)

# The build tree finds its data like an installed binary does (runtime/data_path.h):
# build/roost looks in build/share/roost, a link to the source tree.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share)
file(CREATE_LINK ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/share/roost SYMBOLIC)

# The payload link (issue 10): authenticated frames (core/, libsodium only), the onboard and
# base-station SQLite stores, and the two TCP ends.
add_library(roost_link_core core/frame.cc)
target_include_directories(roost_link_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_link_core PUBLIC PkgConfig::SODIUM)

add_library(roost_link stores.cc session.cc onboard_module.cc)
target_link_libraries(roost_link PUBLIC roost_link_core roost_io roost_runtime SQLite::SQLite3)

roost_test(link_frame_test SOURCES tests/link_frame_test.cc LIBS roost_link_core)
roost_test(link_store_test SOURCES tests/link_store_test.cc LIBS roost_link)
roost_test(link_driver_test SOURCES tests/link_driver_test.cc LIBS roost_link)

# libFuzzer target for the frame parser (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DROOST_FUZZ=ON
option(ROOST_FUZZ "build the libFuzzer target of the link's frame parser" OFF)
if(ROOST_FUZZ)
  add_executable(link_frame_fuzz tests/link_frame_fuzz.cc)
  target_link_libraries(link_frame_fuzz PRIVATE roost_link_core)
  target_compile_options(link_frame_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(link_frame_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

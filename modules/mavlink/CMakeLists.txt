# MAVLink 2 (issue 21, [onboard]): the codec (core/: messages written from the official
# definitions, framing, CRC_EXTRA, signing, a parser that counts what it drops; libsodium only).
add_library(roost_mavlink_core core/codec.cc core/hil.cc)
target_include_directories(roost_mavlink_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_mavlink_core PUBLIC PkgConfig::SODIUM Eigen3::Eigen roost_math_core)

# The HIL link (hil_link.h): one end of the two-process boundary, stack or world side.
add_library(roost_mavlink hil_link.cc)
target_link_libraries(roost_mavlink PUBLIC roost_mavlink_core roost_runtime roost_io)

roost_test(mavlink_codec_test SOURCES tests/codec_test.cc tests/hil_test.cc LIBS roost_mavlink_core)

# The C++ side of the interoperability test against node-mavlink (tests/interop/).
add_executable(mavlink_tool tests/mavlink_tool.cc)
target_link_libraries(mavlink_tool PRIVATE roost_mavlink_core)
add_test(NAME mavlink_interop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/interop/interop_test.sh
         $<TARGET_FILE:mavlink_tool>)
set_tests_properties(mavlink_interop PROPERTIES LABELS conformance)

if(ROOST_FUZZ)
  add_executable(mavlink_fuzz tests/mavlink_fuzz.cc)
  target_link_libraries(mavlink_fuzz PRIVATE roost_mavlink_core)
  target_compile_options(mavlink_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(mavlink_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()

# roost_test(NAME src... LIBS lib... [LABELS l...])
# One GoogleTest executable, discovered by ctest.
function(roost_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  set(_labels ${ARG_LABELS})
  if(NOT _labels)
    set(_labels unit)
  endif()
  # TIMEOUT: a hung test fails by name in 10 min (the slowest takes about 30 s) instead of
  # holding CI until its limit.
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES LABELS "${_labels}" TIMEOUT 600 DISCOVERY_TIMEOUT 60)
endfunction()

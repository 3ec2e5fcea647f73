add_library(roost_hover1d_core core/hover1d.cc)
target_link_libraries(roost_hover1d_core PUBLIC roost_math_core)
target_include_directories(roost_hover1d_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)

add_library(roost_hover1d hover1d_modules.cc)
target_link_libraries(roost_hover1d PUBLIC roost_runtime roost_hover1d_core)

roost_test(hover1d_core_test SOURCES tests/hover1d_core_test.cc LIBS roost_hover1d_core)
roost_test(hover1d_modules_test SOURCES tests/hover1d_modules_test.cc
           LIBS roost_hover1d roost_alloc_counter)

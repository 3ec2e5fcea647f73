# Install rules (GNUInstallDirs) and the Debian package (CPack).
#
#   bin/roost                       the command (exports its symbols: plugins bind to it)
#   share/roost/                    schedules/, config/, apps/report/, logs/proto/, examples/
#   include/roost/                  runtime/, logs/, replay/, modules/ headers ("runtime/graph.h")
#   lib/libroost_*.a                the runtime's and modules' libraries
#   lib/cmake/Roost/                RoostConfig.cmake: find_package(Roost) gives Roost::runtime,
#                                   Roost::sim, … and Roost::plugin (for module plugins)
#
# Components: "runtime" (the command and its data) and "dev" (headers, libraries, CMake files);
# `cpack -G DEB` makes one package of each: roost and roost-dev.
include(CMakePackageConfigHelpers)

install(TARGETS roost RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/schedules ${PROJECT_SOURCE_DIR}/config
        DESTINATION ${CMAKE_INSTALL_DATADIR}/roost COMPONENT runtime)
# The vehicle computer's service unit (copied to /etc/systemd/system by whoever installs it).
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/roost-stack.service
        DESTINATION ${CMAKE_INSTALL_DATADIR}/roost/systemd COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/apps/report/report.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/roost/apps/report COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/logs/proto DESTINATION ${CMAKE_INSTALL_DATADIR}/roost/logs
        COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples DESTINATION ${CMAKE_INSTALL_DATADIR}/roost
        COMPONENT dev PATTERN "build" EXCLUDE)

# Headers, keeping the tree's layout so that "modules/sim/core/vehicle.h" resolves as in-tree.
foreach(dir runtime logs replay modules)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roost
          COMPONENT dev FILES_MATCHING PATTERN "*.h"
          PATTERN "tests" EXCLUDE PATTERN "bench" EXCLUDE PATTERN "testing" EXCLUDE)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/runtime/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/roost/runtime COMPONENT dev)

set(ROOST_EXPORTED_LIBRARIES
  roost_runtime roost_logs roost_replay roost_modules
  roost_hover1d_core roost_hover1d roost_sim_core roost_sim roost_estimator_core roost_estimator
  roost_math_core roost_trajectory_core roost_trajectory roost_control_core roost_control roost_mission
  roost_vision_core roost_vision roost_autonomy_core roost_autonomy roost_calibration_core
  roost_io roost_link_core roost_link roost_mavlink_core)
foreach(lib IN LISTS ROOST_EXPORTED_LIBRARIES)
  string(REGEX REPLACE "^roost_" "" short ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${short})
endforeach()

# Roost::plugin: what a plugin compiles with. Headers and the determinism flags only: a plugin
# links none of Roost's libraries, because the roost binary that loads it provides them.
add_library(roost_plugin_sdk INTERFACE)
set_target_properties(roost_plugin_sdk PROPERTIES EXPORT_NAME plugin)
target_include_directories(roost_plugin_sdk INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(roost_plugin_sdk INTERFACE Eigen3::Eigen yaml-cpp)
target_compile_options(roost_plugin_sdk INTERFACE ${ROOST_DETERMINISM_FLAGS})
target_compile_features(roost_plugin_sdk INTERFACE cxx_std_20)
add_library(Roost::plugin ALIAS roost_plugin_sdk)

install(TARGETS ${ROOST_EXPORTED_LIBRARIES} roost_plugin_sdk EXPORT RoostTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(EXPORT RoostTargets NAMESPACE Roost:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Roost
        COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/RoostConfig.cmake.in
  ${PROJECT_BINARY_DIR}/RoostConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Roost)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/RoostConfigVersion.cmake
  COMPATIBILITY ExactVersion)  # plugins are refused across versions (runtime/plugin.h)
install(FILES ${PROJECT_BINARY_DIR}/RoostConfig.cmake ${PROJECT_BINARY_DIR}/RoostConfigVersion.cmake
        ${PROJECT_SOURCE_DIR}/cmake/RoostDependencies.cmake ${PROJECT_SOURCE_DIR}/cmake/FindOpenCV.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Roost COMPONENT dev)

# Debian packages. Depends of `roost` come from the binary's shared libraries (dpkg-shlibdeps);
# `roost-dev` depends on the -dev packages whose headers and CMake files the SDK's targets name.
set(CPACK_PACKAGE_NAME roost)
set(CPACK_PACKAGE_VENDOR "Roost")
set(CPACK_PACKAGE_CONTACT "Roost developers <roost@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Deterministic autonomy for a recharging rotorcraft, with its simulator")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME roost)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
# `roost report` runs report.py with Debian's python3 and matplotlib and draws with graphviz.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "python3-matplotlib, python3-numpy, graphviz")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME roost-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
  "roost (= ${PROJECT_VERSION}), cmake, g++, pkg-config, libeigen3-dev, libceres-dev, libopencv-core-dev, libopencv-imgproc-dev, libopencv-calib3d-dev, libopencv-imgcodecs-dev, libapriltag-dev, libgeographiclib-dev, libprotobuf-dev, libzstd-dev, zlib1g-dev, libxxhash-dev, libsqlite3-dev, libyaml-cpp-dev, libsodium-dev")
include(CPack)

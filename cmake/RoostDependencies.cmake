# The third-party libraries Roost's libraries link, from Debian packages (scripts/setup.sh).
# Included by the build (cmake/Dependencies.cmake) and by an installed RoostConfig.cmake, so a
# module built against the SDK finds the same ones.
find_package(Eigen3 3.3 NO_MODULE REQUIRED)
find_package(OpenCV COMPONENTS core imgproc calib3d imgcodecs REQUIRED)  # FindOpenCV.cmake, beside this
find_package(apriltag REQUIRED)
find_package(Protobuf REQUIRED)
find_package(Ceres REQUIRED)
# Debian's CeresTargets names the static libceres.a. Its Eigen template instances, compiled with
# Debian's flags, then come first at link time for the whole binary, the stack included: on
# aarch64 the gemv and GEBP kernels with fused multiply-adds, which the stack's own unfused
# instances (cmake/aarch64/) lost to, and the trajectory's plan differed by an ulp (issue 22).
# There, link the shared library, whose instances stay inside it.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  get_target_property(_roost_ceres_a Ceres::ceres IMPORTED_LOCATION_RELEASE)
  string(REGEX REPLACE "\\.a$" ".so" _roost_ceres_so "${_roost_ceres_a}")
  if(EXISTS "${_roost_ceres_so}")
    set_target_properties(Ceres::ceres PROPERTIES IMPORTED_LOCATION_RELEASE "${_roost_ceres_so}")
  endif()
endif()
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)

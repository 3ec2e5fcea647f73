# The third-party libraries Roost's libraries link, from Debian packages (scripts/setup.sh).
# Included by the build (cmake/Dependencies.cmake) and by an installed RoostConfig.cmake, so a
# module built against the SDK finds the same ones.
find_package(Eigen3 3.3 NO_MODULE REQUIRED)
find_package(OpenCV COMPONENTS core imgproc calib3d imgcodecs REQUIRED)  # FindOpenCV.cmake, beside this
find_package(apriltag REQUIRED)
find_package(Protobuf REQUIRED)
find_package(Ceres REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)

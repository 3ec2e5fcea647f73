# Every third-party dependency, found once, from Debian packages installed by scripts/setup.sh:
# what the libraries link (RoostDependencies.cmake, installed with the SDK), then what only the
# build's tools, tests and benchmarks need.
include(RoostDependencies)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)

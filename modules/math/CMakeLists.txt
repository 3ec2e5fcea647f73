# Deterministic elementary functions (issue 22): the same bits on every CPU and compiler.
add_library(roost_math_core core/dmath.cc core/geodesy.cc)
target_include_directories(roost_math_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_math_core PUBLIC Eigen3::Eigen)
roost_test(geodesy_test SOURCES tests/geodesy_test.cc LIBS roost_math_core PkgConfig::GEOGRAPHICLIB)
# The bits of the Eigen kernels the modules use, pinned for every build replay crosses.
roost_test(eigen_bits_test SOURCES tests/eigen_bits_test.cc LIBS roost_math_core)

# Against MPFR (Debian's libmpfr-dev, a test-only dependency).
find_library(MPFR_LIBRARY mpfr REQUIRED)
find_path(MPFR_INCLUDE_DIR mpfr.h REQUIRED)
roost_test(dmath_test SOURCES tests/dmath_test.cc LIBS roost_math_core ${MPFR_LIBRARY})
target_include_directories(dmath_test PRIVATE ${MPFR_INCLUDE_DIR})

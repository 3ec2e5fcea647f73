# Cross build for 64-bit Arm (issue 22, item 4): Debian's aarch64-linux-gnu gcc 12
# (crossbuild-essential-arm64) against a sysroot of Debian's arm64 packages made by
# scripts/aarch64_sysroot.sh. The host's protoc generates the code (the same protobuf version as
# the sysroot's library); everything else comes from the sysroot.
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-toolchain.cmake \
#         [-DROOST_ARM64_SYSROOT=/opt/roost-arm64-sysroot]
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
if(NOT ROOST_ARM64_SYSROOT AND DEFINED ENV{ROOST_ARM64_SYSROOT})
  set(ROOST_ARM64_SYSROOT $ENV{ROOST_ARM64_SYSROOT})
endif()
if(NOT ROOST_ARM64_SYSROOT)
  set(ROOST_ARM64_SYSROOT /opt/roost-arm64-sysroot)
endif()
# The compiler checks run in try_compile projects, which see only what is listed here: without
# it they probe the default sysroot, and the real one's /usr/include is then not recognised as
# implicit (an -isystem before the C++ headers breaks <filesystem>).
set(CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ROOST_ARM64_SYSROOT)
set(CMAKE_SYSROOT ${ROOST_ARM64_SYSROOT})
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc-12)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++-12)
set(CMAKE_FIND_ROOT_PATH ${ROOST_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(Protobuf_PROTOC_EXECUTABLE /usr/bin/protoc CACHE FILEPATH "host protoc")
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${ROOST_ARM64_SYSROOT})
set(ENV{PKG_CONFIG_LIBDIR} ${ROOST_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${ROOST_ARM64_SYSROOT}/usr/share/pkgconfig)
# Eigen's NEON kernels call fused multiply-adds by name, and block products differently from
# SSE2: make them round and block as on x86-64 (the two headers say how).
set(CMAKE_CXX_FLAGS_INIT "-U__ARM_FEATURE_FMA -idirafter ${CMAKE_CURRENT_LIST_DIR}/aarch64 -include roost_aarch64_unfused.h")
# Tests and benches built for the target run under qemu-aarch64 -L SYSROOT.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;${ROOST_ARM64_SYSROOT})

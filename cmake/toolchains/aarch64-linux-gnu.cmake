# Cross-build for aarch64 (Cortex-A53/A72 class ECU boards running Debian) on a Debian amd64 build machine.
#
# Compiler: Debian's cross toolchain (g++-aarch64-linux-gnu, crossbuild-essential-arm64), built with
# --with-sysroot=/ and multiarch, so the "sysroot" is Debian's multiarch layout on this machine:
#   /usr/aarch64-linux-gnu/{include,lib}   the cross toolchain's own libc and libstdc++ (libc6-dev-arm64-cross, ...)
#   /usr/include/aarch64-linux-gnu,
#   /usr/lib/aarch64-linux-gnu             the :arm64 development packages (dpkg --add-architecture arm64;
#                                          libgtest-dev:arm64, libtomlplusplus-dev:arm64, libsystemd-dev:arm64, ...)
#   /usr/include, /usr/share               architecture-independent headers and CMake configs (Eigen, CLI11)
# CMake picks the multiarch directories up through CMAKE_LIBRARY_ARCHITECTURE, which it reads off the compiler.
#
# Tests and discovery run the aarch64 binaries on this machine under qemu-user (Debian qemu-user-static). Their run-time
# root is the multiarch one, not the cross toolchain's: the loader /lib/ld-linux-aarch64.so.1 and the libraries in
# /lib/aarch64-linux-gnu come from libc6:arm64, libstdc++6:arm64, ... (pulled in by the :arm64 development
# packages), the same packages a Debian arm64 board runs. qemu's -L /usr/aarch64-linux-gnu would point it at the
# cross toolchain's libc instead, and under qemu 7.2 that prefix deadlocks every pthread_create (a two-line
# std::thread program hangs with it and runs in 0.25 s without). Code generators (latctl-bootstrap) never run under
# the emulator: cmake/HostTools.cmake builds them for the build machine.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(LATCTL_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${LATCTL_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${LATCTL_CROSS_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${LATCTL_CROSS_TRIPLE})
set(PKG_CONFIG_EXECUTABLE ${LATCTL_CROSS_TRIPLE}-pkg-config CACHE FILEPATH "pkg-config for the target")

# The aarch64 preset sets the emulator explicitly; this is the default for other uses of the toolchain file.
if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
  find_program(LATCTL_QEMU_AARCH64 qemu-aarch64-static)
  if(LATCTL_QEMU_AARCH64)
    set(CMAKE_CROSSCOMPILING_EMULATOR ${LATCTL_QEMU_AARCH64})
  endif()
endif()

# Programs (python3, qemu) are the build machine's. Libraries and package configs are found in the multiarch
# directories of the target only: CMake searches lib/aarch64-linux-gnu, never lib/x86_64-linux-gnu, and an amd64
# object that slipped through would stop the link ("file in wrong format").

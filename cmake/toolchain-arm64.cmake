# SPDX-License-Identifier: MIT
# Cross build for arm64 (aarch64) with Debian's cross compilers against the arm64
# sysroot of scripts/cross.sh (Debian 12's arm64 packages, unpacked):
#
#   cmake -S . -B build-arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-arm64.cmake \
#         -DTILT_SYSROOT=$(bash scripts/cross.sh sysroot)
#
# Tests run through qemu-user (CMAKE_CROSSCOMPILING_EMULATOR), with the sysroot
# as its -L root: there it finds the arm64 loader and libraries.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

set(TILT_SYSROOT /var/cache/tilt/cross/sysroot-arm64 CACHE PATH
    "arm64 root holding the -dev packages (scripts/cross.sh sysroot)")
if(NOT EXISTS ${TILT_SYSROOT}/usr/lib/aarch64-linux-gnu)
  message(FATAL_ERROR "TILT_SYSROOT=${TILT_SYSROOT} is no arm64 sysroot: run scripts/cross.sh sysroot")
endif()
# The try_compile projects of the checks get the same sysroot.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES TILT_SYSROOT)

set(CMAKE_SYSROOT ${TILT_SYSROOT})
set(CMAKE_FIND_ROOT_PATH ${TILT_SYSROOT})
# Programs (scdoc, bash) are the host's; everything linked or included is arm64.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config: only the sysroot's .pc files, their paths inside the sysroot.
set(ENV{PKG_CONFIG_LIBDIR}
    ${TILT_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${TILT_SYSROOT}/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${TILT_SYSROOT})

set(CMAKE_CROSSCOMPILING_EMULATOR /usr/bin/qemu-aarch64-static;-L;${TILT_SYSROOT})

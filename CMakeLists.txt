# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(tilt VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings on, and clean: the build fails on a new warning.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
                    -Wformat=2 -Werror)
include(cmake/sanitizers.cmake)

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(LIBIIO REQUIRED IMPORTED_TARGET libiio>=0.24)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd>=252)
pkg_check_modules(LIBGPIODCXX REQUIRED IMPORTED_TARGET libgpiodcxx>=1.6)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

# The package build (debian/rules) turns the tests off when DEB_BUILD_OPTIONS has nocheck.
option(BUILD_TESTING "Build the tests" ON)
# make bench's programs (tests/bench); the sanitized build leaves them out.
option(TILT_BENCH "Build the benchmarks" ON)
enable_testing()

add_subdirectory(libtilt)
add_subdirectory(daemon)
add_subdirectory(systemd)
add_subdirectory(udev)
include(tests/cross/test_commands.cmake)
add_subdirectory(docs/man)
add_subdirectory(completion)
add_subdirectory(examples)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

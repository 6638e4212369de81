# SPDX-License-Identifier: MIT
# tilt_consumer through the installed CMake package (find_package(tilt)).
cmake_minimum_required(VERSION 3.25)
project(tilt_consumer LANGUAGES CXX)
find_package(tilt 0.1 REQUIRED)
add_executable(tilt_consumer tilt_consumer.cpp)
target_link_libraries(tilt_consumer PRIVATE tilt::tilt)

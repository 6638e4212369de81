# SPDX-License-Identifier: MIT
# One source file per concept; new files are picked up on the next configure.
file(GLOB TILT_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/backends/*.cpp)
add_library(tilt STATIC ${TILT_SOURCES})
target_include_directories(tilt PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# libiio is dlopen()ed by the iio backend when it is used (see backends/iio.cpp):
# only its header at build time, so dummy and replay runs never map its libraries.
target_include_directories(tilt PRIVATE ${LIBIIO_INCLUDE_DIRS})
target_link_libraries(tilt PUBLIC nlohmann_json::nlohmann_json
                           PRIVATE ZLIB::ZLIB Threads::Threads ${CMAKE_DL_LIBS})
set_target_properties(tilt PROPERTIES POSITION_INDEPENDENT_CODE ON)

# For programs built against an installed libtilt (libtilt-dev): the static
# library, its headers, tilt.pc and the CMake package tilt::tilt.
include(${PROJECT_SOURCE_DIR}/cmake/tilt_package.cmake)

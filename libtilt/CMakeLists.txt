# SPDX-License-Identifier: MIT
# One source file per concept; new files are picked up on the next configure.
file(GLOB TILT_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/backends/*.cpp)
add_library(tilt STATIC ${TILT_SOURCES})
target_include_directories(tilt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# libiio is dlopen()ed by the iio backend when it is used (see backends/iio.cpp):
# only its header at build time, so dummy and replay runs never map its libraries.
target_include_directories(tilt PRIVATE ${LIBIIO_INCLUDE_DIRS})
target_link_libraries(tilt PUBLIC nlohmann_json::nlohmann_json
                           PRIVATE ZLIB::ZLIB Threads::Threads ${CMAKE_DL_LIBS})
set_target_properties(tilt PROPERTIES POSITION_INDEPENDENT_CODE ON)

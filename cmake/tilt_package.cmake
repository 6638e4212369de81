# SPDX-License-Identifier: MIT
# Installs libtilt for other programs: the static library (PIC), the public
# headers, a pkg-config file (tilt.pc) and a CMake package (find_package(tilt),
# target tilt::tilt). Included from libtilt/CMakeLists.txt, where target tilt is.
include(CMakePackageConfigHelpers)

set(TILT_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/tilt)
# The public headers are C++20: a consumer of tilt::tilt compiles as C++20 too.
target_compile_features(tilt PUBLIC cxx_std_20)
set(TILT_PC_DL "")
foreach(lib IN LISTS CMAKE_DL_LIBS)
  string(APPEND TILT_PC_DL " -l${lib}")
endforeach()
string(STRIP "${TILT_PC_DL}" TILT_PC_DL)

install(TARGETS tilt EXPORT tiltTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/libtilt/include/tilt
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tiltTargets NAMESPACE tilt:: DESTINATION ${TILT_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tiltConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/tiltConfig.cmake
                              INSTALL_DESTINATION ${TILT_CMAKEDIR})
# 0.x: a new minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tiltConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tiltConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/tiltConfigVersion.cmake
        DESTINATION ${TILT_CMAKEDIR})

configure_file(${PROJECT_SOURCE_DIR}/cmake/tilt.pc.in ${CMAKE_CURRENT_BINARY_DIR}/tilt.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tilt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

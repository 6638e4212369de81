# SPDX-License-Identifier: MIT
file(GLOB TILTCTL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tiltctl/*.cpp)
add_executable(tiltctl ${TILTCTL_SOURCES})
target_link_libraries(tiltctl PRIVATE tilt CLI11::CLI11 PkgConfig::LIBSYSTEMD)
# The D-Bus API both sides share: names, errors, the property table.
target_include_directories(tiltctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
install(TARGETS tiltctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# What tiltd and tilt-mqtt share beside the API header: the property values, the
# publish policy (rate of change, deadbands) and the sd-bus/sd-event owners.
add_library(tilt1_common STATIC common/property_values.cpp common/publish_policy.cpp)
target_include_directories(tilt1_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(tilt1_common PUBLIC tilt PkgConfig::LIBSYSTEMD)
# The INI dialect and value readers of tiltd.conf and tilt-mqtt.conf.
add_library(tilt_config STATIC common/config_values.cpp)
target_include_directories(tilt_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(tilt_config PUBLIC PkgConfig::INIH)

file(GLOB TILTD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tiltd/*.cpp)
if(TILTD_SOURCES)
  # tiltd's logic lives in a library so the unit tests link the same code.
  list(FILTER TILTD_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
  add_library(tiltd_core STATIC ${TILTD_SOURCES})
  target_include_directories(tiltd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tiltd
                             ${CMAKE_CURRENT_SOURCE_DIR}/common)
  target_link_libraries(tiltd_core PUBLIC tilt tilt1_common tilt_config CLI11::CLI11
                        PkgConfig::LIBSYSTEMD PkgConfig::LIBGPIODCXX PkgConfig::INIH)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tiltd/main.cpp)
    add_executable(tiltd ${CMAKE_CURRENT_SOURCE_DIR}/tiltd/main.cpp)
    target_link_libraries(tiltd PRIVATE tiltd_core)
    install(TARGETS tiltd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
  endif()
endif()
add_subdirectory(tilt-mqtt)
install(FILES org.tiltd.Tilt1.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/dbus-1/interfaces)

# SPDX-License-Identifier: MIT
# tilt-mqtt: tiltd's readings from the bus to an MQTT broker (libmosquitto).
# Built when libmosquitto-dev is there (TILT_MQTT=AUTO), always (ON: make
# test-mqtt, which installs it) or never (OFF). A gateway option, not the core:
# a device, its cross build or its packages need no MQTT library (README,
# Dependencies).
set(TILT_MQTT AUTO CACHE STRING "Build tilt-mqtt: AUTO (when libmosquitto is found), ON, OFF")
set_property(CACHE TILT_MQTT PROPERTY STRINGS AUTO ON OFF)
if(TILT_MQTT STREQUAL "OFF")
  return()
elseif(TILT_MQTT STREQUAL "ON")
  pkg_check_modules(LIBMOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto>=2.0)
else()
  pkg_check_modules(LIBMOSQUITTO IMPORTED_TARGET libmosquitto>=2.0)
  if(NOT LIBMOSQUITTO_FOUND)
    message(STATUS "tilt-mqtt: not built (no libmosquitto-dev; make test-mqtt installs it)")
    return()
  endif()
endif()

# Everything but main in a library, so the unit tests (test_mqtt) link the same code.
file(GLOB TILT_MQTT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER TILT_MQTT_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(tilt_mqtt_core STATIC ${TILT_MQTT_SOURCES})
target_include_directories(tilt_mqtt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tilt_mqtt_core PUBLIC tilt tilt1_common tilt_config PkgConfig::LIBMOSQUITTO
                      PkgConfig::INIH PkgConfig::LIBSYSTEMD nlohmann_json::nlohmann_json)

add_executable(tilt-mqtt main.cpp)
target_link_libraries(tilt-mqtt PRIVATE tilt_mqtt_core CLI11::CLI11)
install(TARGETS tilt-mqtt RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
# Its unit and example settings are installed by systemd/CMakeLists.txt.

# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# The tests' own code needs neither -O2 nor full debug information: at -O1 with
# line tables only (what a backtrace needs) a test file compiles in about 60 %
# of the CPU time. The code under test, libtilt and the daemon, keeps the build's
# flags; a sanitizer or fuzz build (-O1 -g1 already) and Debian's build type are
# unchanged.
set(TILT_TEST_COMPILE_OPTIONS "$<$<CONFIG:RelWithDebInfo>:-O1;-g1>")

# One test binary per tests/unit/<name>_test.cpp: test_<name>.
file(GLOB UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
foreach(src ${UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_test$" "" name ${name})
  add_executable(test_${name} ${src})
  target_compile_options(test_${name} PRIVATE ${TILT_TEST_COMPILE_OPTIONS})
  target_link_libraries(test_${name} PRIVATE tilt GTest::gtest GTest::gmock GTest::gtest_main)
  if(TARGET tiltd_core)
    target_link_libraries(test_${name} PRIVATE tiltd_core)
  endif()
  target_compile_definitions(test_${name} PRIVATE TILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 30)
endforeach()

# tilt-mqtt's unit tests, one binary: tests/unit/test_mqtt_*.cpp.
file(GLOB MQTT_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_mqtt_*.cpp)
if(MQTT_UNIT_TESTS AND TARGET tilt_mqtt_core)
  add_executable(test_mqtt ${MQTT_UNIT_TESTS})
  target_compile_options(test_mqtt PRIVATE ${TILT_TEST_COMPILE_OPTIONS})
  target_link_libraries(test_mqtt PRIVATE tilt_mqtt_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_mqtt PRIVATE TILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(test_mqtt DISCOVERY_TIMEOUT 30)
endif()

# The fuzz harnesses; in every build their corpora and found crashers are replayed.
add_subdirectory(fuzz)

# The iio backend against a fake libiio (its own binary: it links the fake).
add_subdirectory(fake_iio)

if(TILT_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dbus/CMakeLists.txt)
  add_subdirectory(dbus)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report/CMakeLists.txt)
  add_subdirectory(report)
endif()

# The load generator of tests/reliability/load_test.sh: a test tool, no test itself.
add_executable(load_client reliability/load_client.cpp)
target_link_libraries(load_client PRIVATE PkgConfig::LIBSYSTEMD)

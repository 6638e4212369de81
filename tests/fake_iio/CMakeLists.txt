# SPDX-License-Identifier: MIT
# The fake libiio (see fake_iio.hpp) and the host test of the iio backend's read
# path against it. The library answers to libiio's soname, libiio.so.0: linked
# into test_iio_read, it is what the backend's dlopen("libiio.so.0") finds.
add_library(fake_iio SHARED fake_iio.cpp)
target_include_directories(fake_iio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${LIBIIO_INCLUDE_DIRS})
set_target_properties(fake_iio PROPERTIES
  OUTPUT_NAME iio
  VERSION 0
  SOVERSION 0
  # Its own directory, so nothing else in the build picks it up as libiio.
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib)

add_executable(test_iio_read iio_read_test.cpp)
target_link_libraries(test_iio_read PRIVATE tilt fake_iio Threads::Threads
                      GTest::gtest GTest::gmock GTest::gtest_main)
# A hang in the refill thread's start or stop fails the test instead of the suite.
gtest_discover_tests(test_iio_read DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

# SPDX-License-Identifier: MIT
# Instrumented builds, each in a build directory of its own (the plain build is
# untouched when both options are off, the default).
#
#   -DTILT_SANITIZE=ON  AddressSanitizer + UndefinedBehaviorSanitizer, any error
#                       fatal (make test-sanitize: the unit and D-Bus tests)
#   -DTILT_FUZZ=ON      clang only: the same sanitizers plus libFuzzer's coverage
#                       instrumentation; the harnesses of tests/fuzz (make fuzz)
option(TILT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(TILT_FUZZ "Build the libFuzzer harnesses (clang), sanitized" OFF)

if(TILT_SANITIZE OR TILT_FUZZ)
  set(TILT_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
                           -fno-omit-frame-pointer)
  add_compile_options(${TILT_SANITIZER_FLAGS})
  add_link_options(${TILT_SANITIZER_FLAGS})
  # gcc 12's ASan instrumentation makes -Wmaybe-uninitialized report libstdc++'s
  # own std::function inside <regex> (tests/unit/tiltd_sensor_link_test.cpp), a
  # false positive that -Werror turns into a failed build; the plain build keeps
  # the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

# The sanitized test build (make test-sanitize, in make test): -O1 and line
# tables only, as ASan's own documentation suggests — reports keep their file and
# line, and the build costs far less than -O2 -g.
if(TILT_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
endif()

if(TILT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TILT_FUZZ needs clang (CXX=clang++ CC=clang): libFuzzer is clang's")
  endif()
  # Coverage instrumentation everywhere; only the harnesses link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
  # The gcc build gates warnings (-Werror); clang's extra ones are printed here
  # but do not stop the fuzzing.
  add_compile_options(-Wno-error)
endif()

# SPDX-License-Identifier: MIT
# One harness per parser of outside input: tests/fuzz/<name>_fuzz.cpp defines
# LLVMFuzzerTestOneInput. With TILT_FUZZ each is a libFuzzer binary fuzz_<name>
# (target `fuzzers`, run by scripts/fuzz.sh). In every build the same entry point
# is linked to replay_main.cpp and CTest feeds it the seed corpus and every input
# a fuzzer ever crashed on (corpus/<name>/, regressions/<name>/).
file(GLOB FUZZ_HARNESSES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
if(TILT_FUZZ)
  add_custom_target(fuzzers)
endif()
foreach(src ${FUZZ_HARNESSES})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${name})
  set(libs tilt)
  # The harnesses of tiltd's own parsers link the daemon's code.
  if(name MATCHES "^(config|dbus_arguments)$")
    if(NOT TARGET tiltd_core)
      continue()
    endif()
    list(APPEND libs tiltd_core)
  endif()

  if(TILT_FUZZ)
    add_executable(fuzz_${name} EXCLUDE_FROM_ALL ${src})
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${name})
  endif()

  add_executable(fuzz_replay_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${libs})
  add_test(NAME fuzz_regressions_${name}
           COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
endforeach()

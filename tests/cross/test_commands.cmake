# SPDX-License-Identifier: MIT
# TILTCTL_TEST_COMMAND: tiltctl as the test scripts run it (tests/cli, tests/report,
# the man page and completion checks). Natively the binary itself. Cross-compiled,
# CTest puts CMAKE_CROSSCOMPILING_EMULATOR only before a test's own executable, not
# before one a script starts, so the scripts get a wrapper that runs tiltctl
# through the emulator, named tiltctl in a directory of its own (completion.sh puts
# that directory on PATH and the completion runs "tiltctl --help").
if(CMAKE_CROSSCOMPILING_EMULATOR)
  set(TILTCTL_TEST_COMMAND ${CMAKE_BINARY_DIR}/emulated/tiltctl)
  set(emulator "")
  foreach(word IN LISTS CMAKE_CROSSCOMPILING_EMULATOR)
    string(APPEND emulator "'${word}' ")
  endforeach()
  file(GENERATE OUTPUT ${TILTCTL_TEST_COMMAND}
       CONTENT "#!/bin/sh\nexec ${emulator}'$<TARGET_FILE:tiltctl>' \"$@\"\n"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                        WORLD_READ WORLD_EXECUTE)
  unset(emulator)
else()
  set(TILTCTL_TEST_COMMAND $<TARGET_FILE:tiltctl>)
endif()

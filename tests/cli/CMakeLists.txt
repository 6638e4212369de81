# SPDX-License-Identifier: MIT
# tiltctl's offline subcommands end to end: each case of offline_cli.sh is a test.
foreach(case budget budget_errors simulate simulate_errors calibrate calibrate_errors
             replay replay_errors replay_track_state)
  add_test(NAME cli_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/offline_cli.sh ${TILTCTL_TEST_COMMAND} ${case})
  set_tests_properties(cli_${case} PROPERTIES LABELS cli TIMEOUT 120)
endforeach()

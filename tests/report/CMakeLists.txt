# SPDX-License-Identifier: MIT
# tiltctl report on files (the browser test is make test-report: it needs Chromium).
foreach(case report report_escaping report_errors)
  add_test(NAME cli_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_cli.sh ${TILTCTL_TEST_COMMAND} ${case})
  set_tests_properties(cli_${case} PROPERTIES LABELS cli TIMEOUT 300)
endforeach()

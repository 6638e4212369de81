# SPDX-License-Identifier: MIT
# bash completion for tiltctl, where bash-completion looks for it.
install(FILES tiltctl.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME tiltctl)
add_test(NAME bash_completion
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/completion.sh
                 ${CMAKE_CURRENT_SOURCE_DIR}/tiltctl.bash ${TILTCTL_TEST_COMMAND})
set_tests_properties(bash_completion PROPERTIES LABELS cli TIMEOUT 120)

# SPDX-License-Identifier: MIT
# The man pages, generated from their scdoc sources at build time.
find_program(SCDOC scdoc REQUIRED)
set(MAN_PAGES tiltd.8 tiltctl.1 tiltd.conf.5)
if(TARGET tilt-mqtt)
  list(APPEND MAN_PAGES tilt-mqtt.8)
endif()
set(MAN_OUTPUTS)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/man)
foreach(page ${MAN_PAGES})
  string(REGEX MATCH "[0-9]$" section ${page})
  set(out ${CMAKE_BINARY_DIR}/man/${page})
  add_custom_command(OUTPUT ${out}
                     COMMAND sh -c "\"$0\" < \"$1\" > \"$2\"" ${SCDOC}
                             ${CMAKE_CURRENT_SOURCE_DIR}/${page}.scd ${out}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${page}.scd
                     COMMENT "scdoc ${page}" VERBATIM)
  list(APPEND MAN_OUTPUTS ${out})
  install(FILES ${out} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
endforeach()
add_custom_target(man ALL DEPENDS ${MAN_OUTPUTS})

add_test(NAME man_pages
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/man_pages.sh ${CMAKE_BINARY_DIR}/man
                 ${TILTCTL_TEST_COMMAND} ${MAN_PAGES})
set_tests_properties(man_pages PROPERTIES LABELS cli TIMEOUT 120)

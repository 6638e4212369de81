# SPDX-License-Identifier: MIT
# The service, its user, its bus policy and activation, and the default settings.
# Standard paths under the install prefix (/usr); the configuration goes to /etc.
set(TILT_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING "systemd system units, relative to the prefix")
set(TILT_SYSUSERSDIR "lib/sysusers.d" CACHE STRING "sysusers.d, relative to the prefix")
set(TILT_SYSCONFDIR "/etc" CACHE PATH "where tiltd.conf goes (absolute)")

install(FILES tiltd.service DESTINATION ${TILT_SYSTEMD_UNITDIR})
install(FILES tiltd.sysusers DESTINATION ${TILT_SYSUSERSDIR} RENAME tiltd.conf)
install(FILES org.tiltd.Tilt1.conf DESTINATION ${CMAKE_INSTALL_DATADIR}/dbus-1/system.d)
install(FILES org.tiltd.Tilt1.service
        DESTINATION ${CMAKE_INSTALL_DATADIR}/dbus-1/system-services)
# The one settings file: daemon/tiltd.conf, next to the code that parses it and
# checked by tests/unit/tiltd_config_test.cpp.
install(FILES ${PROJECT_SOURCE_DIR}/daemon/tiltd.conf DESTINATION ${TILT_SYSCONFDIR}/tiltd)
# tilt-mqtt, the MQTT bridge, when it is built: its unit and its example settings
# (every default commented; tests/unit/test_mqtt_config.cpp checks it parses to the defaults).
if(TARGET tilt-mqtt)
  install(FILES tilt-mqtt.service DESTINATION ${TILT_SYSTEMD_UNITDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/daemon/tilt-mqtt/tilt-mqtt.conf DESTINATION ${TILT_SYSCONFDIR}/tilt-mqtt)
endif()

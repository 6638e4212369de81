# SPDX-License-Identifier: MIT
set(TILT_UDEVDIR "lib/udev" CACHE STRING "udev's directory, relative to the prefix")

install(FILES 60-tiltd.rules DESTINATION ${TILT_UDEVDIR}/rules.d)
install(PROGRAMS tiltd-sysfs-access tiltd-gpiochip-label DESTINATION ${TILT_UDEVDIR})

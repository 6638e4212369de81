#!/bin/bash
# SPDX-License-Identifier: MIT
# A client nobody here wrote: Debian's iio-sensor-proxy (3.0) on the driver,
# finding it the way it finds sensors on a laptop — udevd with the installed
# rules tags the IIO device (IIO_SENSOR_PROXY_TYPE), the proxy claims it on a
# system-like bus with its installed policy, and monitor-sensor follows the
# orientation as the emulated part is turned: normal, left-up, bottom-up,
# right-up.
#
# The proxy reads the part by polling in_accel_*_raw, not through the buffer:
# iio-sensor-proxy 3.0 looks for a trigger named "accel_3d-dev<N>", the name
# of the HID sensor hub's trigger, and every other driver (this one names its
# trigger "<name>-dev<N>" as mainline drivers do) gets its polling fallback
# and the warning "Could not find trigger name". The suite checks that the
# fallback is what happened and why (docs/sensor-proxy.md).
# shellcheck source=../lib.sh
. "$(dirname "$0")/../lib.sh"
# shellcheck source=../tiltd-lib.sh
. "$(dirname "$0")/../tiltd-lib.sh"
# shellcheck source=../udevd-lib.sh
. "$(dirname "$0")/../udevd-lib.sh"
# shellcheck source=../../../lib/system-bus.sh
. "$(dirname "$0")/../../../lib/system-bus.sh"
# shellcheck source=../proxy-lib.sh
. "$(dirname "$0")/../proxy-lib.sh"
# shellcheck disable=SC2034 # CTX is lib.sh's check context

WORK=/run/tilt-proxy

missing=$(proxy_missing)
if [ -n "$missing" ]; then
	not_ok "iio-sensor-proxy" "missing:$missing (scripts/deps.sh kernel installs iio-sensor-proxy)"
	exit 0
fi

cleanup() {
	proxy_stop
	udevd_stop
	stop_pid "$DBUS_PID"
	DBUS_PID=""
	keep_logs 75-sensor-proxy
}
trap cleanup EXIT

mkdir -p "$WORK"
check "driver loads" load_driver
check "emulator loads" load_emul
emul_defaults
attach 1501 || { not_ok "probe" "no adxc1501 after attach"; exit 0; }
dev=$(iio_dev adxc1501)
n=${dev##*iio:device}
check_eq "the driver's trigger is named as mainline drivers name theirs" "adxc1501-dev$n" \
	"$(cat "$dev/trigger/current_trigger" 2>/dev/null)"

# udevd with the installed rules, events of the iio subsystem only.
if ! udevd_start "$WORK/udevd.log"; then
	not_ok "udevd starts" "$(tail -n 3 "$WORK/udevd.log" | tr '\n' ' ')"
	exit 0
fi
ok "udevd runs with the installed rules"
udevd_trigger iio
type=$(udevadm info --query=property --path="$dev" | sed -n 's/^IIO_SENSOR_PROXY_TYPE=//p')
check_eq "udev tags the part for iio-sensor-proxy (80-iio-sensor-proxy.rules)" \
	"iio-poll-accel iio-buffer-accel" "$type"

# A bus configured like the system bus, with the proxy's installed policy.
system_bus_start "$WORK" /etc/dbus-1/system.d/net.hadess.SensorProxy.conf ||
	{ not_ok "system-like bus" "$(tail -n 2 "$WORK/dbus.log")"; exit 0; }

# The part held upright (y down, as a screen in portrait) before anyone looks.
emul_set accel_x 0
emul_set accel_y -16384
emul_set accel_z 0
if proxy_start "$WORK" --verbose; then
	ok "monitor-sensor: iio-sensor-proxy has an accelerometer"
else
	not_ok "monitor-sensor: iio-sensor-proxy has an accelerometer" \
		"$(tail -n 3 "$WORK/monitor.log" | tr '\n' ' ') proxy: $(tail -n 3 "$WORK/proxy.log" | tr '\n' ' ')"
	exit 0
fi

# Turned through the four screen orientations (the part's mount matrix is the
# identity): the gravity vector in LSB, 16384 per g.
for step in "normal 0 -16384 0" "left-up 16384 0 0" "bottom-up 0 16384 0" "right-up -16384 0 0"; do
	read -r want x y z <<<"$step"
	emul_set accel_x "$x"
	emul_set accel_y "$y"
	emul_set accel_z "$z"
	if poll 30 orientation_is "$WORK" "$want"; then
		ok "monitor-sensor reports $want for gravity ($x, $y, $z)"
	else
		not_ok "monitor-sensor reports $want for gravity ($x, $y, $z)" "last: '$(last_orientation "$WORK")'"
	fi
done

# Which path the proxy took, and why.
if grep -q "Found IIO poll accelerometer at $(readlink -f "$dev")" "$WORK/proxy.log" &&
	grep -q "Could not find trigger name associated with" "$WORK/proxy.log"; then
	ok "iio-sensor-proxy polls the part: its buffered driver wants a trigger named accel_3d-dev$n"
else
	not_ok "iio-sensor-proxy's path" "$(grep -m 3 -E 'Found|trigger' "$WORK/proxy.log" | tr '\n' ' ')"
fi
check "iio-sensor-proxy reads the emulator's values through the driver" \
	grep -q "Accel read from IIO on 'adxc1501': -16384, 0, 0" "$WORK/proxy.log"

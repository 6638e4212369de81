# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# Debian's iio-sensor-proxy in the guest, as 75-sensor-proxy checks it and
# bench/cpu-share measures it: a system-like bus with installed policies, the
# proxy on it, and monitor-sensor holding the accelerometer claimed (the proxy
# reads the part only while a client has claimed it). Sourced after lib.sh,
# tiltd-lib.sh (poll, stop_pid), udevd-lib.sh and tests/lib/system-bus.sh,
# not run.

PROXY=/usr/sbin/iio-sensor-proxy
DBUS_PID="" PROXY_PID="" MONITOR_PID=""

# proxy_missing: the programs these need that are not installed, on stdout.
proxy_missing() {
	local b missing=""
	for b in "$PROXY" /usr/bin/monitor-sensor "$UDEVD" /usr/bin/udevadm; do
		[ -x "$b" ] || missing="$missing $b"
	done
	command -v dbus-daemon >/dev/null || missing="$missing dbus-daemon"
	echo "$missing"
}

# system_bus_start DIR POLICY_FILE...: a dbus-daemon configured like the system
# bus, with these policy files, at DIR/system_bus_socket; sets BUS and DBUS_PID
# and points DBUS_SYSTEM_BUS_ADDRESS (the proxy's, monitor-sensor's) at it.
# Fails when no socket appears (the daemon's words are in DIR/dbus.log).
system_bus_start() {
	local dir=$1
	shift
	BUS=unix:path=$dir/system_bus_socket
	system_bus_conf "$BUS" "$@" >"$dir/bus.conf"
	dbus-daemon --config-file="$dir/bus.conf" --nofork --nopidfile >"$dir/dbus.log" 2>&1 &
	# shellcheck disable=SC2034 # the caller stops it
	DBUS_PID=$!
	poll 10 test -S "$dir/system_bus_socket" || return 1
	export DBUS_SYSTEM_BUS_ADDRESS=$BUS
}

# proxy_start DIR [--verbose]: the proxy (log DIR/proxy.log; --verbose: its
# debug messages too, every reading) and monitor-sensor (DIR/monitor.log);
# succeeds once monitor-sensor has an accelerometer.
proxy_start() {
	local dir=$1
	if [ "${2:-}" = --verbose ]; then
		G_MESSAGES_DEBUG=all "$PROXY" --verbose >"$dir/proxy.log" 2>&1 &
	else
		"$PROXY" >"$dir/proxy.log" 2>&1 &
	fi
	PROXY_PID=$!
	monitor-sensor >"$dir/monitor.log" 2>&1 &
	MONITOR_PID=$!
	poll 60 grep -q '=== Has accelerometer' "$dir/monitor.log"
}

proxy_stop() {
	stop_pid "$MONITOR_PID"
	stop_pid "$PROXY_PID"
	MONITOR_PID="" PROXY_PID=""
}

# The orientation monitor-sensor reported last (from DIR/monitor.log).
last_orientation() { # last_orientation DIR
	sed -n 's/.*orientation changed: //p; s/.*Has accelerometer (orientation: \(.*\)).*/\1/p' \
		"$1/monitor.log" | tail -n 1
}
orientation_is() { [ "$(last_orientation "$1")" = "$2" ]; } # orientation_is DIR WANT

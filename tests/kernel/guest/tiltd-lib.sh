# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# What the suites that run tiltd in the guest share (70-tiltd, 80-faults-e2e):
# stopping a helper process, polling, starting tiltd, and tiltctl on the
# suite's private bus ($TILTCTL, $BUS). Sourced after lib.sh, not run.

# The binaries under test: the checkout's build, or TILT_BUILD.
BUILD=${TILT_BUILD:-$TILT_ROOT/build}
TILTD=$BUILD/bin/tiltd
TILTCTL=$BUILD/bin/tiltctl

stop_pid() { # stop_pid PID: TERM, then KILL after 10 s; returns its exit status
	local pid=$1 i
	[ -n "$pid" ] || return 0
	kill -TERM "$pid" 2>/dev/null || return 0
	for ((i = 0; i < 100; i++)); do
		kill -0 "$pid" 2>/dev/null || break
		nap 0.1
	done
	kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
	wait "$pid" 2>/dev/null
}

# Deadline in wall seconds: every poll runs a program, which costs a sizeable
# and varying time under software emulation.
poll() { # poll SECONDS CMD...
	local end=$((SECONDS + $1))
	shift
	while ((SECONDS < end)); do
		"$@" >/dev/null 2>&1 && return 0
		nap 0.2
	done
	"$@" >/dev/null 2>&1
}

tctl() { timeout -k 2 20 "$TILTCTL" "$@" --bus-address="$BUS"; }

# start_tiltd LOGNAME ARGS...: tiltd as root in the background on $BUS, on the
# iio backend at $RATE Hz, state in $WORK/state, log in $WORK/tiltd-LOGNAME.log
# (70-tiltd, bench/cpu-share; 72-unprivileged has its own, as user tiltd).
start_tiltd() {
	local log=$WORK/tiltd-$1.log
	shift
	"$TILTD" --config=/dev/null --bus-address="$BUS" --log=stderr --backend=iio \
		--state-dir="$WORK/state" --sample-rate="$RATE" "$@" >"$log" 2>&1 &
	# shellcheck disable=SC2034 # the suite stops it
	TILTD_PID=$!
	TILTD_LOG=$log
}

# tiltd's log tail as a failure reason.
tiltd_log() { tail -n 3 "$TILTD_LOG" 2>/dev/null | tr '\n' ' ' | cut -c1-300; }

# A `tiltctl watch` started in the background sees only what tiltd signals after
# its match rule is on the bus; a starved guest may take seconds to get there.
# The bus says when (dbus-daemon's Debug.Stats, on the suites' session-type bus).
watch_subscribed() {
	busctl --address="$BUS" call org.freedesktop.DBus /org/freedesktop/DBus \
		org.freedesktop.DBus.Debug.Stats GetAllMatchRules 2>/dev/null | grep -q PropertiesChanged
}
prop() { tctl get "$1" 2>/dev/null; }

# keep_logs SUITE: the logs of $WORK live on the guest's tmpfs; copy them to the
# results, where the host keeps them.
keep_logs() {
	local f
	for f in "$WORK"/*.log; do
		[ -f "$f" ] && cp "$f" "$TILT_RESULTS/$1.${f##*/}"
	done
}

#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The client examples (examples/python, examples/c) against tiltd on the
# simulated sensor: each prints the reading tiltd publishes, and follows the
# part when it turns from 5° to 15° nose up.
# usage: tests/dbus/examples.sh BUILD_DIR
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd) || { echo "examples.sh: no build directory ${1:-}" >&2; exit 2; }
tiltd_bin=$build/bin/tiltd
c_example=$build/bin/tilt_follow
py_example=$src/examples/python/tilt_follow.py
for b in "$tiltd_bin" "$build/bin/tiltctl" "$c_example"; do
	[ -x "$b" ] || { echo "examples.sh: $b not built (make userspace)" >&2; exit 2; }
done
/usr/bin/python3 -c 'from gi.repository import Gio' 2>/dev/null ||
	{ echo "examples.sh: python3-gi missing (make deps)" >&2; exit 2; }

# shellcheck source=tests/dbus/lib.sh
. "$here/lib.sh"
work=$(mktemp -d /tmp/tilt-examples.XXXXXX)
chmod 0755 "$work"
TILTCTL=$build/bin/tiltctl
trap 'stop_tiltd; stop_bus; [ "$failed" -eq 0 ] && rm -rf "$work" || echo "logs kept in $work"' EXIT

# Fields of a "now pitch=… roll=… accuracy=…" line.
field() { sed -nE "s/.* $1=(-?[0-9.]+).*/\1/p" <<<"$2" | head -n 1; }

# follows NAME COMMAND...: the example's "now" line agrees with tiltctl, and it
# prints a change with Pitch near 15° after SIGUSR1 turns the part.
follows() {
	local name=$1 out now pitch
	shift
	# tiltd answers the bus before its first reading: wait for one, so the
	# example's "now" line has angles to print.
	for i in $(seq 100); do
		[[ $(prop_value Pitch) =~ ^-?[0-9] ]] && break
		sleep 0.1
	done
	"$@" >"$work/$name.out" 2>"$work/$name.err" &
	local pid=$!
	local i
	for i in $(seq 100); do
		grep -q '^now' "$work/$name.out" && break
		sleep 0.1
	done
	now=$(grep '^now' "$work/$name.out")
	pitch=$(prop_value Pitch)
	# The reading tiltd publishes may move by the deadband between the two reads.
	check "$name: prints the current Pitch ($(field pitch "$now") vs tiltctl $pitch)" \
		near "$(field pitch "$now")" "$pitch" 0.5
	check "$name: prints Roll and Accuracy" test -n "$(field roll "$now")" -a -n "$(field accuracy "$now")"
	kill -USR1 "$TILTD_PID"
	for i in $(seq 200); do
		kill -0 "$pid" 2>/dev/null || break
		sleep 0.1
	done
	wait "$pid"
	check_eq_rc "$name: exits 0 at its timeout" 0 $?
	# Turned by 10°: the part's offset cancels in the difference, its gain
	# error (a few per cent uncalibrated) leaves well under 1°.
	out=$(grep '^changed.*pitch=' "$work/$name.out" | tail -n 1)
	check "$name: follows the turn by 10° (last change: ${out:-none})" \
		near "$(awk -v a="$(field pitch "$out")" -v b="$(field pitch "$now")" 'BEGIN { print a - b }')" 10 1
	check "$name: its last change is what tiltctl reads" near "$(field pitch "$out")" "$(prop_value Pitch)" 0.5
	[ "$failed" -eq 0 ] || sed 's/^/        /' "$work/$name.err"
}
check_eq_rc() { if [ "$2" -eq "$3" ]; then pass "$1"; else fail "$1 (exit $3)"; fi; }

echo "== client examples"
start_bus || { echo "examples.sh: no bus" >&2; exit 1; }
start_tiltd "steps=angle:5/angle:15" --publish-rate=20 || { fail "tiltd starts"; summary; }
follows python /usr/bin/python3 "$py_example" --address "$ADDR" --timeout 6
stop_tiltd
start_tiltd "steps=angle:5/angle:15" --publish-rate=20 || { fail "tiltd starts"; summary; }
follows c "$c_example" "$ADDR" 0 6
summary

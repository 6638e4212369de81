#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tiltd under valgrind memcheck for one whole session: start on the simulated
# part on a private bus, a zero calibration over the bus with tiltctl (capture,
# compute, commit), SIGHUP (configuration and stored calibration re-read), a read
# after it, SIGTERM. Passes with 0 errors and 0 bytes definitely lost; the other
# leak kinds are printed, not judged (sd-bus and glibc keep some caches for the
# life of the process).
# usage: tests/valgrind/tiltd_session.sh BUILD_DIR    (a build without sanitizers)
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd) || { echo "tiltd_session.sh: no build directory ${1:-}" >&2; exit 2; }
tiltd=$build/bin/tiltd
tiltctl=$build/bin/tiltctl
for b in "$tiltd" "$tiltctl"; do
	[ -x "$b" ] || { echo "tiltd_session.sh: $b not built" >&2; exit 2; }
done
for tool in valgrind dbus-daemon gdbus; do
	command -v "$tool" >/dev/null || { echo "tiltd_session.sh: $tool missing (make deps)" >&2; exit 2; }
done

work=$(mktemp -d /tmp/tilt-valgrind.XXXXXX)
bus_pid=
tiltd_pid=
failed=0
passed=0
cleanup() {
	[ -n "$tiltd_pid" ] && kill -KILL "$tiltd_pid" 2>/dev/null
	[ -n "$bus_pid" ] && kill "$bus_pid" 2>/dev/null
	wait 2>/dev/null
	if [ "$failed" -eq 0 ]; then rm -rf "$work"; else echo "logs kept in $work"; fi
}
trap cleanup EXIT
ok() { passed=$((passed + 1)); echo "  ok    $1"; }
bad() { failed=$((failed + 1)); echo "  FAIL  $1"; }

# A private bus that lets its one user own any name: no policy under test here.
addr="unix:path=$work/bus"
cat >"$work/bus.conf" <<CONF
<!DOCTYPE busconfig PUBLIC "-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd">
<busconfig>
  <type>session</type>
  <listen>$addr</listen>
  <auth>EXTERNAL</auth>
  <policy context="default">
    <allow send_destination="*" eavesdrop="true"/>
    <allow eavesdrop="true"/>
    <allow own="*"/>
  </policy>
</busconfig>
CONF
dbus-daemon --config-file="$work/bus.conf" --nofork --nopidfile >"$work/dbus.log" 2>&1 &
bus_pid=$!
for _ in $(seq 50); do [ -S "$work/bus" ] && break; sleep 0.1; done
[ -S "$work/bus" ] || { bad "private bus starts"; cat "$work/dbus.log"; exit 1; }

ping() {
	gdbus call --address "$addr" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method org.freedesktop.DBus.Peer.Ping >/dev/null 2>&1
}
prop() { "$tiltctl" get "$1" --bus-address="$addr" 2>&1; }

echo "== tiltd under valgrind memcheck (dummy backend, 200 Hz)"
: >"$work/tiltd.conf"
# 200 Hz: memcheck runs tiltd some 30 times slower; the session stays real time.
valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite,indirect,possible \
	--errors-for-leak-kinds=definite --error-exitcode=99 --track-origins=yes \
	--log-file="$work/memcheck.log" \
	"$tiltd" --config="$work/tiltd.conf" --bus-address="$addr" --backend=dummy \
	--dummy-scenario=pitch=2,roll=-1 --sample-rate=200 --averaging=20 \
	--state-dir="$work/state" --log=stderr >"$work/tiltd.log" 2>&1 &
tiltd_pid=$!
up=0
for _ in $(seq 600); do
	kill -0 "$tiltd_pid" 2>/dev/null || break
	ping && { up=1; break; }
	sleep 0.1
done
if [ $up -eq 1 ]; then ok "tiltd starts and owns org.tiltd.Tilt1"; else
	bad "tiltd starts and owns org.tiltd.Tilt1"; sed 's/^/        /' "$work/tiltd.log" | tail -n 20; exit 1
fi

if "$tiltctl" cal zero --yes --samples 100 --bus-address="$addr" >"$work/cal.log" 2>&1; then
	ok "tiltctl cal zero --yes: capture, compute, commit over the bus"
else
	bad "tiltctl cal zero --yes"; sed 's/^/        /' "$work/cal.log"
fi
state=$(prop CalibrationState)
if [ -f "$work/state/calibration.json" ] && grep -q zero <<<"$state"; then
	ok "calibration committed: $state"
else
	bad "calibration committed (CalibrationState: $state)"
fi

kill -HUP "$tiltd_pid"
sleep 2
if ping && grep -q zero <<<"$(prop CalibrationState)"; then
	ok "SIGHUP: tiltd re-read its files and still serves the calibration"
else
	bad "SIGHUP: tiltd still serves"
fi
pitch=$(prop Pitch)
if python3 -c 'import math,sys; v=float(sys.argv[1]); assert math.isfinite(v)' "$pitch" 2>/dev/null; then
	ok "Pitch after SIGHUP is a number ($pitch°)"
else
	bad "Pitch after SIGHUP is a number (got $pitch)"
fi

kill -TERM "$tiltd_pid"
wait "$tiltd_pid"
rc=$?
tiltd_pid=
lost=$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$work/memcheck.log" | tr -d ,)
errors=$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$work/memcheck.log" | tail -n 1 | tr -d ,)
# Without any leak at all memcheck prints "All heap blocks were freed".
grep -q 'All heap blocks were freed' "$work/memcheck.log" && lost=${lost:-0}
grep -E 'definitely lost|indirectly lost|possibly lost|still reachable|ERROR SUMMARY' "$work/memcheck.log" |
	sed 's/^==[0-9]*== */        memcheck: /'
if [ "$rc" -eq 0 ] && [ "${errors:-x}" = 0 ] && [ "${lost:-x}" = 0 ]; then
	ok "SIGTERM: exit 0; memcheck: 0 errors, 0 bytes definitely lost"
else
	bad "SIGTERM: exit $rc (99: memcheck errors); errors ${errors:-?}, definitely lost ${lost:-?} bytes"
	grep -A 25 -E 'Invalid|uninitialised|definitely lost in' "$work/memcheck.log" | head -n 80 | sed 's/^/        /'
fi

echo "valgrind: $passed passed, $failed failed"
[ "$failed" -eq 0 ]

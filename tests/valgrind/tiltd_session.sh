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
tiltd_bin=$build/bin/tiltd
TILTCTL=$build/bin/tiltctl
for b in "$tiltd_bin" "$TILTCTL"; do
	[ -x "$b" ] || { echo "tiltd_session.sh: $b not built" >&2; exit 2; }
done
for tool in valgrind dbus-daemon gdbus; do
	command -v "$tool" >/dev/null || { echo "tiltd_session.sh: $tool missing (make deps)" >&2; exit 2; }
done
# The project's policy lets only root (or user tiltd) own the name.
[ "$(id -u)" -eq 0 ] || { echo "SKIP: tiltd_session.sh needs root (tiltd owns org.tiltd.Tilt1 under the project's policy)"; exit 77; }

# shellcheck source=tests/dbus/lib.sh
. "$src/tests/dbus/lib.sh"

work=$(mktemp -d /tmp/tilt-valgrind.XXXXXX)
# shellcheck disable=SC2317 # run by the EXIT trap
cleanup() {
	[ -n "$TILTD_PID" ] && kill -KILL "$TILTD_PID" 2>/dev/null
	stop_bus
	wait 2>/dev/null
	if [ "$failed" -eq 0 ]; then rm -rf "$work"; else echo "logs kept in $work"; fi
}
trap cleanup EXIT
start_bus || { fail "the private bus starts"; summary; }
prop() { "$TILTCTL" get "$1" --bus-address="$ADDR" 2>&1; }

echo "== tiltd under valgrind memcheck (dummy backend, 200 Hz)"
# 200 Hz: memcheck runs tiltd some 30 times slower; the session stays real time.
TILTD_WRAP=(valgrind --tool=memcheck --leak-check=full "--show-leak-kinds=definite,indirect,possible"
	--errors-for-leak-kinds=definite --error-exitcode=99 --track-origins=yes
	--log-file="$work/memcheck.log")
TILTD_START_S=60
if start_tiltd pitch=2,roll=-1 --sample-rate=200 --averaging=20; then
	pass "tiltd starts and owns org.tiltd.Tilt1"
else
	fail "tiltd starts and owns org.tiltd.Tilt1"
	summary
fi

if "$TILTCTL" cal zero --yes --samples 100 --bus-address="$ADDR" >"$work/cal.log" 2>&1; then
	pass "tiltctl cal zero --yes: capture, compute, commit over the bus"
else
	fail "tiltctl cal zero --yes"; sed 's/^/        /' "$work/cal.log"
fi
state=$(prop CalibrationState)
if [ -f "$work/state/calibration.json" ] && grep -q zero <<<"$state"; then
	pass "calibration committed: $state"
else
	fail "calibration committed (CalibrationState: $state)"
fi

kill -HUP "$TILTD_PID"
sleep 2
if ping_tiltd && grep -q zero <<<"$(prop CalibrationState)"; then
	pass "SIGHUP: tiltd re-read its files and still serves the calibration"
else
	fail "SIGHUP: tiltd still serves"
fi
pitch=$(prop Pitch)
if python3 -c 'import math,sys; v=float(sys.argv[1]); assert math.isfinite(v)' "$pitch" 2>/dev/null; then
	pass "Pitch after SIGHUP is a number ($pitch°)"
else
	fail "Pitch after SIGHUP is a number (got $pitch)"
fi

term_tiltd
rc=$TILTD_RC
lost=$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$work/memcheck.log" | tr -d ,)
errors=$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$work/memcheck.log" | tail -n 1 | tr -d ,)
# Without any leak at all memcheck prints "All heap blocks were freed".
grep -q 'All heap blocks were freed' "$work/memcheck.log" && lost=${lost:-0}
grep -E 'definitely lost|indirectly lost|possibly lost|still reachable|ERROR SUMMARY' "$work/memcheck.log" |
	sed 's/^==[0-9]*== */        memcheck: /'
if [ "$rc" -eq 0 ] && [ "${errors:-x}" = 0 ] && [ "${lost:-x}" = 0 ]; then
	pass "SIGTERM: exit 0; memcheck: 0 errors, 0 bytes definitely lost"
else
	fail "SIGTERM: exit $rc (99: memcheck errors); errors ${errors:-?}, definitely lost ${lost:-?} bytes"
	grep -A 25 -E 'Invalid|uninitialised|definitely lost in' "$work/memcheck.log" | head -n 80 | sed 's/^/        /'
fi

summary

#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make test: every stage of the table below, in four lanes that run side by
# side, each stage a make target; a table of the stages' wall times at the end.
#
#   host     on this machine's own architecture, one stage after the other,
#            shown as it runs
#   release  what a release needs beyond that: the arm64 cross build
#            (userspace, and the modules for arm64 6.1 and 6.12), its unit tests
#            under qemu-user, the driver in the arm64 VM, then the Debian
#            packages built and installed
#   fetch    the downloads of the later stages (the x86 kernel images, the
#            arm64 VM's root), made while the first stages use the processors
#   debug    the driver under the debug kernel (KASAN, lockdep, kmemleak), only
#            where this machine has built it: a stage that prints a line
#            "not run here: WHY" passes and shows as "not here" in the table
#
# Why lanes: one stage alone leaves much of a 2-core machine idle (the D-Bus
# and reliability stages wait on timers, the arm64 VM is one vCPU, downloads
# wait on the network), and in one file after the other the stages would take
# about an hour. The scripts behind the stages lock the caches they share
# (scripts/kernels.sh, scripts/cross.sh, tests/kernel/arm64/run.sh), so a stage
# that needs a download still in progress waits for it. Within a lane the first
# failed stage ends the lane; the other lanes go on, and make test fails.
# The release and fetch lanes write to $TILT_TEST_LOGS/STAGE.log
# (build/test-logs), whose end is shown when a stage fails.
#
# usage: scripts/test.sh   (from make test, which has installed the package sets)
# TILT_TEST_STAGES="unit cross ...": only those stages (a developer's subset;
# the others show as skipped and make test fails, so CI never runs a subset).
set -uo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root" || exit 1
logs=${TILT_TEST_LOGS:-$root/build/test-logs}
fuzz_seconds=${TEST_FUZZ_SECONDS:-20}
start=$(date +%s)
mkdir -p "$logs"
rm -f "$logs"/*.log "$logs"/*.result

# lane    stage          make target and arguments
STAGES="
fetch     fetch          test-fetch
host      unit           test-unit
host      dbus           test-dbus
host      sanitize       test-sanitize
host      reliability    test-reliability
host      mqtt           test-mqtt
host      report         test-report
host      fuzz           fuzz FUZZ_SECONDS=$fuzz_seconds
host      lint-driver    lint-driver
host      kernel         test-kernel
release   cross          cross
release   test-cross     test-cross
release   kernel-arm64   test-kernel-arm64
release   deb            deb
release   test-deb       test-deb
debug     kernel-debug   test-kernel-debug-cached
"

say() { echo "make test: $*"; }
# Why a stage that passed did not run here: its log's "not run here: WHY" line.
not_here() { sed -n 's/^not run here: //p' "$logs/$1.log" 2>/dev/null | head -1; }
wanted() { [ -z "${TILT_TEST_STAGES:-}" ] || [[ " $TILT_TEST_STAGES " == *" $1 "* ]]; }

run_lane() { # run_lane LANE: its stages in order, until one fails
	local lane=$1 l name target t0 rc why
	while read -r l name target; do
		[ "$l" = "$lane" ] || continue
		wanted "$name" || continue
		t0=$(date +%s)
		if [ "$lane" = host ]; then
			# shellcheck disable=SC2086 # the target and its arguments
			make --no-print-directory $target
			rc=$?
		else
			say "[$lane] $name: started (log: $logs/$name.log)"
			# shellcheck disable=SC2086
			make --no-print-directory $target >"$logs/$name.log" 2>&1 </dev/null
			rc=$?
		fi
		echo "$lane $name $rc $(($(date +%s) - t0))" >"$logs/$name.result"
		if [ $rc -ne 0 ]; then
			say "[$lane] $name: FAILED (exit $rc)"
			return 1
		fi
		why=$(not_here "$name")
		if [ -n "$why" ]; then
			say "[$lane] $name: not run here: $why"
		elif [ "$lane" != host ]; then
			say "[$lane] $name: passed in $(($(date +%s) - t0)) s"
		fi
	done <<<"$STAGES"
	return 0
}

run_lane fetch &
fetch_pid=$!
run_lane debug &
debug_pid=$!
run_lane release &
release_pid=$!
run_lane host
host_rc=$?
[ $host_rc -eq 0 ] || say "the host lane stopped; waiting for the release lane"
# The lanes' own exit codes add nothing: a failed stage, and every stage a
# stopped lane did not run, fail the table below.
wait "$release_pid" "$fetch_pid" "$debug_pid"

# The table: every stage, its lane, its result and wall time; the log of a
# failed background stage.
rc=0
echo
say "stage          lane     result   wall time"
while read -r lane name _; do
	[ -n "$name" ] || continue
	if [ -f "$logs/$name.result" ]; then
		read -r _ _ src secs <"$logs/$name.result"
		if [ "$src" -eq 0 ] && [ -n "$(not_here "$name")" ]; then
			printf 'make test: %-14s %-8s %-8s %5d s  (%s)\n' "$name" "$lane" "not here" "$secs" \
				"$(not_here "$name")"
		elif [ "$src" -eq 0 ]; then
			printf 'make test: %-14s %-8s %-8s %5d s\n' "$name" "$lane" passed "$secs"
		elif [ "$lane" = fetch ]; then
			# Not a test: the stages that need the download make it themselves.
			printf 'make test: %-14s %-8s %-8s %5d s\n' "$name" "$lane" warning "$secs"
			echo "---- $logs/$name.log (last 30 lines): the later stages fetch for themselves"
			tail -n 30 "$logs/$name.log"
			echo "----"
		else
			printf 'make test: %-14s %-8s %-8s %5d s\n' "$name" "$lane" FAILED "$secs"
			rc=1
			if [ "$lane" != host ]; then
				echo "---- $logs/$name.log (last 150 lines)"
				tail -n 150 "$logs/$name.log"
				echo "----"
			fi
		fi
	elif ! wanted "$name"; then
		printf 'make test: %-14s %-8s %-8s\n' "$name" "$lane" skipped
		rc=1
	else
		printf 'make test: %-14s %-8s %-8s\n' "$name" "$lane" "not run"
		rc=1
	fi
done <<<"$STAGES"
say "wall time $(($(date +%s) - start)) s ($([ $rc -eq 0 ] && echo passed || echo FAILED))"
exit $rc

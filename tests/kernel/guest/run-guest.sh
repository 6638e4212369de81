#!/bin/bash
# SPDX-License-Identifier: MIT
# Inside the guest (chrooted into the host's root): load the kernel's IIO core
# from the unpacked image, run every suite in suites/ as its own process, save
# the kernel log, and end the result file with "N passed, N failed".
#
#   run-guest.sh MODDIR     MODDIR = the image's /lib/modules/<kver>
#
# A suite is any suites/NN-name.sh; it sources ../lib.sh and reports through its
# check functions. Suites run in name order, each bounded by a timeout, and a
# suite that dies without reporting is itself a failure.
set -u
export TILT_MODDIR=${1:?usage: run-guest.sh MODDIR}
HERE=$(cd "$(dirname "$0")" && pwd)
: "${TILT_RESULTS:?}"
RESULT=$TILT_RESULTS/result.txt
# A bound against a hang, not a speed target: a starved guest is slow, not wrong.
SUITE_TIMEOUT=${TILT_SUITE_TIMEOUT:-1200}
: >"$RESULT"

SUITE=setup
# shellcheck source=lib.sh
. "$HERE/lib.sh"

note "kernel $(uname -r), $(nproc) cpu"
core="industrialio kfifo_buf industrialio-triggered-buffer crc-itu-t"
# 6.1 has no IIO software triggers (docs/testing-in-qemu.md); 6.12 has them as modules.
if kmod -n -q industrialio-sw-trigger; then
	core="$core configfs industrialio-sw-trigger iio-trig-hrtimer"
fi
for m in $core; do
	check "modprobe $m" kmod "$m"
done
if mod_loaded configfs && ! mountpoint -q /sys/kernel/config; then
	check "mount configfs" mount -t configfs configfs /sys/kernel/config
fi

# The debug kernel (make test-kernel-debug) has kmemleak, without automatic
# scans: forget what the boot left, so that the reports name what the suites
# leaked. kmemleak_check scans, saves the report in results/kmemleak.txt,
# copies it into the kernel log (the host's judge reads it there too) and
# clears it, so a later check reports only newer leaks.
KMEMLEAK=/sys/kernel/debug/kmemleak
if [ -e "$KMEMLEAK" ]; then
	echo scan >"$KMEMLEAK"
	echo clear >"$KMEMLEAK"
fi
kmemleak_check() { # kmemleak_check WHEN
	[ -e "$KMEMLEAK" ] || return 0
	local f=$TILT_RESULTS/kmemleak.txt n line
	# A leak is an object no scan found a reference to, older than 5 s.
	echo scan >"$KMEMLEAK"
	sleep 6
	echo scan >"$KMEMLEAK"
	{
		echo "# kmemleak $1"
		cat "$KMEMLEAK"
	} >>"$f"
	n=$(grep -c '^unreferenced object' "$KMEMLEAK")
	if [ "$n" -eq 0 ]; then
		ok "kmemleak $1: no unreferenced object"
	else
		not_ok "kmemleak $1: no unreferenced object" "$n reported (results/kmemleak.txt)"
		while IFS= read -r line; do
			echo "tilt kmemleak: $line" >/dev/kmsg
		done <"$KMEMLEAK"
	fi
	echo clear >"$KMEMLEAK"
}

start=$(date +%s)
# TILT_EXTRA_SUITES: a directory of suites of one harness only (arm64's
# device-tree checks), run after these. TILT_GUEST_SUITE_DIR: another
# directory instead of suites/ (make bench's bench/).
for s in "${TILT_GUEST_SUITE_DIR:-$HERE/suites}"/*.sh ${TILT_EXTRA_SUITES:+"$TILT_EXTRA_SUITES"/*.sh}; do
	name=$(basename "$s" .sh)
	# shellcheck disable=SC2053 # a glob on purpose
	[[ $name == ${TILT_GUEST_SUITES:-*} ]] || continue
	ran=$((${ran:-0} + 1))
	t0=$(date +%s)
	# 90-suspend ends the guest (it reports on the console): check before it.
	[ "$name" != 90-suspend ] || { SUITE=run-guest kmemleak_check "before $name"; }
	# The host prints these lines as progress while the guest runs.
	SUITE=$name note "start"
	SUITE=$name timeout -k 5 "$SUITE_TIMEOUT" bash "$s"
	rc=$?
	SUITE=$name
	[ $rc -eq 0 ] || not_ok "suite" "exited with status $rc$([ $rc -eq 124 ] && echo " (timeout ${SUITE_TIMEOUT} s)")"
	note "took $(($(date +%s) - t0)) s"
done
SUITE=run-guest
# A glob that names no suite (a typo, two globs in one) must not pass as a run.
[ "${ran:-0}" -gt 0 ] || not_ok "suites" "none matches TILT_GUEST_SUITES='${TILT_GUEST_SUITES:-*}'"
note "suites took $(($(date +%s) - start)) s"
kmemleak_check "after the suites"

dmesg >"$TILT_RESULTS/dmesg.txt"
pass=$(grep -c '^ok ' "$RESULT")
fail=$(grep -c '^not ok ' "$RESULT")
echo "$pass passed, $fail failed" | tee -a "$RESULT"
sync

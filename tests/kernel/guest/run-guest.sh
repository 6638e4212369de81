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

start=$(date +%s)
# TILT_EXTRA_SUITES: a directory of suites of one harness only (arm64's
# device-tree checks), run after these.
for s in "$HERE"/suites/*.sh ${TILT_EXTRA_SUITES:+"$TILT_EXTRA_SUITES"/*.sh}; do
	name=$(basename "$s" .sh)
	# shellcheck disable=SC2053 # a glob on purpose
	[[ $name == ${TILT_GUEST_SUITES:-*} ]] || continue
	t0=$(date +%s)
	# The host prints these lines as progress while the guest runs.
	SUITE=$name note "start"
	SUITE=$name timeout -k 5 "$SUITE_TIMEOUT" bash "$s"
	rc=$?
	SUITE=$name
	[ $rc -eq 0 ] || not_ok "suite" "exited with status $rc$([ $rc -eq 124 ] && echo " (timeout ${SUITE_TIMEOUT} s)")"
	note "took $(($(date +%s) - t0)) s"
done
SUITE=run-guest
note "suites took $(($(date +%s) - start)) s"

dmesg >"$TILT_RESULTS/dmesg.txt"
pass=$(grep -c '^ok ' "$RESULT")
fail=$(grep -c '^not ok ' "$RESULT")
echo "$pass passed, $fail failed" | tee -a "$RESULT"
sync

#!/bin/bash
# SPDX-License-Identifier: MIT
# Capture through an hrtimer software trigger (6.12; 6.1 has no IIO software
# triggers): the driver reads one burst per trigger, with the newest sample,
# stamped with the trigger's time, judged against the emulator's record.
. "$(dirname "$0")/../lib.sh"

HRT=/sys/kernel/config/iio/triggers/hrtimer
if [ ! -d "$HRT" ]; then
	if kmod -n -q iio-trig-hrtimer; then
		not_ok "hrtimer trigger" "module present but $HRT missing"
	else
		skip "hrtimer trigger" "kernel $(uname -r) has no IIO_HRTIMER_TRIGGER"
	fi
	exit 0
fi
load_driver >/dev/null 2>&1
load_emul >/dev/null 2>&1
emul_defaults
CTX=1501
attach 1501 || { not_ok "probe" "no adxc1501"; exit 0; }
dev=$(iio_dev adxc1501)
sweep_setup "$dev" 1000

check "mkdir hrtimer/t0" mkdir "$HRT/t0"
trig=""
for t in /sys/bus/iio/devices/trigger*; do
	[ "$(rd_file "$t/name")" = t0 ] && trig=$t
done
if [ -z "$trig" ]; then
	not_ok "trigger t0 registered" "no trigger named t0"
else
	ok "trigger t0 registered"
	echo 200 >"$trig/sampling_frequency"
	f=/tmp/cap-hrt.bin
	record_start
	if capture adxc1501 600 "$f" -t t0; then
		record_stop "$f"
		ok "iio_readdev -t t0 600 samples"
		# shellcheck disable=SC2046
		cc_run $(cc_layout 1501) $SWEEP_ARGS $(cc_record_args "$f") -m trigger "$f"
		# IIO skips a trigger while the previous burst is still being read, and
		# a starved vCPU fires late ones close together: how many chip samples
		# lie between two triggers is the host's business (a note). What the
		# driver controls: one burst per trigger, carrying the newest sample,
		# stamped with its own trigger's time.
		note "samples=${CC[samples]} span=${CC[span]} repeats=${CC[repeats]} ts_step_ns=${CC[ts_step_ns]} (nominal 5000000) wave_maxerr=${CC[wave_maxerr]}"
		check_eq "sample count" 600 "${CC[samples]}"
		check_eq "the emulator's record holds the whole capture" 0 "${CC[rec_wrapped]}"
		check_eq "every sample is one the chip sent" 0 "${CC[rec_unmatched]}"
		check_eq "every burst is in the capture" 0 "${CC[rec_missing]}"
		check_eq "each burst carries the newest latched sample" 0 "${CC[rec_stale]}"
		check_eq "values decode to the sweep" 0 "${CC[wave_bad]}"
		check_eq "timestamps monotonic" 0 "${CC[ts_nonmono]}"
		check_eq "each timestamp in (the previous burst, its own burst]" 0 "${CC[rec_ts_bad]}"
		check_eq "DRDY stays off under a foreign trigger" 0 \
			"$(awk '$5 % 2 == 1' "$f.latch" | wc -l)"
	else
		record_stop "$f"
		not_ok "iio_readdev -t t0 600 samples" "$(tail -n 2 "$f.err" | tr '\n' ' ')"
	fi
	# Back to the own trigger before the hrtimer goes.
	echo "" >"$dev/trigger/current_trigger" 2>/dev/null
fi
# Removing the trigger is a use-after-free in the kernel itself (6.1.195's
# industrialio-sw-trigger: trigger_drop_group() puts the configfs item after
# iio_sw_trigger_destroy() freed it), which the debug kernel's KASAN reports.
# There (kmemleak present: make test-kernel-debug) the trigger stays.
if [ -e /sys/kernel/debug/kmemleak ]; then
	skip "rmdir hrtimer/t0" "the kernel's sw-trigger removal is a use-after-free (KASAN)"
else
	check "rmdir hrtimer/t0" rmdir "$HRT/t0"
fi
emul_defaults
detach

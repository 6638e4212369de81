#!/bin/bash
# SPDX-License-Identifier: MIT
# Capture through an hrtimer software trigger (6.12; 6.1 has no IIO software
# triggers): the driver reads one burst per trigger, so at 200 Hz on a 1 kHz
# part every sample is a new one and the values still decode.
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
	if capture adxc1501 600 "$f" -t t0; then
		ok "iio_readdev -t t0 600 samples"
		# shellcheck disable=SC2046
		cc_run $(cc_layout 1501) $SWEEP_ARGS "$f"
		note "samples=${CC[samples]} span=${CC[span]} repeats=${CC[repeats]} ts_step_ns=${CC[ts_step_ns]} wave_maxerr=${CC[wave_maxerr]}"
		check_eq "sample count" 600 "${CC[samples]}"
		check_eq "no repeated sample" 0 "${CC[repeats]}"
		check_eq "values decode to the sweep" 0 "${CC[wave_bad]}"
		check_eq "timestamps monotonic" 0 "${CC[ts_nonmono]}"
		# The trigger fires every 5 ms; IIO skips a trigger while the previous
		# burst is still being read, which under software emulation can take
		# longer than 5 ms. So: the step is a whole number k of periods, and the
		# chip (at 1 kHz) advanced 5·k samples per captured trigger.
		k=$(awk -v t="${CC[ts_step_ns]}" 'BEGIN { k = int(t / 5000000 + 0.5); print (k < 1 ? 1 : k) }')
		note "trigger step: $k period(s) of 5 ms"
		check_near "timestamp step a whole number of 5 ms periods" "$((k * 5000000))" "${CC[ts_step_ns]}" "$((k * 250000))"
		check_near "chip samples per trigger (5 per period)" "$((k * 5))" "$(awk -v s="${CC[span]}" -v n="${CC[samples]}" 'BEGIN { print (s - 1) / (n - 1) }')" "$(awk -v k="$k" 'BEGIN { print k * 0.5 }')"
	else
		not_ok "iio_readdev -t t0 600 samples" "$(tail -n 2 "$f.err" | tr '\n' ' ')"
	fi
	# Back to the own trigger before the hrtimer goes.
	echo "" >"$dev/trigger/current_trigger" 2>/dev/null
fi
check "rmdir hrtimer/t0" rmdir "$HRT/t0"
emul_defaults
detach

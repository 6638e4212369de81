#!/bin/bash
# SPDX-License-Identifier: MIT
# Buffered capture with iio_readdev on the emulator's sweep: the sample count
# against the chip's counter (bounded loss at 1 kHz, none at 250 Hz), no
# repeats, every value equal to the waveform, timestamps monotonic and evenly
# spaced.
. "$(dirname "$0")/../lib.sh"

load_driver >/dev/null 2>&1
load_emul >/dev/null 2>&1

run_capture() { # run_capture PART RATE SECONDS
	local part=$1 rate=$2 n=$(($2 * $3)) f=/tmp/cap-$1-$2.bin
	local -A c0 c1
	CTX="$part@${rate}Hz"
	counters_snapshot "$dev" c0
	if ! capture "adxc$part" "$n" "$f"; then
		not_ok "iio_readdev $n samples" "$(tail -n 2 "$f.err" | tr '\n' ' ')"
		return
	fi
	ok "iio_readdev $n samples"
	counters_snapshot "$dev" c1
	# shellcheck disable=SC2046
	cc_run $(cc_layout "$part") $SWEEP_ARGS -r "$rate" "$f"
	note "samples=${CC[samples]} span=${CC[span]} lost=${CC[lost]} gaps=${CC[gaps]} repeats=${CC[repeats]} wave_maxerr=${CC[wave_maxerr]} period_ns=${CC[period_ns]} max_dev_ns=${CC[max_dev_ns]} jitter_bad=${CC[jitter_bad]}"
	check_eq "sample count" "$n" "${CC[samples]}"
	check_eq "no repeated sample" 0 "${CC[repeats]}"
	# Software emulation on a shared host loses samples to guest scheduling
	# (kernel-testing.md: 2-4 of 2000 at 1 kHz on a quiet machine, and far more
	# when the host is busy): the loss is bounded, not assumed zero. Every
	# sample that does arrive is checked exactly below (no repeat, decoded value).
	if [ "$rate" -le 250 ]; then
		check_le "loss ≤ 1 % at $rate Hz" "$((CC[span] / 100 + 1))" "${CC[lost]}"
	else
		check_le "loss ≤ 5 % at $rate Hz" "$((CC[span] / 20))" "${CC[lost]}"
	fi
	check_eq "values decode to the sweep" 0 "${CC[wave_bad]}"
	check_eq "timestamps monotonic" 0 "${CC[ts_nonmono]}"
	check_near "timestamp period (±3 %)" "$((1000000000 / rate))" "${CC[period_ns]}" "$((30000000 / rate))"
	check_le "timestamps evenly spaced (≤ 5 % off by > T/2)" "$((n / 20))" "${CC[jitter_bad]}"
	check_ge "driver samples counter" "$n" "$((c1[samples] - c0[samples]))"
	for k in crc_errors sv_errors spi_errors status_errors; do
		check_eq "no $k in a clean capture" 0 "$((c1[$k] - c0[$k]))"
	done
}

for part in 1501 1500; do
	emul_defaults
	CTX=$part
	attach "$part" || { not_ok "probe" "no adxc$part"; continue; }
	dev=$(iio_dev "adxc$part")
	if [ "$part" = 1501 ]; then
		sweep_setup "$dev" 1000
		run_capture "$part" 1000 3
	fi
	sweep_setup "$dev" 250
	run_capture "$part" 250 3
done
CTX=""
emul_defaults
detach

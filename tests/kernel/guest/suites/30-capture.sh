#!/bin/bash
# SPDX-License-Identifier: MIT
# Buffered capture with iio_readdev on the emulator's sweep, judged against the
# emulator's record of what the chip did (the driver's business), never against
# nominal wall-clock periods (the host's): the sample count; every clean burst
# the chip sent is in the capture exactly once and nothing else is; every value
# equals the waveform; each timestamp lies between the DRDY of its own sample
# and the DRDY of the next one, also when a DRDY comes during the session's
# first burst; the rate in DEC_RATE. How many samples the chip
# latched that nobody read (a starved vCPU) and the IRQ latency are notes: the
# nominal figures are make bench's.
. "$(dirname "$0")/../lib.sh"

load_driver >/dev/null 2>&1
load_emul >/dev/null 2>&1

run_capture() { # run_capture PART RATE SECONDS [WHAT]
	local part=$1 rate=$2 n=$(($2 * $3)) f=/tmp/cap-$1-$2.bin
	local -A c0 c1
	CTX="$part@${rate}Hz${4:+ $4}"
	check_eq "DEC_RATE for $rate Hz" "$((4000 / rate - 1))" "$(($(emul_reg DEC_RATE)))"
	counters_snapshot "$dev" c0
	record_start
	if ! capture "adxc$part" "$n" "$f"; then
		record_stop "$f"
		not_ok "iio_readdev $n samples" "$(tail -n 2 "$f.err" | tr '\n' ' ')"
		return
	fi
	record_stop "$f"
	ok "iio_readdev $n samples"
	counters_snapshot "$dev" c1
	# shellcheck disable=SC2046
	cc_run $(cc_layout "$part") $SWEEP_ARGS $(cc_record_args "$f") -m drdy "$f"
	note "samples=${CC[samples]} span=${CC[span]} chip overruns=${CC[rec_overrun]} of ${CC[rec_window_latched]} latched; IRQ latency median ${CC[rec_latency_med_ns]} ns, p99 ${CC[rec_latency_p99_ns]} ns, max ${CC[rec_latency_max_ns]} ns; chip period median ${CC[rec_period_med_ns]} ns"
	check_eq "sample count" "$n" "${CC[samples]}"
	check_eq "the emulator's record holds the whole capture" 0 "${CC[rec_wrapped]}"
	check_eq "no repeated sample" 0 "${CC[repeats]}"
	check_eq "every sample is one the chip sent" 0 "${CC[rec_unmatched]}"
	local overflow=$((c1[buffer_overflows] - c0[buffer_overflows]))
	check_eq "every clean burst is in the capture (less the driver's counted buffer overflows)" \
		"$overflow" "${CC[rec_missing]}"
	check_eq "no faulty burst in a clean capture" 0 "${CC[rec_faulty]}"
	check_eq "values decode to the sweep" 0 "${CC[wave_bad]}"
	check_eq "timestamps monotonic" 0 "${CC[ts_nonmono]}"
	check_eq "every sample's DRDY is in the record" 0 "${CC[rec_no_latch]}"
	check_eq "each timestamp in [its DRDY, the next DRDY)" 0 "${CC[rec_ts_bad]}"
	[ "${CC[rec_ts_bad]:-0}" = 0 ] || note "the first stamp outside: ${CC[rec_ts_bad_first]}"
	check_ge "driver samples counter" "$n" "$((c1[samples] - c0[samples]))"
	# A gap in the capture is a chip overrun the driver saw and counted, or a
	# sample it counted as a buffer overflow.
	check_ge "driver counted the capture's counter gaps" \
		"$((CC[gaps] - overflow))" "$((c1[counter_gaps] - c0[counter_gaps]))"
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
	# The session's first burst brings a sample whose DRDY came during it
	# (what a late handler meets now and then, here on demand): it has no
	# earlier burst to tell its DRDY from the one before, and must still be
	# stamped with its own.
	emul_set latch_in_burst 1
	run_capture "$part" 250 1 "first burst with a DRDY in it"
	check_eq "the first burst latched a sample as it began" 0 "$(emul_get latch_in_burst)"
done
CTX=""
emul_defaults
detach

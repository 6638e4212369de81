#!/bin/bash
# SPDX-License-Identifier: MIT
# Faults: bad CRCs and SV=NOK during capture push no sample and are counted;
# SPI errors are counted and the device recovers; a failing self-test or an
# unknown PROD_ID fails the probe with a clear message; a PROD_ID that
# disagrees with the compatible is reported and the detected part wins.
. "$(dirname "$0")/../lib.sh"

load_driver >/dev/null 2>&1
load_emul >/dev/null 2>&1

# fault_during_capture NAME FAULT_FILE VALUE [COUNTER]: 250 Hz sweep capture
# of 3 s; once it streams, set the fault; with COUNTER, clear it again as soon
# as the driver counted 5 of them.
fault_during_capture() {
	local name=$1 file=$2 val=$3 counter=${4:-}
	local f=/tmp/cap-fault-$file.bin pid
	counters_snapshot "$dev" c0
	record_start
	capture adxc1501 750 "$f" &
	pid=$!
	wait_streaming 20 || note "$name: capture not streaming after 20 s"
	emul_set "$file" "$val"
	if [ -n "$counter" ]; then
		wait_counter 5 "$dev" "$counter" 5 || note "$name: fewer than 5 $counter after 5 s"
		emul_set "$file" 0
	fi
	if wait "$pid"; then
		ok "$name: capture completes"
	else
		not_ok "$name: capture completes" "$(tail -n 2 "$f.err" | tr '\n' ' ')"
	fi
	emul_set "$file" 0
	record_stop "$f"
	counters_snapshot "$dev" c1
	# shellcheck disable=SC2046
	cc_run $(cc_layout 1501) $SWEEP_ARGS $(cc_record_args "$f") -m drdy "$f"
	note "$name: samples=${CC[samples]} lost=${CC[lost]} gaps=${CC[gaps]} repeats=${CC[repeats]} wave_bad=${CC[wave_bad]}; record: faulty bursts ${CC[rec_faulty]}, clean bursts missing ${CC[rec_missing]}, chip overruns ${CC[rec_overrun]}; counters $(for k in "${!c1[@]}"; do printf '%s+%d ' "$k" $((c1[$k] - c0[$k])); done)"
	check_eq "$name: no corrupted sample passed on" 0 "${CC[wave_bad]}"
	check_eq "$name: no repeated sample" 0 "${CC[repeats]}"
	check_eq "$name: every sample is one the chip sent" 0 "${CC[rec_unmatched]}"
	# Of what the chip sent, only the faulty bursts (and samples the driver
	# counted as buffer overflows) may be missing.
	check_eq "$name: every clean burst is in the capture" \
		"$((c1[buffer_overflows] - c0[buffer_overflows]))" "${CC[rec_missing]}"
}

emul_defaults
CTX=1501
attach 1501 || { not_ok "probe" "no adxc1501"; exit 0; }
dev=$(iio_dev adxc1501)
sweep_setup "$dev" 250
declare -A c0 c1

fault_during_capture "fault_crc" fault_crc 5
check_eq "fault_crc: 5 CRC errors counted" 5 "$((c1[crc_errors] - c0[crc_errors]))"
check_eq "fault_crc: the 5 corrupted bursts are the ones missing" 5 "${CC[rec_faulty]}"

# The part's NOK shows in the state vector and in the burst's STATUS word.
fault_during_capture "fault_sv_nok" fault_sv_nok 1 sv_errors+status_errors
nok=$((c1[sv_errors] - c0[sv_errors] + c1[status_errors] - c0[status_errors]))
check_ge "fault_sv_nok: counted" 5 "$nok"
check_eq "fault_sv_nok: capture resumes after the fault" 750 "${CC[samples]}"
check_eq "fault_sv_nok: every faulty burst counted, none passed on" "${CC[rec_faulty]}" "$nok"

fault_during_capture "fault_spi_error" fault_spi_error 3
check_eq "fault_spi_error during capture: exactly 3 counted" 3 "$((c1[spi_errors] - c0[spi_errors]))"

emul_defaults
counters_snapshot "$dev" c0
emul_set fault_spi_error 1
if v=$(rd_file "$dev/in_accel_z_raw") && [ -n "$v" ]; then
	not_ok "fault_spi_error: direct read fails" "read gave '$v'"
else
	ok "fault_spi_error: direct read fails"
fi
check_eq "fault_spi_error: device recovers" 16384 "$(rd_file "$dev/in_accel_z_raw")"
counters_snapshot "$dev" c1
check_ge "fault_spi_error: direct read error counted" 1 "$((c1[spi_errors] - c0[spi_errors]))"

# fault_drop_drdy: the part still latches the samples, so the driver sees a
# counter jump.
sweep_setup "$dev" 250
fault_during_capture "fault_drop_drdy" fault_drop_drdy 3
check_ge "fault_drop_drdy: counter gap counted" 1 "$((c1[counter_gaps] - c0[counter_gaps]))"
dropped=$(awk '$5 == 2' "/tmp/cap-fault-fault_drop_drdy.bin.latch" | wc -l)
check_eq "fault_drop_drdy: the emulator dropped 3 pulses" 3 "$dropped"
check_ge "fault_drop_drdy: 3 samples missing" 3 "${CC[lost]}"

# Probe failures.
probe_fails() { # probe_fails NAME FAULT VALUE DMESG_PATTERN
	local name=$1 pat=$4 mark
	detach
	mark="tilt-test: $name $RANDOM"
	echo "$mark" >/dev/kmsg
	emul_set "$2" "$3"
	emul_set part 1501
	emul_set attach 1
	nap 0.5
	if iio_dev adxc1501 >/dev/null || iio_dev adxc1500 >/dev/null; then
		not_ok "$name: probe fails" "an IIO device appeared"
	else
		ok "$name: probe fails"
	fi
	local msg
	msg=$(dmesg | sed -n "/$mark/,\$p" | grep -E "$pat")
	if [ -n "$msg" ]; then
		ok "$name: dmesg says why"
		note "$name: ${msg##*] }"
	else
		not_ok "$name: dmesg says why" "no line matching '$pat' after the attach: $(dmesg | sed -n "/$mark/,\$p" | tail -n 3 | tr '\n' ' ')"
	fi
	detach
	emul_set "$2" 0
}
probe_fails "fault_selftest" fault_selftest 1 'adxc150[01].*[Ss]elf-test'
probe_fails "unknown PROD_ID" prod_id 1234 'adxc150[01].*PROD_ID.*1234'

# PROD_ID 1500 on a part created as adxc1501: the detected part wins.
emul_defaults
emul_set prod_id 1500
emul_set part 1501
emul_set attach 1
if wait_for 5 iio_dev adxc1500; then
	ok "PROD_ID 1500 on an adxc1501 binding: the detected part wins"
else
	not_ok "PROD_ID 1500 on an adxc1501 binding: the detected part wins" \
		"no adxc1500 device: $(ls /sys/bus/iio/devices/ | tr '\n' ' ')"
fi
detach
emul_defaults
# After all the faults, a clean part works again.
if attach 1501 && [ "$(rd_file "$(iio_dev adxc1501)/in_accel_z_raw")" = 16384 ]; then
	ok "clean attach after the faults"
else
	not_ok "clean attach after the faults" "no working adxc1501"
fi
detach

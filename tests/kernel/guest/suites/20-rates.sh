#!/bin/bash
# SPDX-License-Identifier: MIT
# sampling_frequency and filter_low_pass_3db_frequency: every offered value
# round-trips and lands in DEC_RATE / FILT_CTRL, bad values are refused, and
# the emulator's DRDY rate follows sampling_frequency.
. "$(dirname "$0")/../lib.sh"

load_driver >/dev/null 2>&1
load_emul >/dev/null 2>&1
emul_defaults
CTX=1501
attach 1501 || { not_ok "probe" "no adxc1501"; exit 0; }
dev=$(iio_dev adxc1501)

avail=$(rd_file "$dev/sampling_frequency_available")
note "sampling_frequency_available: $avail"
[ -n "$avail" ] && ok "sampling_frequency_available listed" ||
	not_ok "sampling_frequency_available listed" "empty"
bad=""
for f in $avail; do
	echo "$f" >"$dev/sampling_frequency" 2>/dev/null || { bad="$bad write($f)"; continue; }
	got=$(rd_file "$dev/sampling_frequency")
	awk -v a="$got" -v b="$f" 'BEGIN { exit !(a + 0 == b + 0) }' || bad="$bad $f->$got"
	# output data rate = 4000 Hz / (DEC_RATE + 1)
	reg=$(emul_reg DEC_RATE)
	awk -v r="$((reg))" -v f="$f" 'BEGIN { exit !(4000 / (r + 1) == f + 0) }' || bad="$bad $f:DEC_RATE=$reg"
done
[ -z "$bad" ] && ok "every sampling_frequency round-trips into DEC_RATE" ||
	not_ok "every sampling_frequency round-trips into DEC_RATE" "$bad"
if echo 0 >"$dev/sampling_frequency" 2>/dev/null; then
	not_ok "sampling_frequency 0 refused" "accepted"
else
	ok "sampling_frequency 0 refused"
fi

avail=$(rd_file "$dev/filter_low_pass_3db_frequency_available")
note "filter_low_pass_3db_frequency_available: $avail"
check_eq "filter_low_pass_3db_frequency_available" "0 200 100 50 25" "$(echo $avail)"
declare -A FILT=([0]=0 [200]=1 [100]=2 [50]=3 [25]=4)
bad=""
for f in $avail; do
	echo "$f" >"$dev/filter_low_pass_3db_frequency" 2>/dev/null || { bad="$bad write($f)"; continue; }
	got=$(rd_file "$dev/filter_low_pass_3db_frequency")
	[ "$got" = "$f" ] || bad="$bad $f->$got"
	reg=$(emul_reg FILT_CTRL)
	[ "$((reg))" = "${FILT[$f]:-x}" ] || bad="$bad $f:FILT_CTRL=$reg"
done
[ -z "$bad" ] && ok "every filter value round-trips into FILT_CTRL" ||
	not_ok "every filter value round-trips into FILT_CTRL" "$bad"
if echo 123 >"$dev/filter_low_pass_3db_frequency" 2>/dev/null; then
	not_ok "filter 123 Hz refused" "accepted"
else
	ok "filter 123 Hz refused"
fi
echo 0 >"$dev/filter_low_pass_3db_frequency"

# DRDY follows sampling_frequency: in a capture at each rate the chip runs at
# the DEC_RATE the driver wrote and raises DRDY for every sample it latches
# while the buffer runs. The measured pulse rate is the host's business (a
# starved vCPU delivers pulses late): a note here, a figure in make bench.
for rate in 250 1000; do
	CTX="1501@${rate}Hz"
	sweep_setup "$dev" "$rate"
	check_eq "DEC_RATE for $rate Hz" "$((4000 / rate - 1))" "$(($(emul_reg DEC_RATE)))"
	f=/tmp/rate-$rate
	record_start
	capture adxc1501 "$rate" "$f.bin"
	rc=$?
	record_stop "$f"
	check_eq "iio_readdev $rate samples" 0 "$rc"
	# shellcheck disable=SC2046
	cc_run $(cc_layout 1501) $(cc_record_args "$f") -m drdy "$f.bin"
	note "chip period median ${CC[rec_period_med_ns]} ns (nominal $((1000000000 / rate)) ns)"
	nodrdy=0
	while read -r _ c _ _ fl; do
		((fl & 1)) || nodrdy=$((nodrdy + 1))
	done < <(awk -v a="${CC[first_cnt]}" -v b="${CC[last_cnt]}" \
		'(a <= b && $2 >= a && $2 <= b) || (a > b && ($2 >= a || $2 <= b))' "$f.latch")
	check_eq "DRDY raised for every sample latched during the capture" 0 "$nodrdy"
	check_eq "each timestamp in [its DRDY, the next DRDY)" 0 "${CC[rec_ts_bad]}"
done
CTX=1501
emul_defaults
echo 1000 >"$dev/sampling_frequency"
detach

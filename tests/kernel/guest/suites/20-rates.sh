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

# The DRDY rate, from the emulator's drdy counter over 1.5 s inside a capture
# long enough to hold the window even when the guest starts programs slowly.
drdy_above() { [ "$(emul_stat drdy)" -gt "$1" ]; }
for rate in 250 1000; do
	echo "$rate" >"$dev/sampling_frequency"
	timeout 60 iio_readdev -T 10000 -s $((rate * 12)) adxc1501 >/dev/null 2>/tmp/rate.err &
	pid=$!
	d0=$(emul_stat drdy)
	wait_for 10 drdy_above "$((d0 + 10))"
	d0=$(emul_stat drdy)
	t0=$EPOCHREALTIME
	nap 1.5
	d1=$(emul_stat drdy)
	t1=$EPOCHREALTIME
	measured=$(awk -v a="$d0" -v b="$d1" -v s="$t0" -v e="$t1" 'BEGIN { printf "%.1f", (b - a) / (e - s) }')
	note "DRDY at sampling_frequency $rate: $measured Hz"
	# ±20 %: under software emulation a starved vCPU delivers pulses late.
	check_near "DRDY rate at $rate Hz" "$rate" "$measured" "$((rate / 5))"
	kill "$pid" 2>/dev/null
	wait "$pid" 2>/dev/null
done
echo 1000 >"$dev/sampling_frequency"
detach

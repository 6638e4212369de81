# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# The guest test library: checks that print "ok - name" / "not ok - name: reason"
# into the shared result file (run-guest.sh counts them), plus helpers for the
# emulator's debugfs control, the driver's IIO device and the modules.
# Sourced by every suite; a failing check never stops the suite.

: "${TILT_RESULTS:?}" "${TILT_OUT:?}" "${TILT_MODDIR:?}" "${TILT_TOOLS:?}"
RESULT=$TILT_RESULTS/result.txt
TILT_IMGBASE=${TILT_MODDIR%/lib/modules/*}
EMUL=/sys/kernel/debug/adxc150x_emul
DRIVER_KO=$TILT_OUT/driver/adxc1500.ko
EMUL_KO=$TILT_OUT/emulator/adxc150x_emul.ko
CAPTURE_CHECK=$TILT_TOOLS/capture-check
SUITE=${SUITE:-$(basename "${BASH_SOURCE[1]:-$0}" .sh)}
CTX=""

# Under software emulation every exec costs tens of milliseconds (more on a
# busy host): the library sticks to bash builtins where it can.
_line() { echo "$1"; echo "$1" >>"$RESULT"; }
ok() { _line "ok - $SUITE${CTX:+[$CTX]}: $1"; }
not_ok() { _line "not ok - $SUITE${CTX:+[$CTX]}: $1: $2"; }
skip() { _line "ok - $SUITE${CTX:+[$CTX]}: $1 # SKIP $2"; }
note() { _line "# $SUITE${CTX:+[$CTX]}: $*"; }

# A sleep without an exec: read with a timeout on a FIFO nobody writes to.
_nap_fifo=$(mktemp -u /tmp/nap.XXXXXX)
mkfifo "$_nap_fifo" && exec {_nap_fd}<>"$_nap_fifo" && rm -f "$_nap_fifo"
nap() {
	if [ -n "${_nap_fd:-}" ]; then
		read -r -t "$1" -u "$_nap_fd" _ || true
	else
		sleep "$1"
	fi
}

# The first line of a sysfs/debugfs file, or nothing.
rd_file() {
	local v=""
	IFS= read -r v <"$1" 2>/dev/null
	echo "$v"
}

# check NAME CMD...: passes when CMD succeeds; the reason is CMD's last output line.
check() {
	local name=$1 out rc
	shift
	out=$("$@" 2>&1)
	rc=$?
	if [ $rc -eq 0 ]; then
		ok "$name"
	else
		not_ok "$name" "$(echo "$out" | tail -n 3 | tr '\n' ' ' | cut -c1-300)(rc $rc)"
	fi
}

check_eq() { # check_eq NAME EXPECTED ACTUAL
	if [ "$2" = "$3" ]; then ok "$1"; else not_ok "$1" "expected '$2', got '$3'"; fi
}

# Numbers as text, compared numerically: |ACTUAL - EXPECTED| <= TOL. ACTUAL
# must be a decimal number as printf("%g") writes it, exponent included
# (tiltctl prints a roll of 4.8e-15 so); anything else is not near.
is_near() { # is_near ACTUAL EXPECTED TOL
	[[ $1 =~ ^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$ ]] || return 1
	awk -v a="$1" -v e="$2" -v t="$3" 'BEGIN { d = e - a; if (d < 0) d = -d; exit !(d <= t) }'
}

check_near() { # check_near NAME EXPECTED ACTUAL TOL
	if is_near "$3" "$2" "$4"; then
		ok "$1"
	else
		not_ok "$1" "expected $2 ± $4, got '$3'"
	fi
}

_is_int() { [[ $1 =~ ^-?[0-9]+$ ]]; }

check_ge() { # check_ge NAME MIN ACTUAL
	if _is_int "$2" && _is_int "$3"; then
		if (($3 >= $2)); then ok "$1"; else not_ok "$1" "expected ≥ $2, got $3"; fi
	elif awk -v m="$2" -v a="$3" 'BEGIN { exit !(a != "" && a + 0 >= m + 0) }'; then
		ok "$1"
	else
		not_ok "$1" "expected ≥ $2, got '$3'"
	fi
}

check_le() { # check_le NAME MAX ACTUAL
	if _is_int "$2" && _is_int "$3"; then
		if (($3 <= $2)); then ok "$1"; else not_ok "$1" "expected ≤ $2, got $3"; fi
	elif awk -v m="$2" -v a="$3" 'BEGIN { exit !(a != "" && a + 0 <= m + 0) }'; then
		ok "$1"
	else
		not_ok "$1" "expected ≤ $2, got '$3'"
	fi
}

# wait_for SECONDS CMD...: poll until CMD succeeds.
wait_for() {
	local t=$1 i
	shift
	for ((i = 0; i < t * 20; i++)); do
		"$@" >/dev/null 2>&1 && return 0
		nap 0.05
	done
	"$@" >/dev/null 2>&1
}

# --- modules ------------------------------------------------------------------

# The kernel's own modules come from the unpacked image, not from the host.
kmod() { modprobe -d "$TILT_IMGBASE" "$@"; }

# insmod a module of ours after the kernel modules it depends on.
load_ko() { # load_ko FILE [PARAMS...]
	local ko=$1 d
	shift
	[ -f "$ko" ] || { echo "$ko not built"; return 1; }
	for d in $(modinfo -F depends "$ko" | tr ',' ' '); do
		kmod "$d" || return 1
	done
	insmod "$ko" "$@"
}

mod_loaded() { [ -d "/sys/module/$1" ]; }
mod_refcnt() { [ -d "/sys/module/$1" ] && rd_file "/sys/module/$1/refcnt" || echo absent; }

load_driver() { mod_loaded adxc1500 || load_ko "$DRIVER_KO"; }
load_emul() { mod_loaded adxc150x_emul || load_ko "$EMUL_KO" "$@"; }

# --- emulator -----------------------------------------------------------------

emul_set() { echo "$2" >"$EMUL/$1"; }
# wait_latched N: until the emulated part has latched N more samples (at most
# 30 s): its output registers hold the last sample latched, so a changed
# output shows only after the next latch, which a starved guest may delay.
wait_latched() {
	local s0
	s0=$(emul_stat samples)
	_latched() { [ "$(emul_stat samples)" -ge $((s0 + $1)) ]; }
	wait_for 30 _latched "$1"
}
emul_get() { rd_file "$EMUL/$1"; }
# A "key value" line's value from a file.
kv_get() { # kv_get FILE KEY
	local k v
	while read -r k v; do
		[ "$k" = "$2" ] && { echo "$v"; return 0; }
	done <"$1"
	return 1
}
emul_stat() { kv_get "$EMUL/stats" "$1"; }
# A register's value from the emulator's dump (lines "0xAA 0xVVVV name").
emul_reg() {
	local a v n
	while read -r a v n; do
		[ "$n" = "$1" ] && { echo "$v"; return 0; }
	done <"$EMUL/regs"
	return 1
}

# The emulator's own defaults (flat, +1 g on z), sweep off, faults off.
emul_defaults() {
	emul_set accel_x 0
	emul_set accel_y 0
	emul_set accel_z 16384
	emul_set gyro_z 0
	emul_set temp 0
	emul_set waveform static
	emul_set fault_crc 0
	emul_set fault_sv_nok 0
	emul_set fault_spi_error 0
	emul_set fault_selftest 0
	emul_set fault_drop_drdy 0
	emul_set latch_in_burst 0
	emul_set prod_id 0
	emul_set serial_num 0
	emul_set record 0
}

# --- the driver's IIO device ---------------------------------------------------

# The sysfs directory of the IIO device called NAME (first match).
iio_dev() {
	local d
	local n
	for d in /sys/bus/iio/devices/iio:device*; do
		n=""
		read -r n <"$d/name" 2>/dev/null
		[ "$n" = "$1" ] && { echo "$d"; return 0; }
	done
	return 1
}

# attach PART: (re)create the emulated part and wait for the driver to bind it.
attach() {
	local part=$1
	[ "$(emul_get attach)" = 0 ] || emul_set attach 0
	emul_set part "$part"
	emul_set attach 1
	wait_for 5 iio_dev "adxc$part"
}

detach() { [ "$(emul_get attach 2>/dev/null)" = 0 ] || emul_set attach 0; }

dev_counter() { # dev_counter DEVDIR NAME
	kv_get "/sys/kernel/debug/iio/${1##*/}/error_counters" "$2" 2>/dev/null
}

# The scan element count: capture-check needs the number of s16 channels.
scan_data_channels() { # scan_data_channels DEVDIR
	local n=0 f
	for f in "$1"/scan_elements/*_en; do
		case $f in *timestamp_en) continue ;; esac
		n=$((n + 1))
	done
	echo $n
}

# The spi device the driver is bound to (for unbind/bind).
spi_dev_of() { basename "$(readlink -f "$1/..")"; }

# --- buffered capture ------------------------------------------------------------

# capture NAME SAMPLES OUTFILE [iio_readdev options...]: read SAMPLES samples
# of every channel; iio_readdev's stderr goes to OUTFILE.err. Blocks of at most
# 1000 samples (libiio gives the kernel buffer four blocks: seconds of slack
# for a reader the guest schedules late). The timeout only guards against a
# hang: generous, since a starved guest is slow but not wrong.
capture() {
	local name=$1 n=$2 out=$3 b
	shift 3
	b=$((n < 1000 ? n : 1000))
	timeout -k 2 $((n / 10 + 120)) iio_readdev -T 30000 -b "$b" "$@" -s "$n" "$name" \
		>"$out" 2>"$out.err"
}

# The emulator's record of what the chip did (tests/kernel/emulator/record.c):
# record_start empties and starts it, record_stop stops it and copies the two
# logs to PREFIX.latch and PREFIX.burst; cc_record_args prints the matching
# capture-check options.
record_start() { emul_set record 1; }
record_stop() { # record_stop PREFIX
	emul_set record 0
	cat "$EMUL/latch_log" >"$1.latch" && cat "$EMUL/burst_log" >"$1.burst"
}
cc_record_args() { echo "-L $1.latch -B $1.burst"; }

# cc_run ARGS...: run capture-check, its key=value lines land in CC[key].
declare -gA CC
cc_run() {
	local k v
	CC=()
	while IFS='=' read -r k v; do
		CC[$k]=$v
	done < <("$CAPTURE_CHECK" "$@")
}

# capture-check arguments for the part's scan layout (0 x, 1 y, [2 z,] gyro, temp).
cc_layout() { # cc_layout PART
	if [ "$1" = 1501 ]; then echo "-n 5 -c 3 -x 0 -y 1 -z 2"; else echo "-n 4 -c 2 -x 0 -y 1"; fi
}

# The emulator's sweep, filter off, at RATE Hz, for a capture with known values.
sweep_setup() { # sweep_setup DEVDIR RATE
	emul_set sweep_amplitude_mdeg 20000
	emul_set sweep_period 2000
	emul_set waveform sweep
	# The emulator's record is in CLOCK_MONOTONIC (ktime_get); IIO's default
	# is CLOCK_REALTIME.
	echo monotonic >"$1/current_timestamp_clock"
	echo 0 >"$1/filter_low_pass_3db_frequency"
	echo "$2" >"$1/sampling_frequency"
}
SWEEP_ARGS="-a 20000 -p 2000"

# The driver's counters as "name=value ..." (for notes), and their deltas.
counters_snapshot() { # counters_snapshot DEVDIR ASSOC_NAME
	local -n _snap=$2
	local k v
	_snap=()
	while read -r k v; do _snap[$k]=$v; done <"/sys/kernel/debug/iio/${1##*/}/error_counters"
}

# wait_streaming SECONDS: until the emulator has answered 25 more bursts, i.e.
# a capture started in the background really runs (iio_readdev takes seconds
# to start under software emulation).
wait_streaming() {
	local b0
	b0=$(emul_stat bursts)
	_streamed() { [ "$(emul_stat bursts)" -ge $((b0 + 25)) ]; }
	wait_for "$1" _streamed
}

# The sum of driver counters NAME[+NAME...].
dev_counters() { # dev_counters DEVDIR NAMES
	local k sum=0 v
	for k in ${2//+/ }; do
		v=$(dev_counter "$1" "$k")
		sum=$((sum + ${v:-0}))
	done
	echo $sum
}

# wait_counter SECONDS DEVDIR NAMES MIN_DELTA: until driver counters grew.
wait_counter() {
	local t=$1 d=$2 k=$3 min=$4 v0
	v0=$(dev_counters "$d" "$k")
	_grown() { [ "$(dev_counters "$d" "$k")" -ge $((v0 + min)) ]; }
	wait_for "$t" _grown
}

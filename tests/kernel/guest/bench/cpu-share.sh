#!/bin/bash
# SPDX-License-Identifier: MIT
# make bench in the guest, not a test suite (scripts/bench.sh boots a kernel
# with TILT_GUEST_SUITE_DIR pointing here): what following the emulated part
# costs tiltd at 1 kHz buffered and Debian's iio-sensor-proxy polling it, on the
# same part in the same guest, over the same window while the part is turned
# through four attitudes both follow. Per process: CPU time (the first field of
# /proc/PID/task/*/schedstat, ns, summed over the threads) at the start and end
# of the window, how often it ran (the third), utime + stime in clock ticks as a
# cross-check, and peak RSS (VmHWM); for context the guest's whole CPU in the
# window (/proc/stat), also in a window where nobody reads the part. The guest
# vCPU is emulated (TCG) on a shared host: absolute figures mean little, the
# ratio between the two is the figure. Nothing here is asserted but that both
# ran and followed the part; the figures go to results/cpu-share.txt.
#
# The two run one after the other, not together: the driver refuses raw reads
# (-EBUSY) while the buffer is enabled, as mainline IIO drivers do, so the
# proxy's polling cannot run beside tiltd's capture.
# shellcheck source=../lib.sh
. "$(dirname "$0")/../lib.sh"
# shellcheck source=../tiltd-lib.sh
. "$(dirname "$0")/../tiltd-lib.sh"
# shellcheck source=../udevd-lib.sh
. "$(dirname "$0")/../udevd-lib.sh"
# shellcheck source=../../../lib/system-bus.sh
. "$(dirname "$0")/../../../lib/system-bus.sh"
# shellcheck source=../proxy-lib.sh
. "$(dirname "$0")/../proxy-lib.sh"
# shellcheck disable=SC2034 # CTX is lib.sh's check context

WORK=/run/tilt-bench
RATE=1000
WINDOW=30
FIG=$TILT_RESULTS/cpu-share.txt
TILTD_PID=""
: >"$FIG"

missing=$(proxy_missing)
for b in "$TILTD" "$TILTCTL"; do
	[ -x "$b" ] || missing="$missing $b"
done
if [ -n "$missing" ]; then
	not_ok "cpu-share" "missing:$missing (make userspace; scripts/deps.sh kernel)"
	echo "error=missing:$missing" >>"$FIG"
	exit 0
fi

cleanup() {
	stop_pid "$TILTD_PID"
	proxy_stop
	udevd_stop
	stop_pid "$DBUS_PID"
	TILTD_PID="" DBUS_PID=""
	keep_logs cpu-share
}
trap cleanup EXIT
mkdir -p "$WORK/state"

# --- measuring, with builtins only (an exec costs tens of ms here) ---------------

# task_snap NS_VAR RUNS_VAR PID: for each of PID's threads, keyed PID/TID, the
# ns it has been on a CPU and the times it ran (/proc/PID/task/TID/schedstat:
# ns on a CPU, ns waiting to run, times run). Per thread, because a thread
# that ends takes its time with it: the window's time is what the threads
# alive at its end ran since its start (or since they began).
task_snap() {
	local -n _ns=$1 _runs=$2
	local f ns _d runs t
	for f in /proc/"$3"/task/*/schedstat; do
		read -r ns _d runs <"$f" 2>/dev/null || continue
		t=${f%/schedstat}
		_ns[$3/${t##*/}]=$ns
		_runs[$3/${t##*/}]=$runs
	done
}
# proc_ticks VAR PID: "utime stime" of /proc/PID/stat, clock ticks (10 ms),
# ended threads included: the coarse cross-check, and user against kernel.
proc_ticks() {
	local -n _t=$1
	local l a
	read -r l <"/proc/$2/stat"
	read -ra a <<<"${l##*) }"
	_t="${a[11]} ${a[12]}"
}
# guest_ticks VAR_BUSY VAR_TOTAL: the guest's CPU ticks (/proc/stat), busy
# being all but idle and iowait.
guest_ticks() {
	local -n _busy=$1 _total=$2
	local t i=0 f
	read -r _ t <"/proc/stat"
	_busy=0 _total=0
	for f in $t; do
		i=$((i + 1))
		# user nice system idle iowait irq softirq steal (guest time is in user)
		[ $i -le 8 ] || break
		_total=$((_total + f))
		[ $i = 4 ] || [ $i = 5 ] || _busy=$((_busy + f))
	done
}
hwm_kb() { kv_get "/proc/$1/status" VmHWM: | { read -r v _ && echo "$v"; }; }

# The attitudes of the window: the gravity vector 45° off flat towards each
# edge in turn (16384 LSB per g, identity mount matrix). monitor-sensor sees
# the four screen orientations of 75-sensor-proxy; tiltd, pitch and roll of
# ±45°.
STEPS=("normal 0 -45 0 -11585 11585" "left-up 45 0 11585 0 11585"
	"bottom-up 0 45 0 11585 11585" "right-up -45 0 -11585 0 11585")
set_step() { # set_step INDEX
	local _o _p _r x y z
	read -r _o _p _r x y z <<<"${STEPS[$1]}"
	emul_set accel_x "$x"
	emul_set accel_y "$y"
	emul_set accel_z "$z"
}

# window PHASE NAME=PID...: the window, the part turned through the four
# attitudes (it rests at the last one before and after); one line per process
# and one for the guest into $FIG.
window() {
	local phase=$1 p pid i k ns runs n0 n1 gone u0 s0 u1 s1
	shift
	local -A ns0=() runs0=() ns1=() runs1=() k0=()
	local b0 t0 b1 t1 w0 w1 step
	printf -v step '%d.%03d' $((WINDOW * 250 / 1000)) $((WINDOW * 250 % 1000))
	for p in "$@"; do
		pid=${p#*=}
		task_snap ns0 runs0 "$pid"
		proc_ticks k "$pid"
		k0[$pid]=$k
	done
	guest_ticks b0 t0
	w0=${EPOCHREALTIME/./}
	for i in 0 1 2 3; do
		set_step $i
		nap "$step"
	done
	w1=${EPOCHREALTIME/./}
	guest_ticks b1 t1
	for p in "$@"; do
		task_snap ns1 runs1 "${p#*=}"
	done
	for p in "$@"; do
		pid=${p#*=}
		ns=0 runs=0 n0=0 n1=0 gone=0
		for i in "${!ns1[@]}"; do
			[[ $i == "$pid/"* ]] || continue
			n1=$((n1 + 1))
			ns=$((ns + ns1[$i] - ${ns0[$i]:-0}))
			runs=$((runs + runs1[$i] - ${runs0[$i]:-0}))
		done
		for i in "${!ns0[@]}"; do
			[[ $i == "$pid/"* ]] || continue
			n0=$((n0 + 1))
			[ -n "${ns1[$i]:-}" ] || gone=$((gone + 1))
		done
		proc_ticks k "$pid"
		read -r u0 s0 <<<"${k0[$pid]}"
		read -r u1 s1 <<<"$k"
		echo "phase=$phase proc=${p%%=*} pid=$pid cpu_ns=$ns runs=$runs" \
			"ticks=$((u1 + s1 - u0 - s0)) sys_ticks=$((s1 - s0))" \
			"wall_ns=$(((w1 - w0) * 1000)) hwm_kb=$(hwm_kb "$pid")" \
			"threads=$n0/$n1 ended=$gone" >>"$FIG"
	done
	echo "phase=$phase proc=guest busy_ticks=$((b1 - b0)) total_ticks=$((t1 - t0))" \
		"wall_ns=$(((w1 - w0) * 1000))" >>"$FIG"
	note "$phase: window $(((w1 - w0) / 1000)) ms, guest busy $((b1 - b0)) of $((t1 - t0)) ticks"
}

# --- the part, udevd, the bus ----------------------------------------------------------

check "driver loads" load_driver
check "emulator loads" load_emul
emul_defaults
attach 1501 || { not_ok "probe" "no adxc1501 after attach"; exit 0; }
dev=$(iio_dev adxc1501)
if ! udevd_start "$WORK/udevd.log"; then
	not_ok "udevd starts" "$(tail -n 3 "$WORK/udevd.log" | tr '\n' ' ')"
	exit 0
fi
udevd_trigger iio
ok "udevd runs with the installed rules"
system_bus_start "$WORK" /etc/dbus-1/system.d/net.hadess.SensorProxy.conf \
	"$TILT_ROOT/systemd/org.tiltd.Tilt1.conf" ||
	{ not_ok "system-like bus" "$(tail -n 2 "$WORK/dbus.log")"; exit 0; }
ok "a system-like bus with the proxy's and tiltd's policies"
echo "window_s=$WINDOW rate_hz=$RATE kernel=$(uname -r) cpus=$(nproc)" >>"$FIG"

# --- nobody reading: the guest's own load ------------------------------------------------

CTX=idle
set_step 3
window idle "dbus-daemon=$DBUS_PID"

# --- iio-sensor-proxy, polling, with monitor-sensor holding the claim -------------------

# As its systemd unit runs it: no debug messages.
CTX=iio-sensor-proxy
set_step 3
if proxy_start "$WORK"; then
	ok "monitor-sensor: iio-sensor-proxy has an accelerometer"
	nap 2 # start-up is not the steady state
	window proxy "iio-sensor-proxy=$PROXY_PID" "monitor-sensor=$MONITOR_PID" \
		"dbus-daemon=$DBUS_PID"
	if poll 30 orientation_is "$WORK" right-up; then
		ok "iio-sensor-proxy followed the part (right-up last)"
	else
		not_ok "iio-sensor-proxy followed the part (right-up last)" "last: '$(last_orientation "$WORK")'"
	fi
	note "monitor-sensor saw: $(sed -n 's/.*orientation changed: //p' "$WORK/monitor.log" | tr '\n' ' ')"
else
	not_ok "monitor-sensor: iio-sensor-proxy has an accelerometer" \
		"$(tail -n 3 "$WORK/monitor.log" | tr '\n' ' ') proxy: $(tail -n 3 "$WORK/proxy.log" | tr '\n' ' ')"
fi
proxy_stop

# --- tiltd at 1 kHz, buffered ----------------------------------------------------------------

CTX=tiltd
set_step 3
state_is() { [ "$(prop SensorState)" = "$1" ]; }
start_tiltd bench --uri=local: --device=tilt-emul
if poll 60 state_is running; then
	ok "tiltd runs on the emulated part"
	check_eq "the buffer is enabled (tiltd captures through /dev)" 1 "$(rd_file "$dev/buffer/enable")"
	check_near "the driver's sampling_frequency is $RATE Hz" "$RATE" "$(rd_file "$dev/sampling_frequency")" 0.5
	nap 2
	bursts0=$(emul_stat bursts)
	window tiltd "tiltd=$TILTD_PID" "dbus-daemon=$DBUS_PID"
	bursts1=$(emul_stat bursts)
	echo "phase=tiltd proc=emulator bursts=$((bursts1 - bursts0))" >>"$FIG"
	# To read tiltd's runs per second against: the IIO core wakes a reader's
	# poll on every sample it pushes, whatever the watermark
	# (iio_push_to_buffer() in industrialio-buffer.c).
	echo "phase=tiltd proc=buffer watermark=$(rd_file "$dev/buffer/watermark")" \
		"length=$(rd_file "$dev/buffer/length")" >>"$FIG"
	note "the emulator answered $((bursts1 - bursts0)) bursts in the window"
	pitch_near() { is_near "$(prop Pitch)" -45 1; }
	if poll 30 pitch_near; then
		ok "tiltd followed the part (pitch -45° last)"
	else
		not_ok "tiltd followed the part (pitch -45° last)" "Pitch $(prop Pitch): $(tiltd_log)"
	fi
else
	not_ok "tiltd runs on the emulated part" "SensorState '$(prop SensorState)': $(tiltd_log)"
fi
stop_pid "$TILTD_PID"
TILTD_PID=""

CTX=""
cleanup
emul_defaults
detach
check "driver unloads" rmmod adxc1500
check "emulator unloads" rmmod adxc150x_emul

#!/bin/bash
# SPDX-License-Identifier: MIT
# tiltd end to end on the driver: the emulator's static tilt, read by the
# driver, through libiio (local: and iiod's ip:), tiltd's pipeline and D-Bus, as
# tiltctl shows it; the slope alarm on the emulator's GPIO line; the sensor
# going away (unbind, detach) and coming back. tiltd and the clients share a
# private dbus-daemon. The binaries come from ${TILT_BUILD:-<checkout>/build}.
# shellcheck source=../lib.sh
. "$(dirname "$0")/../lib.sh"
# shellcheck source=../tiltd-lib.sh
. "$(dirname "$0")/../tiltd-lib.sh"
# shellcheck disable=SC2034 # CTX is lib.sh's check context

WORK=/run/tilt-e2e
BUS=unix:path=/run/tilt-e2e.sock
RATE=250
DBUS_PID="" TILTD_PID="" IIOD_PID=""

# A suite that cannot run is a failure, never a silent skip: make test builds
# userspace before the kernel tests, so missing binaries mean a broken build.
missing=""
for b in "$TILTD" "$TILTCTL"; do
	[ -x "$b" ] || missing="$missing $b"
done
for t in dbus-daemon iiod; do
	command -v "$t" >/dev/null || missing="$missing $t"
done
if [ -n "$missing" ]; then
	not_ok "tiltd end to end" "missing:$missing (run 'make userspace', or set TILT_BUILD)"
	exit 0
fi
ok "tiltd and tiltctl present in $BUILD"

# The logs live on the guest's tmpfs: keep them with the results.
cleanup() {
	stop_pid "$TILTD_PID"
	stop_pid "$IIOD_PID"
	stop_pid "$DBUS_PID"
	TILTD_PID="" IIOD_PID="" DBUS_PID=""
	keep_logs 70-tiltd
}
trap cleanup EXIT

# Several properties at once into P[name] ("n/a" for NaN).
declare -A P
props() { # props NAME NAME...
	local k v out
	P=()
	out=$(tctl get "$@" 2>&1) || return 1
	while IFS='=' read -r k v; do
		[ -n "$k" ] && P[$k]=$v
	done <<<"$out"
}

has() { [[ $1 == *"$2"* ]]; }
is_number() { [[ $1 =~ ^[-+]?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?$ ]]; }
near() { # near EXPECTED ACTUAL TOL
	is_number "$2" && awk -v e="$1" -v a="$2" -v t="$3" \
		'BEGIN { d = e - a; if (d < 0) d = -d; exit !(d <= t) }'
}
abs_diff() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; printf "%.4f", d }'; }

# The live reading's time (GetSnapshot), µs: the properties hold what was last
# published, which a still part with a deadband does not refresh.
snap_ts() {
	local out
	out=$(timeout -k 2 20 "$TILTCTL" --json status --bus-address="$BUS" 2>/dev/null)
	[[ $out =~ \"Timestamp\":([0-9]+) ]] && echo "${BASH_REMATCH[1]}"
}
# When the emulator's attitude was last set (µs, the guest's realtime clock):
# a fresh reading is one taken after it. (How old a reading is when a program
# started under software emulation gets to it is the host's business.)
ATTITUDE_SET_US=0

state_is() { [ "$(prop SensorState)" = "$1" ]; }
pitch_near() { near "$1" "$(prop Pitch)" "$2"; }
roll_near() { near "$1" "$(prop Roll)" "$2"; }
alarm_is() { [ "$(emul_get alarm)" = "$1" ]; }

# The emulator at rest at PITCH, ROLL (degrees): the specific force in the
# sensor frame (the emulator's mount matrix is the identity) is
# (sin θ, cos θ sin φ, cos θ cos φ) g at 16384 LSB/g.
emul_attitude() { # emul_attitude PITCH ROLL
	local x y z
	read -r x y z < <(awk -v p="$1" -v r="$2" 'BEGIN { k = atan2(0, -1) / 180;
		printf "%.0f %.0f %.0f\n", 16384 * sin(p * k), 16384 * cos(p * k) * sin(r * k),
			16384 * cos(p * k) * cos(r * k) }')
	ATTITUDE_SET_US=${EPOCHREALTIME/./}
	emul_set waveform static
	emul_set accel_x "$x"
	emul_set accel_y "$y"
	emul_set accel_z "$z"
}

stop_tiltd() { # stop_tiltd: SIGTERM ends tiltd cleanly (status 0)
	local rc
	if ! kill -0 "$TILTD_PID" 2>/dev/null; then
		wait "$TILTD_PID" 2>/dev/null
		not_ok "tiltd still running at the end" "exited with $? early: $(tiltd_log)"
		TILTD_PID=""
		return
	fi
	stop_pid "$TILTD_PID"
	rc=$?
	TILTD_PID=""
	check_eq "tiltd exits 0 on SIGTERM" 0 "$rc"
}

# check_attitude PITCH ROLL [WAIT]: tiltd reports the emulator's attitude, as angles
# within the accuracy it claims and, since the emulator's part is ideal (no
# offset, no gain error, no noise), within rounding of the raw values too.
check_attitude() { # check_attitude PITCH ROLL [WAIT_SECONDS]
	local p=$1 r=$2 wait=${3:-30} dp dr ts
	if ! poll "$wait" pitch_near "$p" 1 || ! poll 10 roll_near "$r" 1; then
		props Pitch Roll SensorState
		not_ok "Pitch/Roll follow the emulator to ${p}°/${r}°" \
			"got Pitch=${P[Pitch]:-} Roll=${P[Roll]:-} SensorState=${P[SensorState]:-}"
		return 1
	fi
	# The window refills with the new value after the first sample near it.
	nap $((2 * 100 / RATE + 1))
	props Pitch Roll Accuracy SensorState Averaging
	note "Pitch=${P[Pitch]} Roll=${P[Roll]} Accuracy=${P[Accuracy]} Averaging=${P[Averaging]}"
	check_eq "SensorState running at ${p}°/${r}°" running "${P[SensorState]}"
	if ! is_number "${P[Accuracy]}" || ! near 0 "${P[Accuracy]}" 20; then
		not_ok "Accuracy is a number of degrees" "got '${P[Accuracy]}'"
		return 1
	fi
	ts=$(snap_ts)
	check_ge "live reading is newer than the attitude it shows" "$ATTITUDE_SET_US" "${ts:-}"
	dp=$(abs_diff "$p" "${P[Pitch]}")
	dr=$(abs_diff "$r" "${P[Roll]}")
	check_le "Pitch ${P[Pitch]} within Accuracy ${P[Accuracy]} of ${p}°" \
		"$(awk -v a="${P[Accuracy]}" 'BEGIN { print a + 0.1 }')" "$dp"
	check_le "Roll ${P[Roll]} within Accuracy of ${r}°" \
		"$(awk -v a="${P[Accuracy]}" 'BEGIN { print a + 0.1 }')" "$dr"
	# Rounding the vector to whole LSB moves the angle by < 0.004°.
	check_le "Pitch exact for an ideal part (|Δ| ≤ 0.05°)" 0.05 "$dp"
	check_le "Roll exact for an ideal part (|Δ| ≤ 0.05°)" 0.05 "$dr"
}

# --- setup ---------------------------------------------------------------------

mkdir -p "$WORK/state"
check "driver loads" load_driver
check "emulator loads" load_emul
emul_defaults
attach 1501 || { not_ok "probe" "no adxc1501 after attach"; exit 0; }
dev=$(iio_dev adxc1501)
spi=$(spi_dev_of "$dev")
drv=/sys/bus/spi/drivers/adxc1500

dbus-daemon --session --nofork --nopidfile --address="$BUS" >"$WORK/dbus.log" 2>&1 &
DBUS_PID=$!
if ! poll 10 test -S /run/tilt-e2e.sock; then
	not_ok "private dbus-daemon" "no socket: $(tail -n 2 "$WORK/dbus.log" | tr '\n' ' ')"
	exit 0
fi
ok "private dbus-daemon on $BUS"

# --- local: with the slope alarm -------------------------------------------------

CTX=local
t0=$SECONDS
start_tiltd local --uri=local: --device=tilt-emul \
	--alarm-chip=adxc150x-emul --alarm-line=tilt-alarm \
	--alarm-angle=5 --alarm-hysteresis=1
if ! poll 60 state_is running; then
	not_ok "tiltd runs on the emulated part" "SensorState '$(prop SensorState)': $(tiltd_log)"
	exit 0
fi
ok "tiltd runs on the emulated part ($((SECONDS - t0)) s to running)"
props Sensor CalibrationState SampleRate
note "Sensor='${P[Sensor]}' CalibrationState=${P[CalibrationState]} SampleRate=${P[SampleRate]}"
check "Sensor names the local context" has "${P[Sensor]}" local:
check "Sensor names the label" has "${P[Sensor]}" tilt-emul
check_near "SampleRate is the requested $RATE Hz" "$RATE" "${P[SampleRate]}" 0.5
check_eq "CalibrationState of a fresh state dir" uncalibrated "${P[CalibrationState]}"

# The buffer's fd would wake tiltd for every sample the driver pushes, whatever
# the watermark; tiltd reads it on a clock instead, a batch (RATE/20 samples)
# at a time. Over a quiet window (nobody calls tiltd) its wakeups cannot
# outnumber the clock's expiries, a starved guest only has fewer, with room for
# the liveness timer; woken per sample they would be about RATE a second.
ctxt_switches() {
	local k v n=0
	while read -r k v; do
		[[ $k == *ctxt_switches: ]] && n=$((n + v))
	done <"/proc/$TILTD_PID/status"
	echo "$n"
}
usec_now() { local t=$EPOCHREALTIME; echo $((10#${t/./})); }
b0=$(emul_stat bursts) w0=$(ctxt_switches) u0=$(usec_now)
nap 4
w1=$(ctxt_switches) u1=$(usec_now) b1=$(emul_stat bursts)
# shellcheck disable=SC2017 # the batch is whole samples: RATE/20 rounded up
batch_us=$(((RATE + 19) / 20 * 1000000 / RATE))
note "tiltd ran $((w1 - w0)) times in $(((u1 - u0) / 1000)) ms while the chip sent $((b1 - b0)) bursts (batch clock every $((batch_us / 1000)) ms)"
check_le "tiltd wakes on its batch clock, not per sample" \
	"$((2 * (u1 - u0) / batch_us + 20))" "$((w1 - w0))"

check_attitude 0 0
check_eq "alarm off at level" 0 "$(emul_get alarm)"

out=$(tctl status 2>&1)
rc=$?
check_eq "tiltctl status exit code when running" 0 "$rc"
check "tiltctl status shows State running" grep -qE '^State: +running$' <<<"$out"

emul_attitude 10 -5
check_attitude 10 -5
out=$(tctl status 2>&1)
check "tiltctl status shows Pitch +10.00° ± accuracy" \
	grep -qE '^Pitch: +\+(9\.9[5-9]|10\.0[0-5])° ± [0-9.]+°$' <<<"$out"
check "tiltctl status shows Roll -5.00°" grep -qE '^Roll: +-(4\.9[5-9]|5\.0[0-5])° ' <<<"$out"
if poll 10 alarm_is 1; then ok "alarm on at 10° (beyond 5°)"; else not_ok "alarm on at 10° (beyond 5°)" "alarm $(emul_get alarm)"; fi

# A still, ideal part moves no property beyond the deadband: watch across a
# change of attitude, which must be signalled.
"$TILTCTL" watch --count 2 --timeout 30 --bus-address="$BUS" >"$WORK/watch.out" 2>&1 &
watch_pid=$!
poll 60 watch_subscribed || note "tiltctl watch not subscribed after 60 s"
# Inside the hysteresis band the alarm holds; below angle − hysteresis it drops.
emul_attitude 4.5 0
check_attitude 4.5 0
wait "$watch_pid"
check_eq "tiltctl watch --count 2 sees the change" 0 "$?"
note "watch: $(head -n 1 "$WORK/watch.out" | cut -c1-200)"
check "watch shows Pitch changing" grep -q 'Pitch=' "$WORK/watch.out"
check_eq "alarm held at 4.5° (hysteresis 1°)" 1 "$(emul_get alarm)"
emul_attitude 3 0
if poll 10 alarm_is 0; then ok "alarm off at 3° (below 4°)"; else not_ok "alarm off at 3° (below 4°)" "alarm $(emul_get alarm)"; fi
# Roll counts as much as pitch.
emul_attitude 0 -7
if poll 15 alarm_is 1; then ok "alarm on at roll -7°"; else not_ok "alarm on at roll -7°" "alarm $(emul_get alarm) Roll $(prop Roll)"; fi
emul_attitude 0 0
if poll 15 alarm_is 0; then ok "alarm off at level again"; else not_ok "alarm off at level again" "alarm $(emul_get alarm)"; fi

# Leaving with the alarm asserted, the line must drop: nobody else will.
emul_attitude 10 0
poll 20 alarm_is 1
stop_tiltd
if poll 5 alarm_is 0; then ok "alarm released when tiltd exits"; else not_ok "alarm released when tiltd exits" "alarm $(emul_get alarm)"; fi
note "phase took $((SECONDS - t0)) s"

# --- the same through iiod ---------------------------------------------------------

CTX=iiod
ip link set lo up 2>/dev/null || busybox ip link set lo up
iiod >"$WORK/iiod.log" 2>&1 &
IIOD_PID=$!
emul_attitude 10 0
t0=$SECONDS

# libiio's own tools over the network, as a remote user would run them: the
# device and its channels listed, and samples that are the emulator's.
if poll 30 iio_info -u ip:127.0.0.1; then
	out=$(timeout -k 2 60 iio_info -u ip:127.0.0.1 2>&1)
	check "iio_info over iiod lists adxc1501" grep -q 'adxc1501' <<<"$out"
	check "iio_info over iiod lists accel_x, accel_z, temp" \
		bash -c 'grep -q "accel_x" <<<"$1" && grep -q "accel_z" <<<"$1" && grep -q "temp" <<<"$1"' _ "$out"
	# Static at 10° nose up, an ideal part: x = 16384 sin 10° = 2845, y = 0,
	# z = 16384 cos 10° = 16135, 16-bit big-endian in the scan.
	timeout -k 2 120 iio_readdev -u ip:127.0.0.1 -T 30000 -b 16 -s 64 adxc1501 \
		accel_x accel_y accel_z >"$WORK/readdev.bin" 2>"$WORK/readdev.err"
	check_eq "iio_readdev over iiod: exit status" 0 "$?"
	check_eq "iio_readdev over iiod: 64 samples of 3 channels" 384 "$(stat -c %s "$WORK/readdev.bin")"
	vals=$(od -An -v -t d2 --endian=big -w6 "$WORK/readdev.bin" | sort -u | tr -s ' ' | sed 's/^ //')
	check_eq "iio_readdev over iiod: every sample is the emulator's (x y z)" "2845 0 16135" "$vals"
else
	not_ok "iio_info over iiod" "no answer from iiod: $(tail -n 2 "$WORK/iiod.log" | tr '\n' ' ')"
fi
start_tiltd iiod --uri=ip:127.0.0.1 --device=adxc1501
if poll 45 state_is running; then
	ok "tiltd runs over iiod ($((SECONDS - t0)) s to running)"
	props Sensor SampleRate
	note "Sensor='${P[Sensor]}' SampleRate=${P[SampleRate]}"
	check "Sensor names the ip: context" has "${P[Sensor]}" ip:127.0.0.1
	check_attitude 10 0
	emul_attitude -10 0
	check_attitude -10 0
	out=$(tctl status 2>&1)
	check "tiltctl status shows Pitch -10.00° over iiod" \
		grep -qE '^Pitch: +-(9\.9[5-9]|10\.0[0-5])° ± [0-9.]+°$' <<<"$out"
else
	timeout -k 2 30 iio_info -u ip:127.0.0.1 >"$WORK/iio_info-ip.log" 2>&1
	note "iio_info -u ip:127.0.0.1: status $?, $(grep -c 'iio:device' "$WORK/iio_info-ip.log") devices"
	not_ok "tiltd runs over iiod" "SensorState '$(prop SensorState)': $(tiltd_log) iiod: $(tail -n 2 "$WORK/iiod.log" | tr '\n' ' ')"
fi
stop_tiltd
stop_pid "$IIOD_PID"
IIOD_PID=""
note "phase took $((SECONDS - t0)) s"

# --- the sensor goes away and comes back ---------------------------------------

# sensor_cycle HOW GONE_CMD BACK_CMD
sensor_cycle() {
	local how=$1 gone=$2 back=$3 t ts0 ts1 w
	CTX="local/$how"
	# Below the alarm angle before, beyond it after: the alarm after the
	# return can only come from the new part's readings.
	emul_attitude 2 0
	poll 30 pitch_near 2 1
	poll 10 alarm_is 0
	t=$SECONDS
	eval "$gone"
	# w: how long to wait for the recovery; short when the loss went unseen,
	# so the suite still ends (and cleans up) within its timeout.
	w=20
	if poll 15 state_is no-sensor; then
		ok "SensorState no-sensor after $how ($((SECONDS - t)) s)"
	else
		not_ok "SensorState no-sensor after $how" "SensorState '$(prop SensorState)'"
		w=5
	fi
	props Pitch Roll Accuracy
	check_eq "Pitch not available without a sensor" n/a "${P[Pitch]}"
	out=$(tctl status 2>&1)
	check_eq "tiltctl status exit code without a sensor" 3 "$?"
	note "alarm line without a sensor: $(emul_get alarm)"
	check "tiltd survives the sensor loss" kill -0 "$TILTD_PID"

	emul_attitude -8 3
	t=$SECONDS
	eval "$back"
	if poll "$w" state_is running; then
		# Still "running" from before when the loss went unseen: no news.
		if [ "$w" = 20 ]; then
			ok "SensorState running again ($((SECONDS - t)) s)"
		else
			note "SensorState running, but it never left running"
		fi
	else
		not_ok "SensorState running again" "SensorState '$(prop SensorState)': $(tiltd_log)"
		return
	fi
	# Readings again: the new part's attitude, and time moving on.
	check_attitude -8 3 "$w"
	ts0=$(snap_ts)
	nap 1
	ts1=$(snap_ts)
	check_ge "live Timestamp advances after $how" "$((${ts0:-0} + 1))" "${ts1:-}"
	if poll "$w" alarm_is 1; then ok "alarm on at -8° after $how"; else not_ok "alarm on at -8° after $how" "alarm $(emul_get alarm)"; fi
}
# tiltd started before the part exists: no-sensor, then running once it
# appears (the reconnect path without a loss to notice first).
CTX=local/late
t0=$SECONDS
detach
emul_attitude 2 0
start_tiltd local2 --uri=local: --device=tilt-emul \
	--alarm-chip=adxc150x-emul --alarm-line=tilt-alarm \
	--alarm-angle=5 --alarm-hysteresis=1
if poll 60 state_is no-sensor; then
	ok "SensorState no-sensor before the part exists"
else
	not_ok "SensorState no-sensor before the part exists" "SensorState '$(prop SensorState)': $(tiltd_log)"
fi
check_eq "Pitch not available before the part exists" n/a "$(prop Pitch)"
tctl status >/dev/null 2>&1
check_eq "tiltctl status exit code before the part exists" 3 "$?"
attach 1501
dev=$(iio_dev adxc1501)
spi=$(spi_dev_of "$dev")
CTX=local
if poll 30 state_is running; then
	ok "tiltd runs once the part appears ($((SECONDS - t0)) s)"
	check_attitude 2 0 20
	sensor_cycle unbind "echo $spi >$drv/unbind" "echo $spi >$drv/bind"
	sensor_cycle detach "emul_set attach 0" "attach 1501"
else
	not_ok "tiltd runs once the part appears" "SensorState '$(prop SensorState)': $(tiltd_log)"
fi
CTX=local
stop_tiltd
note "phase took $((SECONDS - t0)) s"

# --- the part's identity bound to its calibration --------------------------------------

# A zero calibration of this part, then another part (another serial) in its
# place: tiltd must not apply the calibration to it, must say so, and must keep
# the file; the first part back gets its calibration again.
cal_state() { prop CalibrationState; }
cal_state_is() { [ "$(cal_state)" = "$1" ]; }
cal_refused() { [[ $(cal_state) == refused:* ]]; }
rebind() { echo "$spi" >"$drv/unbind" && echo "$spi" >"$drv/bind"; }
CTX=local/identity
t0=$SECONDS
dev=$(iio_dev adxc1501)
spi=$(spi_dev_of "$dev")
emul_attitude 0 0
rm -f "$WORK/state/calibration.json"
start_tiltd ident --uri=local: --device=tilt-emul
if poll 60 state_is running; then
	serial_a=$(cat "$dev/serialnumber")
	out=$(tctl cal capture level --samples 200 --yes 2>&1)
	rc=$?
	check_eq "level capture over the bus" 0 "$rc"
	[ "$rc" = 0 ] || note "cal capture: $(tail -n 2 <<<"$out" | tr '\n' ' ')"
	tctl cal compute zero >/dev/null 2>&1
	check_eq "compute zero" 0 "$?"
	tctl cal commit >/dev/null 2>&1
	check_eq "commit" 0 "$?"
	poll 10 cal_state_is zero
	check_eq "CalibrationState zero on part $serial_a" zero "$(cal_state)"
	sum_a=$(md5sum <"$WORK/state/calibration.json")
	check "the calibration names the part's serial" grep -qE "\"serial\": *\"$serial_a\"" "$WORK/state/calibration.json"

	emul_set serial_num 4660
	rebind
	dev=$(iio_dev adxc1501)
	serial_b=$(cat "$dev/serialnumber")
	check "another part after the rebind (serial $serial_b, was $serial_a)" test "$serial_b" != "$serial_a"
	if poll 30 cal_refused; then
		ok "CalibrationState refuses the calibration on part $serial_b"
	else
		not_ok "CalibrationState refuses the calibration on part $serial_b" "CalibrationState '$(cal_state)': $(tiltd_log)"
	fi
	note "CalibrationState on the other part: $(cal_state)"
	check "the refusal names both serials" bash -c '[[ $1 == *"$2"* && $1 == *"$3"* ]]' _ "$(cal_state)" "$serial_a" "$serial_b"
	check "tiltd's log says why" grep -qi "serial" "$TILTD_LOG"
	check_eq "the stored calibration is kept, unchanged" "$sum_a" "$(md5sum <"$WORK/state/calibration.json")"

	emul_set serial_num 0
	rebind
	dev=$(iio_dev adxc1501)
	if poll 30 cal_state_is zero; then
		ok "the first part back: its calibration applied again"
	else
		not_ok "the first part back: its calibration applied again" "CalibrationState '$(cal_state)'"
	fi
else
	not_ok "tiltd runs for the identity checks" "SensorState '$(prop SensorState)': $(tiltd_log)"
fi
stop_tiltd
rm -f "$WORK/state/calibration.json"
note "phase took $((SECONDS - t0)) s"

# --- teardown ------------------------------------------------------------------------

CTX=""
cleanup
emul_defaults
detach
check "driver unloads after tiltd" rmmod adxc1500
check "emulator unloads after tiltd" rmmod adxc150x_emul

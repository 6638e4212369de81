#!/bin/bash
# SPDX-License-Identifier: MIT
# Faults end to end, tiltd on the driver on the emulator: a CRC storm (every
# burst bad for at least 2 s) shows as SensorState fault with no valid reading
# and recovers without a restart; DRDY stopping starves the systemd watchdog
# (tiltd's WATCHDOG=1 datagrams, caught by notify-listen on NOTIFY_SOCKET) and
# is reported; the part unbound during a calibration capture fails it with a
# named error, commits nothing, and the next capture after the rebind works.
# What tiltd did is held to what the emulator recorded, never to the clock.
# shellcheck source=../lib.sh
. "$(dirname "$0")/../lib.sh"
# shellcheck source=../tiltd-lib.sh
. "$(dirname "$0")/../tiltd-lib.sh"
# shellcheck disable=SC2034 # CTX is lib.sh's check context

NOTIFY_LISTEN=$TILT_TOOLS/notify-listen
WORK=/run/tilt-faults
BUS=unix:path=$WORK/bus.sock
NOTIFY=$WORK/notify.sock
RATE=250
# WATCHDOG_USEC: tiltd pings at half of it
WATCHDOG_US=2000000
DBUS_PID="" TILTD_PID="" LISTEN_PID="" WATCH_PID=""

missing=""
for b in "$TILTD" "$TILTCTL" "$NOTIFY_LISTEN"; do
	[ -x "$b" ] || missing="$missing $b"
done
command -v dbus-daemon >/dev/null || missing="$missing dbus-daemon"
if [ -n "$missing" ]; then
	not_ok "faults end to end" "missing:$missing (run 'make userspace', or set TILT_BUILD)"
	exit 0
fi

cleanup() {
	stop_pid "$WATCH_PID"
	stop_pid "$TILTD_PID"
	stop_pid "$LISTEN_PID"
	stop_pid "$DBUS_PID"
	WATCH_PID="" TILTD_PID="" LISTEN_PID="" DBUS_PID=""
	keep_logs 80-faults-e2e
}
trap cleanup EXIT

state_is() { [ "$(prop SensorState)" = "$1" ]; }
is_number() { [[ $1 =~ ^[-+]?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?$ ]]; }
pitch_valid() { is_number "$(prop Pitch)"; }
tiltd_log() { tail -n 3 "$WORK/tiltd.log" 2>/dev/null | tr '\n' ' ' | cut -c1-300; }
lines() { local n=0; [ -f "$1" ] && n=$(wc -l <"$1"); echo "$n"; }
# The lines of FILE after the first N.
since() { tail -n +"$(($2 + 1))" "$1"; }

# tiltctl watch's lines since N name SensorState=fault, and after it running.
watch_saw_fault() { since "$WORK/watch.log" "$1" | grep -qE 'SensorState="?fault'; }
watch_saw_recovery() {
	since "$WORK/watch.log" "$1" | awk '/SensorState="?fault/ { f = 1 } f && /SensorState="?running/ { ok = 1 } END { exit !ok }'
}
# No valid reading is shown between the fault and the recovery: the first
# Pitch after the fault is not available.
watch_pitch_na_in_fault() {
	since "$WORK/watch.log" "$1" | awk '/SensorState="?fault/ { f = 1 }
		f && match($0, /Pitch=[^ ]+/) { p = substr($0, RSTART + 6, RLENGTH - 6); exit !(p ~ /n\/a|nan/) }
		END { if (!f) exit 1 }'
}

# Bursts of a burst log (lines "seq cntr t_ns status flags"): corrupted ones,
# clean ones between the first and the last corrupted, and the storm's span.
storm_stats() { # storm_stats BURST_LOG → "bad clean_inside span_ms"
	awk '{ t[NR] = $3; b[NR] = (int($5 / 4) % 2) }
		END { first = 0; last = 0; bad = 0
			for (i = 1; i <= NR; i++) if (b[i]) { bad++; if (!first) first = i; last = i }
			inside = 0
			for (i = first; first && i <= last; i++) if (!b[i]) inside++
			printf "%d %d %d\n", bad, inside, first ? (t[last] - t[first]) / 1e6 : 0 }' "$1"
}

# --- setup ---------------------------------------------------------------------

rm -rf "$WORK"
mkdir -p "$WORK/state"
declare -A c0 c1
check "driver loads" load_driver
check "emulator loads" load_emul
emul_defaults
attach 1501 || { not_ok "probe" "no adxc1501 after attach"; exit 0; }
dev=$(iio_dev adxc1501)
spi=$(spi_dev_of "$dev")
drv=/sys/bus/spi/drivers/adxc1500

dbus-daemon --session --nofork --nopidfile --address="$BUS" >"$WORK/dbus.log" 2>&1 &
DBUS_PID=$!
"$NOTIFY_LISTEN" "$NOTIFY" >"$WORK/notify.log" 2>"$WORK/notify.err" &
LISTEN_PID=$!
if ! poll 10 test -S "$WORK/bus.sock" || ! poll 10 test -S "$NOTIFY"; then
	not_ok "private dbus-daemon and notify socket" "$(tail -n 2 "$WORK/dbus.log" "$WORK/notify.err" | tr '\n' ' ')"
	exit 0
fi

NOTIFY_SOCKET=$NOTIFY WATCHDOG_USEC=$WATCHDOG_US "$TILTD" --config=/dev/null \
	--bus-address="$BUS" --log=stderr --backend=iio --uri=local: --device=tilt-emul \
	--state-dir="$WORK/state" --sample-rate="$RATE" >"$WORK/tiltd.log" 2>&1 &
TILTD_PID=$!
if ! poll 60 state_is running || ! poll 30 pitch_valid; then
	not_ok "tiltd runs on the emulated part" "SensorState '$(prop SensorState)': $(tiltd_log)"
	exit 0
fi
ok "tiltd runs on the emulated part"
"$TILTCTL" watch --timeout 3000 --bus-address="$BUS" >"$WORK/watch.log" 2>&1 &
WATCH_PID=$!
poll 10 grep -q 'WATCHDOG=1' "$WORK/notify.log"
check "tiltd pings the watchdog while samples flow (WATCHDOG=1 on NOTIFY_SOCKET)" \
	grep -q 'WATCHDOG=1' "$WORK/notify.log"
check "tiltd says READY=1 on NOTIFY_SOCKET" grep -q 'READY=1' "$WORK/notify.log"
poll 60 watch_subscribed || note "tiltctl watch not subscribed after 60 s"

# --- a CRC storm -----------------------------------------------------------------

CTX=crc-storm
t0=$SECONDS
counters_snapshot "$dev" c0
w0=$(lines "$WORK/watch.log")
record_start
# Every answer's CRC bad (the count is only a bound), for at least 2 s; longer
# only while tiltd has not yet shown the fault (a host that starves the guest
# delays its liveness timer, which is no fault of tiltd).
emul_set fault_crc 4000000000
nap 2
poll 20 watch_saw_fault "$w0"
emul_set fault_crc 0
storm_s=$((SECONDS - t0))
if poll 30 watch_saw_recovery "$w0" && poll 30 pitch_valid; then
	ok "recovers: SensorState running and a valid Pitch again"
else
	not_ok "recovers: SensorState running and a valid Pitch again" \
		"SensorState '$(prop SensorState)' Pitch '$(prop Pitch)': $(tiltd_log)"
fi
record_stop "$WORK/storm"
counters_snapshot "$dev" c1
read -r bad inside span_ms < <(storm_stats "$WORK/storm.burst")
crc=$((c1[crc_errors] - c0[crc_errors]))
note "storm: ${storm_s} s by the guest's clock, ${span_ms} ms of corrupted bursts in the record (not asserted); $bad bursts corrupted, driver crc_errors +$crc, samples +$((c1[samples] - c0[samples]))"
check_ge "the emulator corrupted bursts" 1 "$bad"
check_eq "every burst in the storm was corrupted" 0 "$inside"
check_eq "the driver counted every corrupted burst (crc_errors)" "$bad" "$crc"
if watch_saw_fault "$w0"; then ok "SensorState went to fault"; else not_ok "SensorState went to fault" "watch: $(since "$WORK/watch.log" "$w0" | cut -c1-120 | tail -n 3 | tr '\n' ' ')"; fi
check "no valid reading published in the fault (Pitch n/a)" watch_pitch_na_in_fault "$w0"
check "tiltd logged the stall" grep -q 'Sensor stalled' "$WORK/tiltd.log"
check "tiltd logged the samples' return" grep -q 'Sensor delivers samples again' "$WORK/tiltd.log"
check "recovered without a restart: the same tiltd runs" kill -0 "$TILTD_PID"
check_eq "recovered without reopening the device" 1 "$(grep -c 'running:' "$WORK/tiltd.log")"
note "took $((SECONDS - t0)) s"

# --- DRDY stops ---------------------------------------------------------------------

CTX=drdy-stop
t0=$SECONDS
w0=$(lines "$WORK/watch.log")
n0=$(lines "$WORK/notify.log")
record_start
emul_set fault_drop_drdy 4000000000
if poll 30 watch_saw_fault "$w0"; then ok "SensorState fault when DRDY stops"; else not_ok "SensorState fault when DRDY stops" "SensorState '$(prop SensorState)'"; fi
# three watchdog periods of stall
nap $((3 * WATCHDOG_US / 1000000))
emul_set fault_drop_drdy 0
if poll 30 watch_saw_recovery "$w0" && poll 30 pitch_valid; then
	ok "recovers when DRDY comes back"
else
	not_ok "recovers when DRDY comes back" "SensorState '$(prop SensorState)': $(tiltd_log)"
fi
poll 30 bash -c "tail -n +$((n0 + 1)) '$WORK/notify.log' | awk '/STATUS=Running/ { r = 1 } r && /WATCHDOG=1/ { ok = 1 } END { exit !ok }'"
record_stop "$WORK/drdy"
since "$WORK/notify.log" "$n0" >"$WORK/drdy.notify"
# From tiltd's own notifications: its stall report, its report of the return,
# and the pings between them (CLOCK_MONOTONIC ns, the record's clock).
read -r t_stall t_back pings_in after < <(awk '
	!s && /STATUS=Stalled/ { s = $1; next }
	s && !b && /STATUS=Running/ { b = $1; next }
	s && !b && /WATCHDOG=1/ { n++ }
	b && /WATCHDOG=1/ { a++ }
	END { printf "%s %s %d %d\n", s ? s : 0, b ? b : 0, n, a }' "$WORK/drdy.notify")
note "notify: stall reported at ${t_stall} ns, return at ${t_back} ns, $(wc -l <"$WORK/drdy.notify") datagrams"
check_ge "tiltd reported the stall on NOTIFY_SOCKET (STATUS=Stalled…)" 1 "$t_stall"
check_ge "... and the return (STATUS=Running…)" 1 "$t_back"
check_eq "no WATCHDOG=1 while stalled" 0 "$pings_in"
check_ge "WATCHDOG=1 again after the return" 1 "$after"
# The emulator's side: the chip kept latching, DRDY was dropped, and the driver
# read no burst while tiltd called it stalled.
dropped=$(awk '$5 == 2' "$WORK/drdy.latch" | wc -l)
# DRDY back: the first raised after the dropped ones
t_drdy=$(awk 'd && $5 == 1 { print $3; exit } $5 == 2 { d = 1 }' "$WORK/drdy.latch")
bursts_in=$(awk -v s="$t_stall" -v b="${t_drdy:-0}" '$3 > s && $3 < b' "$WORK/drdy.burst" | wc -l)
check_ge "DRDY came back after the stall report (record)" "$t_stall" "${t_drdy:-0}"
check_ge "the chip latched samples without DRDY meanwhile" 1 "$dropped"
check_eq "no burst read between the stall report and the return" 0 "$bursts_in"
check "tiltd logged the stall" bash -c "[ \$(grep -c 'Sensor stalled' '$WORK/tiltd.log') -ge 2 ]"
check_eq "still the same tiltd, the device never reopened" 1 "$(grep -c 'running:' "$WORK/tiltd.log")"
note "took $((SECONDS - t0)) s"

# --- unbound during a calibration capture ---------------------------------------------

CTX=capture-unbind
t0=$SECONDS
capturing() { [ "$(prop Capturing)" = yes ]; }
store=$WORK/state/calibration.json
out=$(timeout -k 2 120 "$TILTCTL" cal capture level --samples 200 --yes --bus-address="$BUS" 2>&1)
check_eq "a first level capture" 0 "$?"
tctl cal compute zero >/dev/null 2>&1
tctl cal commit >/dev/null 2>&1
check_eq "a committed zero calibration to keep" 0 "$?"
sum0=$(md5sum <"$store" 2>/dev/null)
cal0=$(prop CalibrationState)

timeout -k 2 300 "$TILTCTL" cal capture level --samples 5000 --yes --bus-address="$BUS" \
	>"$WORK/capture.log" 2>&1 &
cap_pid=$!
if poll 60 capturing; then
	ok "the capture runs"
else
	not_ok "the capture runs" "Capturing '$(prop Capturing)': $(tail -n 2 "$WORK/capture.log" | tr '\n' ' ')"
fi
nap 1
echo "$spi" >"$drv/unbind"
wait "$cap_pid"
rc=$?
note "capture: $(tail -n 2 "$WORK/capture.log" | tr '\n' ' ' | cut -c1-200)"
check "the capture fails (tiltctl exit $rc)" test "$rc" -ne 0 -a "$rc" -ne 124
check "with the named error org.tiltd.Error.NoSensor" grep -q 'org.tiltd.Error.NoSensor' "$WORK/capture.log"
check_eq "nothing committed: the stored calibration unchanged" "$sum0" "$(md5sum <"$store" 2>/dev/null)"
check_eq "CalibrationState unchanged" "$cal0" "$(prop CalibrationState)"
check_eq "Capturing no after the failure" no "$(prop Capturing)"
echo "$spi" >"$drv/bind"
dev=$(iio_dev adxc1501)
if poll 60 state_is running && poll 30 pitch_valid; then
	timeout -k 2 120 "$TILTCTL" cal capture level --samples 200 --yes --bus-address="$BUS" \
		>"$WORK/capture2.log" 2>&1
	check_eq "the next capture after the rebind works" 0 "$?"
	[ -s "$WORK/capture2.log" ] && note "capture after the rebind: $(tail -n 1 "$WORK/capture2.log" | cut -c1-160)"
else
	not_ok "tiltd running after the rebind" "SensorState '$(prop SensorState)': $(tiltd_log)"
fi
note "took $((SECONDS - t0)) s"

# --- teardown ------------------------------------------------------------------------

CTX=""
stop_pid "$WATCH_PID"
WATCH_PID=""
stop_pid "$TILTD_PID"
check_eq "tiltd exits 0 on SIGTERM" 0 "$?"
TILTD_PID=""
cleanup
emul_defaults
detach
check "driver unloads" rmmod adxc1500
check "emulator unloads" rmmod adxc150x_emul

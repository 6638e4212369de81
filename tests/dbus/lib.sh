# SPDX-License-Identifier: MIT
# Helpers of tests/dbus/run.sh: counting results, the private bus, tiltd's
# lifecycle and one-line property reads. Sourced, not run.

# shellcheck source=tests/lib/system-bus.sh
. "$(dirname "${BASH_SOURCE[0]}")/../lib/system-bus.sh"

passed=0
failed=0
skipped=0
TILTD_PID=
BUS_PID=
tiltd_runs=0

pass() { passed=$((passed + 1)); echo "  ok    $1"; }
fail() { failed=$((failed + 1)); echo "  FAIL  $1"; }
skip() { skipped=$((skipped + 1)); echo "  skip  $1"; }

# check DESCRIPTION COMMAND...: passes when the command succeeds.
check() {
	local what=$1
	shift
	local out
	if out=$("$@" 2>&1); then
		pass "$what"
	else
		fail "$what"
		[ -n "$out" ] && sed 's/^/        /' <<<"$out" | head -n 15
	fi
}

# check_rc DESCRIPTION EXPECTED_RC COMMAND...
check_rc() {
	local what=$1 want=$2
	shift 2
	local out rc
	out=$("$@" </dev/null 2>&1)
	rc=$?
	if [ "$rc" -eq "$want" ]; then
		pass "$what"
	else
		fail "$what (exit $rc, expected $want)"
		[ -n "$out" ] && sed 's/^/        /' <<<"$out" | head -n 15
	fi
}

summary() {
	echo "$passed passed, $failed failed${skipped:+, $skipped skipped}"
	[ "$failed" -eq 0 ]
	exit $?
}

as_nobody() { setpriv --reuid=nobody --regid=nogroup --clear-groups -- "$@"; }

# A bus configured like Debian's system bus (/usr/share/dbus-1/system.conf):
# nothing may be owned or called unless a policy file allows it. Then the
# project's policy, exactly as installed.
start_bus() {
	ADDR="unix:path=$work/bus"
	system_bus_conf "$ADDR" "$src/systemd/org.tiltd.Tilt1.conf" >"$work/bus.conf"
	dbus-daemon --config-file="$work/bus.conf" --nofork --nopidfile >"$work/dbus.log" 2>&1 &
	BUS_PID=$!
	local i
	for i in $(seq 50); do
		[ -S "$work/bus" ] && return 0
		sleep 0.1
	done
	cat "$work/dbus.log" >&2
	return 1
}

stop_bus() {
	[ -n "$BUS_PID" ] || return 0
	kill "$BUS_PID" 2>/dev/null
	wait "$BUS_PID" 2>/dev/null
	BUS_PID=
}

ping_tiltd() {
	gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method org.freedesktop.DBus.Peer.Ping >/dev/null 2>&1
}

# start_tiltd SCENARIO [TILTD_OPTION...]: tiltd on the dummy backend; the state
# directory is the same for every run, so a restart finds the stored calibration.
# TILTD_WRAP (an array: a command tiltd runs under, valgrind) and TILTD_START_S
# (how long it may take to own its name, 15 s) are for tests/valgrind.
TILTD_WRAP=()
TILTD_START_S=15
start_tiltd() {
	STATE=$work/state
	tiltd_runs=$((tiltd_runs + 1))
	local log=$work/tiltd.$tiltd_runs.log
	# An empty configuration file: the command line says everything.
	: >"$work/tiltd.conf"
	"${TILTD_WRAP[@]}" "$tiltd_bin" --config="$work/tiltd.conf" --bus-address="$ADDR" --backend=dummy \
		--dummy-scenario="$1" --state-dir="$STATE" --log=stderr "${@:2}" >"$log" 2>&1 &
	TILTD_PID=$!
	local i
	for i in $(seq $((TILTD_START_S * 10))); do
		if ! kill -0 "$TILTD_PID" 2>/dev/null; then
			sed 's/^/        tiltd: /' "$log"
			TILTD_PID=
			return 1
		fi
		ping_tiltd && { wait_first_reading; return 0; }
		sleep 0.1
	done
	sed 's/^/        tiltd: /' "$log"
	return 1
}

# tiltd owns its name before its first averaged batch, and Pitch is NaN ("not
# available") until then. Checks read values right after a start, so the start
# waits for that first reading rather than the checks for a fixed time (a loaded
# machine or a sanitized tiltd takes longer than any sleep). A scenario without a
# reading (a fault, a vanished part) ends the wait once SensorState says so; the
# wait itself never fails a test.
wait_first_reading() {
	local i
	for i in $(seq $((TILTD_START_S * 10))); do
		case $(prop_busctl Pitch 2>/dev/null) in '' | nan | -nan) ;; *) return 0 ;; esac
		case $(prop_busctl SensorState 2>/dev/null) in '' | '"running"') ;; *) return 0 ;; esac
		sleep 0.1
	done
}

stop_tiltd() {
	[ -n "$TILTD_PID" ] || return 0
	kill -TERM "$TILTD_PID" 2>/dev/null
	wait "$TILTD_PID" 2>/dev/null
	TILTD_PID=
	# The name is gone once the bus noticed the disconnect.
	local i
	for i in $(seq 50); do
		ping_tiltd || return 0
		sleep 0.1
	done
}

# SIGHUP re-reads the configuration and the calibration; the loop goes on.
reload_tiltd() {
	local log=$work/tiltd.$tiltd_runs.log i
	kill -HUP "$TILTD_PID" || return 1
	for i in $(seq 50); do
		grep -q "Reloaded $work/tiltd.conf and the calibration" "$log" && break
		sleep 0.1
	done
	grep -q "Reloaded $work/tiltd.conf and the calibration" "$log" || { cat "$log"; return 1; }
	"$TILTCTL" get SensorState --bus-address="$ADDR" | grep -qx running
}

# SIGTERM ends the event loop (sd-event's signal exit), not the default action.
# Run in the script's own shell (tiltd is its child): sets TILTD_RC.
term_tiltd() {
	TILTD_RC=none
	[ -n "$TILTD_PID" ] || return 0
	kill -TERM "$TILTD_PID"
	wait "$TILTD_PID"
	TILTD_RC=$?
	TILTD_PID=
}

# Property values: through busctl, gdbus (GVariant text) and tiltctl.
prop_busctl() {
	busctl --address="$ADDR" get-property org.tiltd.Tilt1 /org/tiltd/Tilt1 org.tiltd.Tilt1 "$1" |
		cut -d' ' -f2-
}
prop_gdbus() {
	gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method org.freedesktop.DBus.Properties.Get org.tiltd.Tilt1 "$1" |
		sed -E 's/^\(<(.*)>,\)$/\1/'
}
prop_value() { "$TILTCTL" get "$1" --bus-address="$ADDR"; }

# near VALUE TARGET TOLERANCE
near() {
	python3 -c 'import sys, math
v, t, tol = map(float, sys.argv[1:])
assert math.isfinite(v) and math.isfinite(tol) and tol > 0, (v, tol)
assert abs(v - t) <= tol, f"{v} is not within ±{tol} of {t}"' "$@"
}

snapshot_has_keys() {
	gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method org.tiltd.Tilt1.GetSnapshot >"$work/snapshot.txt" || return 1
	local k
	for k in Pitch Roll Accuracy Temperature YawRate Stationary CalibrationState \
		SampleRate Averaging SensorState Timestamp Sensor; do
		grep -q "'$k':" "$work/snapshot.txt" || { echo "no $k in $(cat "$work/snapshot.txt")"; return 1; }
	done
}

# signal_rate_within RATE SECONDS: PropertiesChanged counted with gdbus monitor.
signal_rate_within() {
	local rate=$1 secs=$2
	timeout "$secs" gdbus monitor --address "$ADDR" --dest org.tiltd.Tilt1 \
		--object-path /org/tiltd/Tilt1 >"$work/monitor.txt" 2>&1
	local n
	n=$(grep -c 'org.freedesktop.DBus.Properties.PropertiesChanged' "$work/monitor.txt")
	echo "$n PropertiesChanged in $secs s (bound $rate/s)"
	# One more than rate·time: the window may start just after an emission.
	[ "$n" -ge 1 ] && [ "$n" -le $((rate * secs + 1)) ]
}

# gdbus_error_is ERROR_NAME METHOD [ARG...]: the call fails with that D-Bus error.
gdbus_error_is() {
	local want=$1 method=$2
	shift 2
	local out
	if out=$(gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method "$method" "$@" 2>&1); then
		echo "succeeded: $out"
		return 1
	fi
	grep -q "GDBus.Error:$want:" <<<"$out" || { echo "$out"; return 1; }
}
# The reply to a capture on a vibrating part (--capture-timeout=2): the named
# error with the capture's own reason, well within gdbus's 20 s.
capture_fails_for_motion() {
	local out
	if out=$(gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--timeout 20 --method org.tiltd.Tilt1.Calibration.Capture level 100 2>&1); then
		echo "succeeded: $out"
		return 1
	fi
	grep -q "GDBus.Error:org.tiltd.Error.NotStationary: capture at level failed: the part kept moving for 2 s" \
		<<<"$out" || { echo "$out"; return 1; }
}
gdbus_error_is_as_nobody() {
	local want=$1 method=$2
	shift 2
	local out
	if out=$(as_nobody gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 \
		--object-path /org/tiltd/Tilt1 --method "$method" "$@" 2>&1); then
		echo "succeeded: $out"
		return 1
	fi
	grep -q "GDBus.Error:$want:" <<<"$out" || { echo "$out"; return 1; }
}

check_sysusers() {
	local root=$work/sysusers-root
	mkdir -p "$root/etc"
	systemd-sysusers --root="$root" "$src/systemd/tiltd.sysusers" || return 1
	grep -q '^tiltd:[^:]*:[0-9]*:[0-9]*:.*:/usr/sbin/nologin$' "$root/etc/passwd" &&
		grep -q '^tiltd:' "$root/etc/group" && grep -q '^tilt:' "$root/etc/group"
}

# The helper on a fake IIO sysfs directory: the attributes tiltd writes become
# group-writable, the rest (calibration bias, channel types, name) stays root's.
check_udev_helper() {
	local d=$work/sysfs/iio:device0 f
	mkdir -p "$d/buffer" "$d/scan_elements" "$d/trigger"
	for f in buffer/enable buffer/length scan_elements/in_accel_x_en scan_elements/in_accel_x_type \
		trigger/current_trigger sampling_frequency in_accel_x_calibbias name; do
		: >"$d/$f"
		chmod 0644 "$d/$f"
	done
	TILTD_GROUP=nogroup "$src/udev/tiltd-sysfs-access" "$d" || return 1
	for f in buffer/enable buffer/length scan_elements/in_accel_x_en trigger/current_trigger \
		sampling_frequency; do
		[ "$(stat -c '%G %a' "$d/$f")" = "nogroup 664" ] || { echo "$f: $(stat -c '%G %a' "$d/$f")"; return 1; }
	done
	for f in scan_elements/in_accel_x_type in_accel_x_calibbias name; do
		[ "$(stat -c '%G %a' "$d/$f")" = "root 644" ] || { echo "$f: $(stat -c '%G %a' "$d/$f")"; return 1; }
	done
}

check_install() {
	local dest=$work/destdir f
	DESTDIR=$dest cmake --install "$build" --prefix /usr >"$work/install.log" 2>&1 ||
		{ cat "$work/install.log"; return 1; }
	for f in usr/sbin/tiltd usr/bin/tiltctl usr/lib/systemd/system/tiltd.service \
		usr/lib/sysusers.d/tiltd.conf usr/share/dbus-1/system.d/org.tiltd.Tilt1.conf \
		usr/share/dbus-1/system-services/org.tiltd.Tilt1.service \
		usr/share/dbus-1/interfaces/org.tiltd.Tilt1.xml usr/lib/udev/rules.d/60-tiltd.rules \
		usr/lib/udev/tiltd-sysfs-access usr/lib/udev/tiltd-gpiochip-label etc/tiltd/tiltd.conf; do
		[ -f "$dest/$f" ] || { echo "missing /$f"; return 1; }
	done
	[ -x "$dest/usr/lib/udev/tiltd-sysfs-access" ] || { echo "helper not executable"; return 1; }
	# One settings file: the one tiltd_config_test checks against the defaults.
	cmp "$dest/etc/tiltd/tiltd.conf" "$src/daemon/tiltd.conf" ||
		{ echo "/etc/tiltd/tiltd.conf is not daemon/tiltd.conf"; return 1; }
}

# The simulated part moves on signals (dummy scenario steps= and temps=, see
# daemon/tiltd/dummy_steering.hpp): SIGUSR1 turns it to the next position,
# SIGUSR2 moves its die temperature to the next one.
turn_part() { kill -USR1 "$TILTD_PID"; }
change_temperature() { kill -USR2 "$TILTD_PID"; }

# wait_temperature TARGET: until the published Temperature is within 2 °C of
# TARGET (the part's sensor has its own offset of up to 1 °C) and settled.
wait_temperature() {
	local i v
	for i in $(seq 100); do
		v=$(prop_busctl Temperature)
		if python3 -c 'import sys; v,t=map(float,sys.argv[1:]); sys.exit(abs(v-t) > 2)' "$v" "$1"; then
			sleep 0.3 # the mean over the last samples is at the new temperature too
			return 0
		fi
		sleep 0.1
	done
	echo "Temperature stays at $v, not near $1"
	return 1
}

# operator_flow TILTCTL_ARGS...: a guided tiltctl cal flow driven like an operator
# at the bench: at each "[k/N] Turn the part ..." prompt the part is turned
# (SIGUSR1) and Enter pressed at once, while the part still moves, so the capture
# has to wait for it to be still; "Apply and store?" is answered y. Exit status:
# tiltctl's; its stderr is in $work/operator.log.
operator_flow() {
	local fifo=$work/operator.fifo log=$work/operator.log step=1 applied=0 i pid rc
	rm -f "$fifo" "$log"
	mkfifo "$fifo"
	"$TILTCTL" "$@" --bus-address="$ADDR" <"$fifo" >"$work/operator.out" 2>"$log" &
	pid=$!
	exec 7>"$fifo"
	for i in $(seq 600); do
		kill -0 "$pid" 2>/dev/null || break
		if grep -q "^\[$step/" "$log"; then
			turn_part
			echo >&7
			step=$((step + 1))
		elif [ "$applied" -eq 0 ] && grep -q "Apply and store" "$log"; then
			echo y >&7
			applied=1
		fi
		sleep 0.1
	done
	exec 7>&-
	wait "$pid"
	rc=$?
	cat "$log"
	return "$rc"
}

# closer_to TRUTH BEFORE AFTER: |AFTER - TRUTH| < |BEFORE - TRUTH|
closer_to() {
	python3 -c 'import sys; t,b,a=map(float,sys.argv[1:]); assert abs(a-t) < abs(b-t), f"{a} is not closer to {t} than {b}"' "$@"
}
# output_has TEXT COMMAND...: the command's stdout+stderr holds TEXT (its exit
# status does not matter).
output_has() {
	local text=$1 out
	shift
	out=$("$@" </dev/null 2>&1)
	grep -qF -- "$text" <<<"$out" || { echo "$out"; return 1; }
}
# refused_naming STATE REASON: CalibrationState is "refused: ..." and says REASON.
refused_naming() {
	case $1 in
	"refused: "*"$2"*) return 0 ;;
	*) echo "CalibrationState '$1' is not 'refused: …$2…'"; return 1 ;;
	esac
}
# less_than A B
less_than() { python3 -c 'import sys; a,b=map(float,sys.argv[1:]); assert a < b, (a,b)' "$@"; }

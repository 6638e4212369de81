#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# D-Bus integration tests (make test-dbus): tiltd from the build directory on the
# simulated sensor, on a private dbus-daemon whose policy mimics the system bus
# (deny by default) plus the project's own policy file, checked with real clients
# (gdbus, busctl) and tiltctl. Also the static checks of the system integration
# files: sandbox score, bus policy, sysusers, udev helper.
# usage: tests/dbus/run.sh BUILD_DIR        (as root: it drops to nobody for
#        the policy tests)
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd) || { echo "run.sh: no build directory ${1:-}" >&2; exit 2; }
tiltd_bin=$build/bin/tiltd
tiltctl_bin=$build/bin/tiltctl
for b in "$tiltd_bin" "$tiltctl_bin"; do
	[ -x "$b" ] || { echo "run.sh: $b not built (make userspace)" >&2; exit 2; }
done
for tool in dbus-daemon gdbus busctl python3 setpriv; do
	command -v "$tool" >/dev/null || { echo "run.sh: $tool missing (make deps)" >&2; exit 2; }
done

# shellcheck source=tests/dbus/lib.sh
. "$here/lib.sh"

# Fixed tolerances of the readings, never tiltd's own Accuracy: the worst case of
# the simulated part's error bounds (part_model.hpp at 25 °C: offset ±15 mg, gain
# ±3 %, nonlinearity 10 mg, cross-axis 0.1 %, noise at 5σ of the mean), every term
# at its limit with the sign that adds up, through the pipeline's atan2 and the
# calibration step taken; tests/dbus/tolerances.py computes each, rounded up here.
tol_raw_pitch=1.7  # uncalibrated, at pitch 5°, roll -3°: worst case 1.63°
tol_raw_roll=1.5   # uncalibrated, at pitch 5°, roll -3°: worst case 1.42°
tol_zero_level=0.2 # zero-calibrated at level, read level (only noise left): 0.17°
tol_zero_tilt=0.5  # zero-calibrated at level, read at 5°/-3° (gain, nonlinearity left): 0.47°
tol_flip=0.4       # flip-calibrated, read at pitch 5° (nonlinearity, cross-axis, noise): 0.38°
tol_six_level=0.25 # six-position (400 samples each), read level: 0.22°
tol_temp_level=0.2 # temp-offset, read level at -40 °C where it captured level (= zero, read level): 0.17°

work=$(mktemp -d /tmp/tilt-dbus.XXXXXX)
# The unprivileged client must reach the socket and run tiltctl: a 0755 tree.
chmod 0755 "$work"
install -m 0755 "$tiltctl_bin" "$work/tiltctl"
TILTCTL=$work/tiltctl
trap 'stop_tiltd; stop_bus; [ "$failed" -eq 0 ] && rm -rf "$work" || echo "logs kept in $work"' EXIT

echo "== static checks"
check "sandbox exposure <= 1.5 (scripts/check-security.sh)" bash "$src/scripts/check-security.sh"
check "every allow rule of the bus policy names send_destination" \
	python3 "$here/check_policy.py" "$src/systemd/org.tiltd.Tilt1.conf"
check "sysusers file creates user tiltd and group tilt" check_sysusers
check "udev helper hands only tiltd's sysfs attributes to the group" check_udev_helper
check "make install layout: DESTDIR=... cmake --install puts every file in its place" check_install

echo "== private system-like bus"
start_bus || { echo "run.sh: cannot start dbus-daemon" >&2; exit 1; }

echo "== readings: dummy part held at pitch 5°, roll -3°"
start_tiltd pitch=5,roll=-3 || { fail "tiltd starts on the dummy backend"; summary; }
pass "tiltd starts on the dummy backend and owns org.tiltd.Tilt1"
sleep 1 # let the mean fill with stationary samples
check "Pitch ≈ 5° ± $tol_raw_pitch° (busctl)" near "$(prop_busctl Pitch)" 5 "$tol_raw_pitch"
check "Roll ≈ -3° ± $tol_raw_roll° (gdbus)" near "$(prop_gdbus Roll)" -3 "$tol_raw_roll"
acc_uncalibrated=$(prop_busctl Accuracy)
check "SensorState is running" test "$(prop_gdbus SensorState)" = "'running'"
check "Sensor names the simulated adxc1501" grep -q adxc1501 <<<"$(prop_gdbus Sensor)"
check "CalibrationState is uncalibrated" test "$(prop_gdbus CalibrationState)" = "'uncalibrated'"
check "GetSnapshot has the 12 documented keys" snapshot_has_keys

echo "== tiltctl online"
check "tiltctl status: exit 0 and a pitch line" \
	bash -c "'$TILTCTL' status --bus-address='$ADDR' | grep -q '^Pitch: *+4\.\|^Pitch: *+5\.'"
check "tiltctl get Pitch prints a number, 5 ± $tol_raw_pitch" \
	bash -c "v=\$('$TILTCTL' get Pitch --bus-address='$ADDR') && python3 -c 'import sys; assert abs(float(sys.argv[1])-5) <= $tol_raw_pitch' \"\$v\""
check "tiltctl --json get: valid JSON with every property" \
	bash -c "'$TILTCTL' --json get --bus-address='$ADDR' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert {\"Pitch\",\"Roll\",\"Accuracy\",\"Captures\",\"Pending\"} <= d.keys(), d'"
check "tiltctl --json status: SensorState running" \
	bash -c "'$TILTCTL' --json status --bus-address='$ADDR' | python3 -c 'import json,sys; assert json.load(sys.stdin)[\"SensorState\"]==\"running\"'"
check "tiltctl watch --count 3: three change lines" \
	bash -c "test \$('$TILTCTL' watch --count 3 --timeout 10 --bus-address='$ADDR' | wc -l) -eq 3"
check "tiltctl --json watch: each line a PropertiesChanged object" \
	bash -c "'$TILTCTL' --json watch -n 2 -t 10 --bus-address='$ADDR' | python3 -c 'import json,sys; ls=[json.loads(l) for l in sys.stdin]; assert len(ls)==2 and all(l[\"interface\"]==\"org.tiltd.Tilt1\" and l[\"changed\"] for l in ls), ls'"
check_rc "tiltctl get NoSuchProperty: exit 2 (usage)" 2 "$TILTCTL" get NoSuchProperty --bus-address="$ADDR"
check_rc "tiltctl cal flip q: exit 2 (usage)" 2 "$TILTCTL" cal flip q --bus-address="$ADDR"
check_rc "tiltctl cal zero with no one to press Enter: exit 1, nothing captured" 1 \
	"$TILTCTL" cal zero --bus-address="$ADDR"

echo "== PropertiesChanged rate within --publish-rate"
stop_tiltd
start_tiltd pitch=5,roll=-3 --publish-rate=4 --deadband=0 || fail "tiltd restarts with --publish-rate=4"
check "at most 4/s over 5 s (gdbus monitor), and some" signal_rate_within 4 5

echo "== errors for bad arguments"
check "Capture 'sideways' → org.tiltd.Error.InvalidArgument" \
	gdbus_error_is org.tiltd.Error.InvalidArgument org.tiltd.Tilt1.Calibration.Capture sideways 100
check "Capture samples 0 → org.tiltd.Error.InvalidArgument" \
	gdbus_error_is org.tiltd.Error.InvalidArgument org.tiltd.Tilt1.Calibration.Capture level 0
check "Compute 'bogus' → org.tiltd.Error.InvalidArgument" \
	gdbus_error_is org.tiltd.Error.InvalidArgument org.tiltd.Tilt1.Calibration.Compute bogus
check "Commit with nothing pending → org.tiltd.Error.NothingPending" \
	gdbus_error_is org.tiltd.Error.NothingPending org.tiltd.Tilt1.Calibration.Commit
check_rc "tiltctl cal capture sideways: exit 2, names the error" 2 \
	"$TILTCTL" cal capture sideways --bus-address="$ADDR"
check "tiltctl's message names the D-Bus error" \
	bash -c "'$TILTCTL' cal capture level --samples 0 --bus-address='$ADDR' 2>&1 | grep -q 'org.tiltd.Error.InvalidArgument: samples'"
check_rc "tiltctl cal commit with nothing pending: exit 1" 1 \
	"$TILTCTL" cal commit --bus-address="$ADDR"

echo "== a capture that fails for motion replies NotStationary"
stop_tiltd
start_tiltd pitch=5,vibration=0.3@30 --capture-timeout=2 || fail "tiltd starts on a vibrating part"
check "Capture level 100 on a part that keeps moving → org.tiltd.Error.NotStationary naming the motion" \
	capture_fails_for_motion
check "tiltd still serves after the failed capture" \
	bash -c "'$TILTCTL' get SensorState --bus-address='$ADDR' | grep -qx running"
stop_tiltd
start_tiltd pitch=5,roll=-3 || fail "tiltd restarts on a still part"

echo "== policy: an unprivileged caller (nobody)"
check "nobody may read Pitch" as_nobody gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 \
	--object-path /org/tiltd/Tilt1 --method org.freedesktop.DBus.Properties.Get org.tiltd.Tilt1 Pitch
check "nobody may call GetSnapshot" as_nobody gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 \
	--object-path /org/tiltd/Tilt1 --method org.tiltd.Tilt1.GetSnapshot
check "nobody is refused Calibration.Reset: AccessDenied" \
	gdbus_error_is_as_nobody org.freedesktop.DBus.Error.AccessDenied org.tiltd.Tilt1.Calibration.Reset false
check "nobody is refused Calibration.Capture: AccessDenied" \
	gdbus_error_is_as_nobody org.freedesktop.DBus.Error.AccessDenied org.tiltd.Tilt1.Calibration.Capture level 100
check_rc "tiltctl cal reset as nobody: exit 4 (denied)" 4 as_nobody "$TILTCTL" cal reset --bus-address="$ADDR"
check_rc "tiltctl status as nobody: exit 0" 0 as_nobody "$TILTCTL" status --bus-address="$ADDR"

echo "== calibration end to end: zero offset, level part"
stop_tiltd
start_tiltd pitch=0,roll=0 || fail "tiltd starts level"
sleep 1
acc0=$(prop_value Accuracy)
check_rc "tiltctl cal zero --yes: exit 0" 0 "$TILTCTL" cal zero --yes --samples 500 --bus-address="$ADDR"
check "CalibrationState is zero" test "$(prop_value CalibrationState)" = zero
check "the calibration is stored (calibration.json in the state dir)" test -s "$STATE/calibration.json"
sleep 1
acc1=$(prop_value Accuracy)
check "Accuracy improved ($acc0° → $acc1°)" python3 -c "import sys; a,b=map(float,sys.argv[1:]); assert b < a, (a,b)" "$acc0" "$acc1"
check "level part reads Pitch ≈ 0 ± $tol_zero_level°" near "$(prop_value Pitch)" 0 "$tol_zero_level"
check "level part reads Roll ≈ 0 ± $tol_zero_level°" near "$(prop_value Roll)" 0 "$tol_zero_level"
check_rc "tiltctl export FILE: exit 0" 0 "$TILTCTL" export "$work/cal.json" --bus-address="$ADDR"
check "the export is a store file with steps zero" \
	python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['steps']=='zero', d" "$work/cal.json"

echo "== the calibration survives a restart of tiltd"
stop_tiltd
start_tiltd pitch=5,roll=-3 || fail "tiltd restarts with the same state dir"
sleep 1
check "CalibrationState is still zero after the restart" test "$(prop_value CalibrationState)" = zero
check "Pitch ≈ 5° ± $tol_zero_tilt° (zero-calibrated)" near "$(prop_value Pitch)" 5 "$tol_zero_tilt"
check "Roll ≈ -3° ± $tol_zero_tilt° (zero-calibrated)" near "$(prop_value Roll)" -3 "$tol_zero_tilt"
acc_zero=$(prop_value Accuracy)
check_rc "tiltctl cal reset --factory --yes: exit 0" 0 "$TILTCTL" cal reset --factory --yes --bus-address="$ADDR"
check "after a factory reset: uncalibrated, store file gone" \
	bash -c "test \"\$('$TILTCTL' get CalibrationState --bus-address='$ADDR')\" = uncalibrated && ! test -e '$STATE/calibration.json'"
check_rc "tiltctl import FILE --yes: exit 0" 0 "$TILTCTL" import "$work/cal.json" --yes --bus-address="$ADDR"
check "after the import: zero again" test "$(prop_value CalibrationState)" = zero
printf 'not a calibration' >"$work/bad.json"
check_rc "tiltctl import of a corrupt file: exit 1 (InvalidCalibration)" 1 \
	"$TILTCTL" import "$work/bad.json" --yes --bus-address="$ADDR"

echo "== part identity: the stored calibration under another simulated part"
# Seed 1 (the default) made the stored zero calibration; seed 2 is another part,
# serial sim-0000000000000002. Its reading must be an uncalibrated part's.
part1=sim-0000000000000001
part2=sim-0000000000000002
cp "$STATE/calibration.json" "$work/stored.json"
stop_tiltd
start_tiltd pitch=5,roll=-3 --dummy-seed=2 || fail "tiltd starts on another simulated part (seed 2)"
sleep 1
check "Sensor is the other part ($part2)" grep -q "$part2" <<<"$(prop_gdbus Sensor)"
state=$(prop_value CalibrationState)
check "CalibrationState is refused, naming both serials: $state" \
	refused_naming "$state" "calibration is for serial '$part1', this part is '$part2'"
check "the journal says why" grep -q \
	"Refusing the stored calibration $STATE/calibration.json: calibration is for serial '$part1', this part is '$part2'" \
	"$work/tiltd.$tiltd_runs.log"
check "the calibration file is kept, unchanged" cmp "$STATE/calibration.json" "$work/stored.json"
check "Pitch is the uncalibrated part's: 5° ± $tol_raw_pitch°" near "$(prop_value Pitch)" 5 "$tol_raw_pitch"
acc_refused=$(prop_value Accuracy)
check "Accuracy is an uncalibrated part's ($acc_refused° against $acc_uncalibrated° uncalibrated, $acc_zero° zero-calibrated)" \
	python3 -c 'import sys; r,u,z=map(float,sys.argv[1:]); assert r > z and abs(r - u) <= 0.25 * u, (r,u,z)' \
	"$acc_refused" "$acc_uncalibrated" "$acc_zero"
check_rc "tiltctl import of that calibration: exit 1 (InvalidCalibration)" 1 \
	"$TILTCTL" import "$work/stored.json" --yes --bus-address="$ADDR"
check "…and the message names both serials" output_has "serial '$part1', this part is '$part2'" \
	"$TILTCTL" import "$work/stored.json" --yes --bus-address="$ADDR"
check "SIGHUP keeps the refusal" bash -c "kill -HUP $TILTD_PID && sleep 0.5 && '$TILTCTL' get CalibrationState --bus-address='$ADDR' | grep -q '^refused: '"
check "…and the file" cmp "$STATE/calibration.json" "$work/stored.json"
stop_tiltd
start_tiltd pitch=5,roll=-3 || fail "tiltd restarts on the original part (seed 1)"
sleep 1
check "the original part applies its calibration again: CalibrationState zero" test "$(prop_value CalibrationState)" = zero
check "…and reads 5° ± $tol_zero_tilt° (zero-calibrated)" near "$(prop_value Pitch)" 5 "$tol_zero_tilt"

echo "== flip calibration: tiltctl cal flip xyz, the part turned over by SIGUSR1"
# The simulated part starts nose up 5° (angle:5, the truth the readings are
# checked against); each SIGUSR1 turns it to the next step, 400 ms of motion.
flip_scenario=steps=angle:5/+x/-x/+y/-y/+z/-z
stop_tiltd
start_tiltd "$flip_scenario" || fail "tiltd starts with steps=$flip_scenario"
check_rc "tiltctl cal reset --factory --yes: uncalibrated to start from" 0 \
	"$TILTCTL" cal reset --factory --yes --bus-address="$ADDR"
sleep 1
pitch0=$(prop_value Pitch)
acc0=$(prop_value Accuracy)
# (flip of one axis alone is refused by the calibration planner on a 3-axis
# part: it wants ±1 g on every axis, so the flow flips all three.)
check_rc "tiltctl cal flip xyz --samples 500, answered at the prompts: exit 0" 0 \
	operator_flow cal flip xyz --samples 500
# Enter came while the part still turned: a capture polluted by the turn would
# read well short of ±1 g on its axis.
check "the captures waited for the part to be still: each reads ±1 g ± 0.05 on its axis" \
	python3 -c 'import re,sys
t=open(sys.argv[1]).read()
got={m[0]: tuple(map(float, m[1:])) for m in re.findall(r"captured ([+-][xyz]): .* a = \(([+-][0-9.]+), ([+-][0-9.]+), ([+-][0-9.]+)\)", t)}
assert len(got) == 6, got
for p, a in got.items():
    v = a["xyz".index(p[1])]
    assert abs(v - (1 if p[0] == "+" else -1)) < 0.05, (p, a)' "$work/operator.log"
check "CalibrationState is flip" test "$(prop_value CalibrationState)" = flip
check "the store file says flip" \
	python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['steps']=='flip', d" "$STATE/calibration.json"
turn_part # back to angle:5
sleep 2
pitch1=$(prop_value Pitch)
acc1=$(prop_value Accuracy)
check "Accuracy improved ($acc0° → $acc1°)" less_than "$acc1" "$acc0"
check "Pitch closer to the true 5° ($pitch0° → $pitch1°)" closer_to 5 "$pitch0" "$pitch1"
check "Pitch ≈ 5° ± $tol_flip° (flip)" near "$pitch1" 5 "$tol_flip"
stop_tiltd
start_tiltd "$flip_scenario" || fail "tiltd restarts with the same state dir"
sleep 1
check "after a restart: CalibrationState still flip" test "$(prop_value CalibrationState)" = flip
check "after a restart: Pitch ≈ 5° ± $tol_flip° (flip)" near "$(prop_value Pitch)" 5 "$tol_flip"
check "SIGUSR2 without temps= is logged and ignored: tiltd still serves" \
	bash -c "kill -USR2 $TILTD_PID && sleep 0.3 && '$TILTCTL' get SensorState --bus-address='$ADDR' | grep -qx running"

echo "== six-position calibration over the bus: Capture, SIGUSR1, ..., Compute, Commit"
stop_tiltd
start_tiltd steps=level/+x/-x/+y/-y/+z/-z || fail "tiltd starts with the six positions"
calib() { gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
	--timeout 60 --method "org.tiltd.Tilt1.Calibration.$1" "${@:2}"; }
check "Reset(true): captures and the stored flip dropped, uncalibrated to start from" calib Reset true
sleep 1
roll0=$(prop_value Roll)
pitch0=$(prop_value Pitch)
acc0=$(prop_value Accuracy)
state0=$(prop_value CalibrationState)
for p in +x -x +y -y +z -z; do
	turn_part
	check "Capture \"$p\" 400 after SIGUSR1" calib Capture -- "'$p'" 400
done
check "Captures lists the six positions" \
	bash -c "'$TILTCTL' --json get Captures --bus-address='$ADDR' | python3 -c 'import json,sys; c=json.load(sys.stdin)[\"Captures\"]; assert [x[0] for x in c]==[\"+x\",\"-x\",\"+y\",\"-y\",\"+z\",\"-z\"], c'"
check "Compute \"six-position\"" calib Compute six-position
check "Commit" calib Commit
check "CalibrationState is six-position" test "$(prop_value CalibrationState)" = six-position
turn_part # back to level
sleep 2
acc1=$(prop_value Accuracy)
check "Accuracy improved over $state0 ($acc0° → $acc1°)" less_than "$acc1" "$acc0"
pitch1=$(prop_value Pitch)
roll1=$(prop_value Roll)
check "level: the tilt error √(Pitch²+Roll²) shrank (($pitch0°, $roll0°) → ($pitch1°, $roll1°))" \
	python3 -c 'import sys, math; p0,r0,p1,r1=map(float,sys.argv[1:]); assert math.hypot(p1,r1) < math.hypot(p0,r0)' \
	"$pitch0" "$roll0" "$pitch1" "$roll1"
check "level: Pitch ≈ 0 ± $tol_six_level° (six-position)" near "$pitch1" 0 "$tol_six_level"
check "level: Roll ≈ 0 ± $tol_six_level° (six-position)" near "$roll1" 0 "$tol_six_level"
stop_tiltd
start_tiltd steps=level/+x/-x/+y/-y/+z/-z || fail "tiltd restarts"
sleep 1
check "after a restart: CalibrationState still six-position" test "$(prop_value CalibrationState)" = six-position

echo "== temperature compensation: temps=25/85/-40 stepped by SIGUSR2"
stop_tiltd
start_tiltd temps=25/85/-40 || fail "tiltd starts with temps=25/85/-40"
check_rc "tiltctl cal reset --factory --yes" 0 "$TILTCTL" cal reset --factory --yes --bus-address="$ADDR"
check "Temperature ≈ 25 °C" wait_temperature 25
check_rc "tiltctl cal temperature at 25 °C: exit 0" 0 \
	"$TILTCTL" cal temperature --yes --samples 500 --bus-address="$ADDR"
change_temperature
check "Temperature reaches 85 °C" wait_temperature 85
check_rc "tiltctl cal temperature at 85 °C: exit 0" 0 \
	"$TILTCTL" cal temperature --yes --samples 500 --bus-address="$ADDR"
change_temperature
check "Temperature reaches -40 °C" wait_temperature -40
sleep 1
acc0=$(prop_value Accuracy)
check_rc "tiltctl cal temperature --finish at -40 °C: exit 0" 0 \
	"$TILTCTL" cal temperature --finish --yes --samples 500 --bus-address="$ADDR"
check "CalibrationState contains temp-offset ($(prop_value CalibrationState))" \
	bash -c "'$TILTCTL' get CalibrationState --bus-address='$ADDR' | grep -q temp-offset"
sleep 1
acc1=$(prop_value Accuracy)
check "Accuracy at -40 °C improved ($acc0° → $acc1°)" less_than "$acc1" "$acc0"
check "level at -40 °C: Pitch ≈ 0 ± $tol_temp_level° (temp-offset)" near "$(prop_value Pitch)" 0 "$tol_temp_level"
check "level at -40 °C: Roll ≈ 0 ± $tol_temp_level° (temp-offset)" near "$(prop_value Roll)" 0 "$tol_temp_level"

echo "== signals: SIGHUP reloads, SIGTERM stops cleanly"
check "SIGHUP: tiltd reloads (logged) and still serves" reload_tiltd
term_tiltd
check "SIGTERM: tiltd exits 0 (the loop ended, not the default action)" test "$TILTD_RC" = 0
check "…and its last line says Stopping" test "$(tail -n 1 "$work/tiltd.$tiltd_runs.log")" = "tiltd: Stopping"

echo "== tiltd not running"
stop_tiltd
check_rc "tiltctl status without tiltd: exit 3 (unavailable)" 3 "$TILTCTL" status --bus-address="$ADDR"
check "…and the message names ServiceUnknown" \
	bash -c "'$TILTCTL' status --bus-address='$ADDR' 2>&1 | grep -q 'org.freedesktop.DBus.Error.ServiceUnknown'"
check_rc "tiltctl status without a bus: exit 3" 3 "$TILTCTL" status --bus-address="unix:path=$work/no-such-bus"

for part in robustness measure tracking; do . "$here/$part.sh"; done # bus timeouts, ImplausibleCapture; Measure; offset tracking

summary

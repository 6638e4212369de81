# SPDX-License-Identifier: MIT
# Sourced by tests/dbus/run.sh (its helpers, $work, $ADDR, $TILTCTL):
# org.tiltd.Tilt1.Measure and tiltctl measure on the simulated part. Leaves tiltd
# stopped.

measure_call() {
	gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--timeout 60 --method org.tiltd.Tilt1.Measure "$@"
}

# measure_fails ERROR_NAME TEXT ACCURACY TIMEOUT: the call fails with that error
# and a message containing TEXT.
measure_fails() {
	local out
	if out=$(measure_call "$3" "$4" 2>&1); then
		echo "succeeded: $out"
		return 1
	fi
	grep -q "GDBus.Error:$1:.*$2" <<<"$out" || { echo "$out"; return 1; }
}

# The reading of `tiltctl --json measure` against the part's true angles. The
# tolerance is the simulated part's own worst case at 25 °C and age 0, not its
# Accuracy: on x (pitch 5°) initial offset 15 mg + gain 3 % of 87 mg + the
# nonlinearity limit 10 mg + cross-axis 0.1 % of 1 g ≈ 29 mg, 1.7°, and z's gain
# and offset (5.5 %) tilt the ratio by another 0.3°: 2°. The same for roll -3°.
measured_near() {
	python3 -c 'import json, sys
d = json.load(open(sys.argv[1]))
assert d["Samples"] > 0, d
assert abs(d["Pitch"] - 5) <= 2.0, d
assert abs(d["Roll"] + 3) <= 2.0, d
assert 0 < d["Accuracy"] <= float(sys.argv[2]), d' "$@"
}

echo "== Measure: a reading at least as accurate as asked"
stop_tiltd
start_tiltd pitch=5,roll=-3 || fail "tiltd starts on a part at pitch 5°, roll -3°"
check_rc "tiltctl --json measure --accuracy 20 --timeout 20: exit 0" 0 \
	bash -c "'$TILTCTL' --json measure --accuracy 20 --timeout 20 --bus-address='$ADDR' >'$work/measure.json'"
check "…samples > 0, Pitch within 2° of 5, Roll within 2° of -3, Accuracy ≤ 20°" \
	measured_near "$work/measure.json" 20
check "tiltctl measure (text): Pitch, Accuracy and Samples lines" \
	bash -c "'$TILTCTL' measure --accuracy 20 --timeout 20 --bus-address='$ADDR' |
		grep -q '^Samples: *[1-9]' && '$TILTCTL' measure -a 20 -t 20 --bus-address='$ADDR' | grep -q '^Pitch: *+[3-7]\.'"
check "Measure over gdbus: (pitch, roll, accuracy, temperature, samples)" \
	bash -c "measure_out=\$(gdbus call --address '$ADDR' --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--timeout 60 --method org.tiltd.Tilt1.Measure 20 20) && grep -Eq '^\\([0-9.e+-]+, -?[0-9.e+-]+, [0-9.e+-]+, [0-9.e+-]+, uint32 [1-9][0-9]*\\)$' <<<\"\$measure_out\" || { echo \"\$measure_out\"; false; }"
# Three tiltctl measure at once, each with its own mean and its own reply.
three_callers() {
	local k pids=()
	for k in 1 2 3; do
		"$TILTCTL" --json measure -a 20 -t 20 --bus-address="$ADDR" >"$work/measure.$k.json" &
		pids+=($!)
	done
	for k in "${pids[@]}"; do wait "$k" || return 1; done
	for k in 1 2 3; do
		python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["Samples"] > 0, d' \
			"$work/measure.$k.json" || return 1
	done
}
check "three callers at once each get their reading" three_callers
check "an unreachable bound (±0.001°) → org.tiltd.Error.AccuracyUnreachable saying what the part can reach" \
	measure_fails org.tiltd.Error.AccuracyUnreachable "below what this part can reach here: ±[0-9.]*° at best" 0.001 20
check_rc "tiltctl measure --accuracy 0.001: exit 1" 1 \
	"$TILTCTL" measure --accuracy 0.001 --timeout 20 --bus-address="$ADDR"
check "Measure 0 → org.tiltd.Error.InvalidArgument naming accuracy_deg" \
	measure_fails org.tiltd.Error.InvalidArgument accuracy_deg 0 10
check "Measure with timeout 0 → org.tiltd.Error.InvalidArgument naming timeout_s" \
	measure_fails org.tiltd.Error.InvalidArgument timeout_s 1 0
check_rc "tiltctl measure --accuracy 0: exit 2 (usage)" 2 \
	"$TILTCTL" measure --accuracy 0 --bus-address="$ADDR"
check "nobody may call Measure (it is a reading)" \
	as_nobody gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
	--timeout 60 --method org.tiltd.Tilt1.Measure 20 20

echo "== Measure on a part that keeps moving"
stop_tiltd
start_tiltd pitch=5,vibration=0.3@30 --capture-timeout=2 || fail "tiltd starts on a vibrating part"
check "Measure 10 20 → org.tiltd.Error.NotStationary after the 2 s motion limit" \
	measure_fails org.tiltd.Error.NotStationary "the part kept moving for" 10 20
check_rc "tiltctl measure there: exit 1, with progress lines on stderr" 1 \
	bash -c "'$TILTCTL' measure -a 10 -t 20 --bus-address='$ADDR' 2>'$work/measure.err'"
check "…the progress said the part was moving" grep -q '^measuring: .*moving$' "$work/measure.err"
check "…and the error named NotStationary" grep -q 'org.tiltd.Error.NotStationary' "$work/measure.err"
stop_tiltd
start_tiltd pitch=5,vibration=0.3@30 || fail "tiltd starts on a vibrating part (10 s motion limit)"
timeout 1 gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
	--timeout 60 --method org.tiltd.Tilt1.Measure 10 30 >/dev/null 2>&1
caller_dropped() {
	local i
	for i in $(seq 50); do
		grep -q "the caller left, dropped" "$work/tiltd.$tiltd_runs.log" && return 0
		sleep 0.1
	done
	cat "$work/tiltd.$tiltd_runs.log"
	return 1
}
check "a caller that leaves the bus is dropped by tiltd" caller_dropped
check "…and tiltd still serves" \
	bash -c "'$TILTCTL' get SensorState --bus-address='$ADDR' | grep -qx running"
stop_tiltd
start_tiltd pitch=5,vibration=0.3@30,loss=2 || fail "tiltd starts on a vibrating part that vanishes after 2 s"
check "the sensor vanishing during a Measure → org.tiltd.Error.NoSensor" \
	measure_fails org.tiltd.Error.NoSensor "the sensor went away" 10 30
stop_tiltd

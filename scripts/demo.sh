#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make demo: one simulated ADXC1501 calibrated and read, end to end.
#   scripts/demo.sh BUILD_DIR
# Part 1 is offline (tiltctl simulate → calibrate → replay) and runs in the work
# directory; the daemon part (tiltd on the dummy backend, tiltctl watch) is meant
# to follow as another demo_* function called at the end. Anything it starts adds
# its teardown to cleanup_steps, which run in reverse order on exit.
set -euo pipefail

BUILD=$(cd "${1:-build}" && pwd)
TILTCTL=$BUILD/bin/tiltctl
SEED=${TILT_DEMO_SEED:-7}
MODEL=${TILT_DEMO_MODEL:-adxc1501}
work=$(mktemp -d /tmp/tilt-demo.XXXXXX)
cleanup_steps=("rm -rf '$work'")
cleanup() {
	local i
	for ((i = ${#cleanup_steps[@]} - 1; i >= 0; i--)); do eval "${cleanup_steps[i]}" || true; done
}
trap cleanup EXIT

step() { printf '\n== %s\n' "$1"; }
# Echo a command as a person would type it (tiltctl, not the build path), then run it.
run() { printf '$ tiltctl %s\n' "${*:2}"; "$@"; }

demo_offline() {
	cd "$work"
	step "Error budget of the article (Table 1)"
	run "$TILTCTL" budget

	step "Simulate the calibration captures of one $MODEL (seed $SEED): ±1 g per axis at 25, 85 and -40 °C, angles for linearity"
	run "$TILTCTL" simulate --model "$MODEL" --seed "$SEED" --calibration-set captures

	step "Calibrate from the captures (the same reduction and planner as tiltd)"
	printf '$ tiltctl calibrate captures/*.csv -o calibration.json\n'
	"$TILTCTL" calibrate captures/*.csv -o calibration.json

	step "Measure at known slopes and temperatures: uncalibrated and calibrated"
	printf '%-26s %-34s %-34s\n' "true pitch / roll / temp" "uncalibrated: pitch, roll error" \
		"calibrated: pitch, roll error"
	local pitch roll temp cap u c
	for case in "0 0 25" "5 0 85" "-12 3 -30" "20 -8 100" "30 0 60"; do
		read -r pitch roll temp <<<"$case"
		cap=measure_${pitch}_${roll}_${temp}.csv
		"$TILTCTL" simulate --model "$MODEL" --seed "$SEED" --pitch "$pitch" --roll "$roll" \
			--temperature "$temp" --samples 1000 -o "$cap"
		u=$("$TILTCTL" --json replay "$cap" --average 1000 |
			python3 -c 'import json,sys; d=json.load(sys.stdin); print("%+7.3f°, %+7.3f°" % (d["pitch_error_deg"], d["roll_error_deg"]))')
		c=$("$TILTCTL" --json replay "$cap" -c calibration.json --average 1000 |
			python3 -c 'import json,sys; d=json.load(sys.stdin); print("%+7.3f°, %+7.3f° (±%.2f°)" % (d["pitch_error_deg"], d["roll_error_deg"], d["accuracy_deg"]))')
		printf '%-26s %-34s %-34s\n' "$(printf '%+4s° %+3s° %4s °C' "$pitch" "$roll" "$temp")" "$u" "$c"
	done
	echo "(±: the pipeline's live worst-case accuracy estimate)"
}

# Part 2: tiltd on the simulated sensor, on a private bus, read by tiltctl.
demo_daemon() {
	local TILTD=$BUILD/bin/tiltd bus="unix:path=$work/bus" pid i
	step "Start a private D-Bus and tiltd on the same simulated $MODEL with its calibration (dummy backend, demo tilt scenario)"
	pid=$(dbus-daemon --session --address="$bus" --fork --print-pid --nopidfile)
	cleanup_steps+=("kill $pid")
	# tiltd takes the calibration computed offline: same simulated part (seed), so
	# model and serial match and the store accepts it.
	mkdir -p "$work/state"
	cp "$work/calibration.json" "$work/state/calibration.json"
	printf '$ tiltd --backend=dummy --dummy-scenario=demo --bus-address=%s &\n' "$bus"
	"$TILTD" --config=/dev/null --backend=dummy --dummy-scenario=demo --dummy-seed="$SEED" \
		--bus-address="$bus" --state-dir="$work/state" --log=stderr --publish-rate=2 \
		--deadband=0.05 2>"$work/tiltd.log" &
	pid=$!
	cleanup_steps+=("kill $pid; wait $pid 2>/dev/null")
	for i in $(seq 50); do
		[ "$("$TILTCTL" get Averaging --bus-address="$bus" 2>/dev/null)" = 100 ] && break
		sleep 0.2
	done
	run "$TILTCTL" status --bus-address="$bus"

	step "Watch the readings while the simulated car parks on a 5° ramp, drives off and rolls to -3° (12 s)"
	run "$TILTCTL" watch --bus-address="$bus" --timeout 13 || true

	step "One consistent snapshot, for scripts"
	run "$TILTCTL" --json status --bus-address="$bus"
	echo
	echo "tiltd's log:"
	sed 's/^/  /' "$work/tiltd.log"
}

demo_offline
demo_daemon

# SPDX-License-Identifier: MIT
# Sourced by tests/dbus/run.sh (its helpers, $work, $ADDR, $TILTCTL): tiltd's
# in-service offset tracking on the simulated part — idle until calibrated,
# stationary periods counted as the part is parked in four orientations, the
# state persisted and bound to the part, reset by the Calibration method (not
# for everyone), off by configuration, a damaged state moved aside. Leaves tiltd
# stopped.

periods_seen() { prop_value OffsetPeriodsSeen; }
seen_at_least() { [ "$(periods_seen)" -ge "$1" ] 2>/dev/null; }
poll_for() { # poll_for SECONDS CMD...
	local end=$((SECONDS + $1))
	shift
	until "$@"; do
		((SECONDS < end)) || return 1
		sleep 0.2
	done
}
reset_tracking() {
	gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method org.tiltd.Tilt1.Calibration.ResetOffsetTracking
}
tracker_file() { echo "$STATE/offset_tracker.json"; }

echo "== in-service offset tracking"
stop_tiltd
[ -d "$work/state" ] && mv "$work/state" "$work/state.before-tracking"
parked="steps=level/angle:8/angle:-6/roll:7/level"
start_tiltd "$parked" || fail "tiltd starts on a part parked level"
check "uncalibrated: OffsetTracking idle" bash -c "'$TILTCTL' get OffsetTracking --bus-address='$ADDR' | grep -q '^idle'"
check "ResetOffsetTracking while idle: InvalidArgument" \
	bash -c "! out=\$(gdbus call --address '$ADDR' --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method org.tiltd.Tilt1.Calibration.ResetOffsetTracking 2>&1) && grep -q InvalidArgument <<<\"\$out\""

"$TILTCTL" cal capture level --samples 500 --yes --bus-address="$ADDR" >/dev/null 2>&1 &&
	"$TILTCTL" cal compute zero --bus-address="$ADDR" >/dev/null 2>&1 &&
	"$TILTCTL" cal commit --bus-address="$ADDR" >/dev/null 2>&1
check "zero calibration committed" test "$(prop_value CalibrationState)" = zero
check "calibrated: OffsetTracking tracking" test "$(prop_value OffsetTracking)" = tracking
check_rc "tiltctl status exit 0" 0 "$TILTCTL" status --bus-address="$ADDR"
check "tiltctl status shows the tracking" \
	bash -c "'$TILTCTL' status --bus-address='$ADDR' | grep -qE '^Offset track: +tracking, 0 of [0-9]+ stationary periods used'"
# Nothing seen yet: no correction, each axis at the limit (10 mg).
check "no correction before any period" python3 -c 'import json, subprocess, sys
d = json.loads(subprocess.check_output([sys.argv[1], "--json", "status", "--bus-address", sys.argv[2]]))
assert d["OffsetCorrection"] == [0.0, 0.0, 0.0], d["OffsetCorrection"]
assert all(abs(u - 10.0) < 1e-9 for u in d["OffsetUncertainty"]), d["OffsetUncertainty"]' "$TILTCTL" "$ADDR"

# Parked in four orientations in turn (SIGUSR1 turns the part and lets it
# rest): each rest is a stationary period.
n0=$(periods_seen)
for i in 1 2 3 4; do
	seen_before=$(periods_seen)
	sleep 6
	kill -USR1 "$TILTD_PID"
	poll_for 30 seen_at_least $((seen_before + 1))
done
check "four parkings: four stationary periods seen (from $n0 to $(periods_seen))" test "$(periods_seen)" -ge $((n0 + 4))
check "the state is saved in the state directory" test -s "$(tracker_file)"
check "…bound to this part's serial" grep -q '"serial": "sim-0000000000000001"' "$(tracker_file)"
seen=$(periods_seen)
stop_tiltd
start_tiltd "$parked" || fail "tiltd restarts"
check "after a restart the periods are still there ($seen)" test "$(periods_seen)" -ge "$seen"

check "ResetOffsetTracking as nobody: AccessDenied" \
	bash -c "! out=\$(setpriv --reuid=nobody --regid=nogroup --clear-groups -- gdbus call --address '$ADDR' \
		--dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--method org.tiltd.Tilt1.Calibration.ResetOffsetTracking 2>&1) && grep -qi 'AccessDenied' <<<\"\$out\""
check "ResetOffsetTracking as root" reset_tracking
check "after the reset no period is left" test "$(periods_seen)" = 0
stop_tiltd

start_tiltd "$parked" --offset-tracking=no || fail "tiltd starts with --offset-tracking=no"
check "--offset-tracking=no: OffsetTracking off" test "$(prop_value OffsetTracking)" = off
stop_tiltd

printf '{"format": "tilt-offset-tracker", "version": 1, "crc32": "00000000"' >"$(tracker_file)"
start_tiltd "$parked" || fail "tiltd starts beside a damaged tracker state"
check "a damaged state: tracking afresh" test "$(prop_value OffsetTracking)" = tracking
check "…with no period from it" test "$(periods_seen)" = 0
check "…and the damaged file moved aside, not deleted" test -s "$(tracker_file).refused"
stop_tiltd
rm -rf "$work/state"
[ -d "$work/state.before-tracking" ] && mv "$work/state.before-tracking" "$work/state"

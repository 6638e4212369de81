# SPDX-License-Identifier: MIT
# Sourced by tests/dbus/run.sh (its helpers, $work, $ADDR, $TILTCTL): tiltctl
# against buses that do not answer or cannot be reached, and tiltd refusing a
# capture that does not match its position. Leaves tiltd stopped.

echo "== tiltctl: a bus that never answers, a bus that cannot be reached"
# A UNIX socket that accepts connections and never says a word: sd-bus would wait
# out its own authentication timeout (90 s) at every call.
silent=$work/silent.sock
python3 -c 'import socket, sys, time
s = socket.socket(socket.AF_UNIX)
s.bind(sys.argv[1])
s.listen(16)
held = []
while True:
    held.append(s.accept()[0])' "$silent" &
silent_pid=$!
for _ in $(seq 50); do [ -S "$silent" ] && break; sleep 0.1; done
check_rc "tiltctl status --bus-timeout 0.5 on a socket that never answers: exit 3" 3 \
	"$TILTCTL" status --bus-address="unix:path=$silent" --bus-timeout 0.5
check "…and the message names the timeout and the address" \
	bash -c "'$TILTCTL' status --bus-address='unix:path=$silent' --bus-timeout 0.5 2>&1 |
		grep -q 'org.freedesktop.DBus.Error.Timeout: no answer from unix:path=$silent within 0.5 s'"
check_rc "tiltctl get Pitch --bus-timeout 0.5 there: exit 3" 3 \
	"$TILTCTL" get Pitch --bus-address="unix:path=$silent" --bus-timeout 0.5
# watch's own --timeout bounds the connection too.
check_rc "tiltctl watch --timeout 1 there (no --bus-timeout): exit 3" 3 \
	"$TILTCTL" watch --count 1 --timeout 1 --bus-address="unix:path=$silent"
check_rc "tiltctl --bus-timeout 0: exit 2 (usage)" 2 \
	"$TILTCTL" status --bus-address="unix:path=$silent" --bus-timeout 0
kill "$silent_pid" 2>/dev/null
wait "$silent_pid" 2>/dev/null

# A TCP port nobody listens on: the connect is refused after sd_bus_start().
closed_port=$(python3 -c 'import socket
s = socket.socket()
s.bind(("127.0.0.1", 0))
print(s.getsockname()[1])')
check_rc "tiltctl status on an unreachable TCP bus address: exit 3 (unavailable)" 3 \
	"$TILTCTL" status --bus-address="tcp:host=127.0.0.1,port=$closed_port" --bus-timeout 5
check "…and the message says it cannot connect" \
	bash -c "'$TILTCTL' status --bus-address='tcp:host=127.0.0.1,port=$closed_port' --bus-timeout 5 2>&1 |
		grep -q 'org.freedesktop.DBus.Error.NoServer: cannot connect to tcp:host=127.0.0.1,port=$closed_port'"

echo "== a capture that does not match its position is refused at Capture"
stop_tiltd
# Nose up 10°: x reads sin 10° = 174 mg where level expects 0; a part within its
# specification is at most about 80 mg off there.
start_tiltd pitch=10 || fail "tiltd starts on a part tilted 10°"
implausible_level() {
	local out
	if out=$(gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--timeout 20 --method org.tiltd.Tilt1.Calibration.Capture level 200 2>&1); then
		echo "succeeded: $out"
		return 1
	fi
	grep -q "GDBus.Error:org.tiltd.Error.ImplausibleCapture: the capture at level reads +0.1[0-9]* g on axis x where +0.000 g is expected: 1[0-9.]* mg off" \
		<<<"$out" || { echo "$out"; return 1; }
}
check "Capture level on a part 10° off level → org.tiltd.Error.ImplausibleCapture naming axis x and the deviation" \
	implausible_level
check "…and the capture was not kept (Captures empty)" \
	bash -c "'$TILTCTL' --json get Captures --bus-address='$ADDR' | python3 -c 'import json,sys; c=json.load(sys.stdin)[\"Captures\"]; assert c == [], c'"
check "Compute without a kept capture → NotEnoughCaptures, not a zero calibration of a tilted part" \
	gdbus_error_is org.tiltd.Error.NotEnoughCaptures org.tiltd.Tilt1.Calibration.Compute zero
check_rc "tiltctl cal capture level there: exit 1" 1 \
	"$TILTCTL" cal capture level --samples 200 --bus-address="$ADDR"
check "a plausible capture still works there: angle:10" \
	gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
	--timeout 20 --method org.tiltd.Tilt1.Calibration.Capture angle:10 200
stop_tiltd

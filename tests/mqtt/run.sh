#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tilt-mqtt against a real broker (make test-mqtt): mosquitto on 127.0.0.1 with a
# generated configuration on free ports (one plain listener, one TLS listener
# that also wants a client certificate; certificates made here with openssl;
# username and password required on both), tiltd on the simulated sensor on a
# private bus with the project's policy (tests/dbus/lib.sh), the bridge as user
# nobody (reading the bus needs no privilege), and mosquitto_sub as the fleet.
# usage: tests/mqtt/run.sh BUILD_DIR     (as root, for tiltd's bus name)
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd) || { echo "run.sh: no build directory ${1:-}" >&2; exit 2; }
tiltd_bin=$build/bin/tiltd
bridge_bin=$build/bin/tilt-mqtt
for b in "$tiltd_bin" "$bridge_bin"; do
	[ -x "$b" ] || { echo "run.sh: $b not built (make userspace)" >&2; exit 2; }
done
for tool in dbus-daemon gdbus mosquitto mosquitto_sub mosquitto_passwd openssl python3 setpriv; do
	command -v "$tool" >/dev/null || { echo "run.sh: $tool missing (scripts/deps.sh mqtt)" >&2; exit 2; }
done

# shellcheck source=tests/dbus/lib.sh
. "$src/tests/dbus/lib.sh"

work=$(mktemp -d /tmp/tilt-mqtt.XXXXXX)
# The bridge and the broker run as nobody: they read their files here.
chmod 755 "$work"
BROKER_PID=
broker_runs=0
declare -A BRIDGE_PIDS=()

stop_pid() {
	local pid=$1
	[ -n "$pid" ] || return 0
	kill -TERM "$pid" 2>/dev/null
	wait "$pid" 2>/dev/null
}
cleanup() {
	local n
	for n in "${!BRIDGE_PIDS[@]}"; do stop_pid "${BRIDGE_PIDS[$n]}"; done
	stop_pid "$BROKER_PID"
	stop_tiltd
	stop_bus
	if [ "$failed" -eq 0 ]; then
		rm -rf "$work"
	else
		echo "work directory kept: $work (mosquitto.N.log, bridge-NAME.log, tiltd.N.log)"
	fi
}
trap cleanup EXIT

free_port() {
	python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
PORT=$(free_port)
TLS_PORT=$(free_port)
while [ "$TLS_PORT" = "$PORT" ]; do TLS_PORT=$(free_port); done
USER_NAME=tilt
PASSWORD='s3cret pass'

# --- certificates: a CA, the broker's (127.0.0.1), a client's; and a stranger CA --
make_certs() {
	local d=$work/pki
	mkdir -p "$d"
	cd "$d" || return 1
	local ec=(-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes)
	openssl req -x509 "${ec[@]}" -keyout ca.key -out ca.crt -days 2 -subj "/CN=tilt test CA" &&
		openssl req -x509 "${ec[@]}" -keyout other-ca.key -out other-ca.crt -days 2 -subj "/CN=another CA" &&
		openssl req "${ec[@]}" -keyout server.key -out server.csr -subj "/CN=127.0.0.1" &&
		openssl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -out server.crt -days 2 \
			-extfile <(printf 'subjectAltName=IP:127.0.0.1,DNS:localhost\nextendedKeyUsage=serverAuth\n') &&
		openssl req "${ec[@]}" -keyout client.key -out client.csr -subj "/CN=tilt-gw" &&
		openssl x509 -req -in client.csr -CA ca.crt -CAkey ca.key -CAcreateserial -out client.crt -days 2 \
			-extfile <(printf 'extendedKeyUsage=clientAuth\n') || { cd - >/dev/null; return 1; }
	# Test keys: readable by the broker and the bridge, who run as nobody.
	chmod 644 ./*.key ./*.crt
	cd - >/dev/null || return 1
	openssl verify -CAfile "$d/ca.crt" "$d/server.crt" "$d/client.crt"
}

# --- the broker ------------------------------------------------------------------
start_broker() {
	broker_runs=$((broker_runs + 1))
	local log=$work/mosquitto.$broker_runs.log i
	cat >"$work/mosquitto.conf" <<CONF
per_listener_settings false
allow_anonymous false
password_file $work/mosquitto.passwd
persistence false
log_dest stderr
log_type all
listener $PORT 127.0.0.1
listener $TLS_PORT 127.0.0.1
cafile $work/pki/ca.crt
certfile $work/pki/server.crt
keyfile $work/pki/server.key
require_certificate true
CONF
	# setpriv execs mosquitto: $! is the broker itself, for stop_broker.
	setpriv --reuid=nobody --regid=nogroup --clear-groups -- mosquitto -c "$work/mosquitto.conf" >"$log" 2>&1 &
	BROKER_PID=$!
	for i in $(seq 100); do
		kill -0 "$BROKER_PID" 2>/dev/null || { cat "$log"; BROKER_PID=; return 1; }
		grep -q "Opening ipv4 listen socket on port $TLS_PORT" "$log" && return 0
		sleep 0.1
	done
	cat "$log"
	return 1
}
stop_broker() { stop_pid "$BROKER_PID"; BROKER_PID=; }

# sub ARGS...: mosquitto_sub on the plain listener, with the credentials.
sub() { mosquitto_sub -h 127.0.0.1 -p "$PORT" -u "$USER_NAME" -P "$PASSWORD" "$@"; }
sub_tls() {
	mosquitto_sub -h 127.0.0.1 -p "$TLS_PORT" -u "$USER_NAME" -P "$PASSWORD" --cafile "$work/pki/ca.crt" \
		--cert "$work/pki/client.crt" --key "$work/pki/client.key" "$@"
}

# --- the bridge --------------------------------------------------------------------
# bridge_conf NAME [LINES...]: $work/NAME.conf from [section] key=value lines.
bridge_conf() {
	local name=$1
	shift
	printf '%s\n' "$@" >"$work/$name.conf"
}
# start_bridge NAME [--no-credentials]: tilt-mqtt as nobody with $work/NAME.conf;
# the credentials directory is $work/creds (none with --no-credentials).
start_bridge() {
	local name=$1 creds=(CREDENTIALS_DIRECTORY="$work/creds")
	[ "${2:-}" = --no-credentials ] && creds=(-u CREDENTIALS_DIRECTORY)
	env "${creds[@]}" setpriv --reuid=nobody --regid=nogroup --clear-groups -- \
		"$bridge_bin" --config="$work/$name.conf" --bus-address="$ADDR" -v >"$work/bridge-$name.log" 2>&1 &
	BRIDGE_PIDS[$name]=$!
}
# bridge_exit NAME SECONDS: waits for the bridge to end; sets BRIDGE_RC (or "running").
bridge_exit() {
	local pid=${BRIDGE_PIDS[$1]} i
	BRIDGE_RC=running
	for i in $(seq $(($2 * 10))); do
		if ! kill -0 "$pid" 2>/dev/null; then
			wait "$pid"
			BRIDGE_RC=$?
			unset "BRIDGE_PIDS[$1]"
			return 0
		fi
		sleep 0.1
	done
}
# log_has NAME TEXT [SECONDS] [COUNT]: the bridge's log holds TEXT (COUNT times) in time.
log_has() {
	local f=$work/bridge-$1.log i
	for i in $(seq $((${3:-20} * 10))); do
		[ "$(grep -cF -- "$2" "$f")" -ge "${4:-1}" ] && return 0
		sleep 0.1
	done
	echo "not in $f: $2"
	sed 's/^/        /' "$f" | tail -n 20
	return 1
}
retained() { sub -t "$1" -C 1 -W 5 --retained-only 2>/dev/null; }
# here DESCRIPTION COMMAND...: check, but in this shell (the command starts a
# process whose pid and address the script keeps).
here() {
	local what=$1
	shift
	if "$@" >"$work/step.log" 2>&1; then
		pass "$what"
	else
		fail "$what"
		sed 's/^/        /' "$work/step.log" | head -n 15
		return 1
	fi
}

echo "tilt-mqtt with mosquitto $(mosquitto -h 2>/dev/null | head -n1 | awk '{print $3}') on 127.0.0.1:$PORT (TLS :$TLS_PORT), work $work"

check "tilt-mqtt.service exposure <= 1.5 (scripts/check-security.sh)" \
	bash "$src/scripts/check-security.sh" "$src/systemd/tilt-mqtt.service" 1.5
check "certificates made: a CA, the broker's, a client's" make_certs
mosquitto_passwd -b -c "$work/mosquitto.passwd" "$USER_NAME" "$PASSWORD" >/dev/null 2>&1
chmod 644 "$work/mosquitto.passwd"
mkdir -p "$work/creds"
printf '%s\n' "$PASSWORD" >"$work/creds/mqtt-password"
cp "$work/pki/client.key" "$work/creds/mqtt-client-key"
printf 'wrong\n' >"$work/wrong-password"
chmod 644 "$work/creds/"* "$work/wrong-password"

here "private bus with the project's policy" start_bus || summary
here "tiltd on the simulated part, pitch 5°, roll -3°" start_tiltd pitch=5,roll=-3 --publish-rate=10 --deadband=0 || summary
here "mosquitto starts (plain and TLS listeners, passwords required)" start_broker || summary

# Fixed tolerances of the uncalibrated simulated part at pitch 5°, roll -3°
# (tests/dbus/run.sh: the worst case of its error bounds, tests/dbus/tolerances.py).
tol_pitch=1.7
tol_roll=1.5

echo "== readings over plain MQTT, password from a systemd credential"
bridge_conf plain "[broker]" "host = 127.0.0.1" "port = $PORT" "username = $USER_NAME" \
	"password_file = mqtt-password" "reconnect_delay = 1" "reconnect_delay_max = 2" \
	"[publish]" "prefix = test/vehicle-1" "qos = 1" "retain = yes" "rate = 2" "deadband = 0"
start_bridge plain
check "the bridge connects" log_has plain "Connected to 127.0.0.1:$PORT"
sub -t test/vehicle-1/reading -C 3 -W 20 >"$work/readings.txt" 2>&1
check "readings arrive with every JSON field, units and Accuracy; pitch ≈ 5 ± $tol_pitch, roll ≈ -3 ± $tol_roll" \
	python3 "$here/reading.py" "$work/readings.txt" --count-min 3 "pitch=5:$tol_pitch" "roll=-3:$tol_roll" \
	"temperature=25:3" "yaw_rate=0:1" sensor_state==running calibration==uncalibrated stationary==true
check "the sensor is named" grep -q 'adxc1501' "$work/readings.txt"
check "status is 'online', retained" test "$(retained test/vehicle-1/status)" = online
retained test/vehicle-1/reading >"$work/retained.txt" 2>&1
check "a late subscriber gets the last reading, retained" python3 "$here/reading.py" "$work/retained.txt" \
	"pitch=5:$tol_pitch"
sub -t test/vehicle-1/reading -R -W 6 >"$work/rate.txt" 2>/dev/null
n=$(grep -c . "$work/rate.txt")
# tiltd sends 10 changes a second here; the bridge's rate is 2/s. The bound
# leaves one period for a window that starts just after a message.
check "rate limit: $n readings in 6 s at rate = 2 (at most 13, at least 3)" test "$n" -le 13 -a "$n" -ge 3

echo "== the last will, a clean stop"
sub -t test/vehicle-1/status -C 2 -W 20 >"$work/will.txt" 2>&1 &
sub_pid=$!
for i in $(seq 50); do grep -qx online "$work/will.txt" && break; sleep 0.1; done
kill -KILL "${BRIDGE_PIDS[plain]}"
wait "${BRIDGE_PIDS[plain]}" 2>/dev/null
unset "BRIDGE_PIDS[plain]"
wait "$sub_pid"
check "SIGKILL: the broker publishes the will 'offline'" test "$(tail -n1 "$work/will.txt")" = offline
check "a late subscriber sees status 'offline', retained" test "$(retained test/vehicle-1/status)" = offline
start_bridge plain
check "started again: 'online'" log_has plain "Connected to 127.0.0.1:$PORT"
for i in $(seq 50); do [ "$(retained test/vehicle-1/status)" = online ] && break; sleep 0.1; done
check "status back to 'online'" test "$(retained test/vehicle-1/status)" = online

echo "== the broker restarts"
stop_broker
check "the bridge sees the connection lost and keeps running" log_has plain "Connection to 127.0.0.1:$PORT lost"
check "it retries with backoff" log_has plain "Next attempt in"
here "mosquitto starts again" start_broker
check "the bridge reconnects" log_has plain "Connected to 127.0.0.1:$PORT" 30 2
sub -t test/vehicle-1/reading -R -C 2 -W 20 >"$work/resumed.txt" 2>&1
check "readings resume (two new ones)" python3 "$here/reading.py" "$work/resumed.txt" --count-min 2 "pitch=5:$tol_pitch"
check "the retained status is 'online' again (the broker kept nothing)" \
	test "$(retained test/vehicle-1/status)" = online

echo "== tiltd leaves and comes back"
stop_tiltd
# The retained reading becomes the one that says tiltd is gone.
tiltd_gone() {
	local i
	for i in $(seq 50); do
		retained test/vehicle-1/reading >"$work/gone.txt"
		python3 "$here/reading.py" "$work/gone.txt" sensor_state==unavailable pitch==null >/dev/null && return 0
		sleep 0.2
	done
	python3 "$here/reading.py" "$work/gone.txt" sensor_state==unavailable pitch==null
}
check "tiltd gone: a reading with sensor_state 'unavailable' and null values" tiltd_gone
here "tiltd starts again, the part on steps 5° → 25°" start_tiltd steps=angle:5/angle:25 --publish-rate=10 --deadband=0
sub -t test/vehicle-1/reading -R -C 3 -W 20 >"$work/back.txt" 2>&1
check "readings again once tiltd is back" python3 "$here/reading.py" "$work/back.txt" --any sensor_state==running "pitch=5:$tol_pitch"

echo "== deadband"
bridge_conf band "[broker]" "host = 127.0.0.1" "port = $PORT" "username = $USER_NAME" \
	"password_file = mqtt-password" "client_id = tilt-mqtt-band" \
	"[publish]" "prefix = test/vehicle-2" "rate = 20" "deadband = 10" "temperature_deadband = 10" \
	"yaw_rate_deadband = 10"
start_bridge band
check "a second bridge (deadbands 10°, 10 °C, 10 °/s) connects" log_has band "Connected to 127.0.0.1:$PORT"
sub -t test/vehicle-2/reading -R -W 4 >"$work/band.txt" 2>/dev/null
n=$(grep -c . "$work/band.txt")
check "at rest, noise stays inside the deadband: $n readings in 4 s at rate 20 (at most 2)" test "$n" -le 2
sub -t test/vehicle-2/reading -R -C 20 -W 15 >"$work/turned.txt" 2>&1 &
sub_pid=$!
sleep 1
turn_part
wait "$sub_pid"
check "turned by 20°: a reading at rest with pitch ≈ 25 ± $tol_pitch" \
	python3 "$here/reading.py" "$work/turned.txt" --any "pitch=25:$tol_pitch" stationary==true
stop_pid "${BRIDGE_PIDS[band]}"
unset "BRIDGE_PIDS[band]"

echo "== SIGTERM"
kill -TERM "${BRIDGE_PIDS[plain]}"
bridge_exit plain 10
check "SIGTERM: exit 0" test "$BRIDGE_RC" = 0
check "'offline' published by the bridge before its DISCONNECT" log_has plain "Stopping: offline on test/vehicle-1/status"
check "status 'offline', retained" test "$(retained test/vehicle-1/status)" = offline

echo "== TLS"
bridge_conf tls "[broker]" "host = 127.0.0.1" "port = $TLS_PORT" "username = $USER_NAME" \
	"password_file = mqtt-password" "client_id = tilt-mqtt-tls" \
	"[tls]" "cafile = $work/pki/ca.crt" "certfile = $work/pki/client.crt" "keyfile = mqtt-client-key" \
	"[publish]" "prefix = test/vehicle-3" "rate = 5" "deadband = 0"
start_bridge tls
check "the bridge connects over TLS with a client certificate (key from a credential)" \
	log_has tls "Connected to 127.0.0.1:$TLS_PORT (TLS)"
sub_tls -t test/vehicle-3/reading -C 2 -W 20 >"$work/tls.txt" 2>&1
check "readings arrive over TLS" python3 "$here/reading.py" "$work/tls.txt" --count-min 2 sensor_state==running
stop_pid "${BRIDGE_PIDS[tls]}"
unset "BRIDGE_PIDS[tls]"
bridge_conf stranger "[broker]" "host = 127.0.0.1" "port = $TLS_PORT" "username = $USER_NAME" \
	"password_file = mqtt-password" "client_id = tilt-mqtt-stranger" "reconnect_delay = 1" \
	"[tls]" "cafile = $work/pki/other-ca.crt" "certfile = $work/pki/client.crt" "keyfile = mqtt-client-key" \
	"[publish]" "prefix = test/vehicle-4"
start_bridge stranger
check "a broker certificate from another CA: refused, and the log says why" \
	log_has stranger "certificate verify failed"
check "… and the bridge keeps trying (the CA may be replaced)" kill -0 "${BRIDGE_PIDS[stranger]}"
check "… never connected" bash -c "! grep -q 'Connected to' '$work/bridge-stranger.log'"
stop_pid "${BRIDGE_PIDS[stranger]}"
unset "BRIDGE_PIDS[stranger]"

echo "== wrong credentials and bad settings"
bridge_conf wrong "[broker]" "host = 127.0.0.1" "port = $PORT" "username = $USER_NAME" \
	"password_file = $work/wrong-password" "client_id = tilt-mqtt-wrong" "[publish]" "prefix = test/vehicle-5"
start_bridge wrong
bridge_exit wrong 20
check "wrong password: exit 4 (not permitted)" test "$BRIDGE_RC" = 4
check "… and the log says the broker refused the connection" \
	log_has wrong "refused the connection: Connection Refused: " 1
check "… naming the user and where the password came from" \
	log_has wrong "(username 'tilt', password from $work/wrong-password)" 1
bridge_conf nocreds "[broker]" "host = 127.0.0.1" "port = $PORT" "username = $USER_NAME" \
	"password_file = mqtt-password"
start_bridge nocreds --no-credentials
bridge_exit nocreds 10
check "a credential name without systemd's credentials: exit 2" test "$BRIDGE_RC" = 2
check "… naming the credential and LoadCredential=" log_has nocreds \
	"credential 'mqtt-password' asked for, but \$CREDENTIALS_DIRECTORY is not set" 1
bridge_conf badqos "[publish]" "qos = 3"
start_bridge badqos
bridge_exit badqos 10
check "qos = 3: exit 2" test "$BRIDGE_RC" = 2
check "… naming the line and the key" log_has badqos "config: line 2: [publish] qos=3: out of range 0..2" 1

summary

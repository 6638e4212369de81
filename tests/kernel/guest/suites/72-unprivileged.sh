#!/bin/bash
# SPDX-License-Identifier: MIT
# shellcheck disable=SC2034 # CTX is lib.sh's check context
# tiltd unprivileged, as installed: udevd applies the shipped rules
# (udev/60-tiltd.rules with its helpers in /usr/lib/udev) and the tests' own
# 59-tiltd-test-emulator.rules (which flags the emulator's gpiochip) to the
# emulated part, and tiltd runs as system user tiltd with no capabilities at
# all on the IIO backend (local:, /sys/bus/iio), on a system-like bus with its
# installed policy. Checked: the owner and mode udev gives the IIO node, the
# gpiochip and the sysfs attributes; buffered capture reaching D-Bus with the
# emulator's attitude; tiltd setting the rate (two runs at two rates); the
# GPIO slope alarm; and that user tiltd cannot write a calibration bias
# register, which root can.
#
# The host's root is read-only: user and group tiltd come from copies of
# /etc/passwd and /etc/group, and /usr/lib/udev from a tmpfs copy with the
# project's files added, bind-mounted in a mount namespace of the suite's own
# (they end with it, however it ends).
if [ -z "${TILT_UNPRIV_NS:-}" ]; then
	TILT_UNPRIV_NS=1 exec unshare --mount --propagation private bash "$0" "$@"
fi
# shellcheck source=../lib.sh
. "$(dirname "$0")/../lib.sh"
# shellcheck source=../tiltd-lib.sh
. "$(dirname "$0")/../tiltd-lib.sh"
# shellcheck source=../udevd-lib.sh
. "$(dirname "$0")/../udevd-lib.sh"
# shellcheck source=../../../lib/system-bus.sh
. "$(dirname "$0")/../../../lib/system-bus.sh"

WORK=/run/tilt-unpriv
BUS=unix:path=$WORK/system_bus_socket
TEST_RULES=/run/udev/rules.d/59-tiltd-test-emulator.rules
DBUS_PID="" TILTD_PID=""

missing=""
for b in "$TILTD" "$TILTCTL" "$UDEVD" /usr/bin/udevadm /usr/bin/setpriv /usr/bin/gpiodetect; do
	[ -x "$b" ] || missing="$missing $b"
done
command -v dbus-daemon >/dev/null || missing="$missing dbus-daemon"
if [ -n "$missing" ]; then
	not_ok "tiltd unprivileged" "missing:$missing (make userspace; scripts/deps.sh kernel)"
	exit 0
fi

cleanup() {
	stop_pid "$TILTD_PID"
	stop_pid "$DBUS_PID"
	udevd_stop
	TILTD_PID="" DBUS_PID=""
	rm -f "$TEST_RULES"
	keep_logs 72-unprivileged
}
trap cleanup EXIT
mkdir -p "$WORK"

# --- user and group tiltd, the rules and helpers as installed -----------------------

# Two free ids below 1000 (system accounts): tiltd's, and group tilt's (the
# bus policy names it).
read -r ID TILT_GID < <(awk -F: 'FNR == NR { u[$3] = 1; next } { g[$3] = 1 }
	END { for (i = 999; i >= 900 && n < 2; i--) if (!(i in u) && !(i in g)) { printf "%d ", i; n++ }
	      print "" }' /etc/passwd /etc/group)
if ! getent passwd tiltd >/dev/null; then
	cp /etc/passwd /etc/group "$WORK/"
	echo "tiltd:x:$ID:$ID:tilt inclination daemon:/nonexistent:/usr/sbin/nologin" >>"$WORK/passwd"
	echo "tiltd:x:$ID:" >>"$WORK/group"
	getent group tilt >/dev/null || echo "tilt:x:$TILT_GID:" >>"$WORK/group"
	check "user tiltd (bind-mounted /etc/passwd, /etc/group)" \
		bash -c "mount --bind $WORK/passwd /etc/passwd && mount --bind $WORK/group /etc/group"
fi
ID=$(id -u tiltd)
check_eq "user tiltd is a system user with its own group" "$ID tiltd" "$(id -u tiltd) $(id -gn tiltd)"

# /usr/lib/udev: every entry of the host's, plus 60-tiltd.rules in rules.d and
# the helpers beside the other udev programs, where the rules expect them.
U=$WORK/udev
mkdir -p "$WORK/udev.orig" "$U"
mount --bind /usr/lib/udev "$WORK/udev.orig"
ln -s "$WORK"/udev.orig/* "$U/"
rm "$U/rules.d"
mkdir "$U/rules.d"
ln -s "$WORK"/udev.orig/rules.d/* "$U/rules.d/"
rm -f "$U/rules.d/60-tiltd.rules" "$U/tiltd-sysfs-access" "$U/tiltd-gpiochip-label"
install -m 0644 "$TILT_ROOT/udev/60-tiltd.rules" "$U/rules.d/"
install -m 0755 "$TILT_ROOT/udev/tiltd-sysfs-access" "$TILT_ROOT/udev/tiltd-gpiochip-label" "$U/"
check "the project's rules and helpers in /usr/lib/udev (bind mount)" mount --bind "$U" /usr/lib/udev
mkdir -p /run/udev/rules.d
install -m 0644 "$(dirname "$0")/../59-tiltd-test-emulator.rules" "$TEST_RULES"

note "setup took $SECONDS s"
# --- the part, and what udev makes of it ---------------------------------------------

check "driver loads" load_driver
check "emulator loads" load_emul
emul_defaults
attach 1501 || { not_ok "probe" "no adxc1501 after attach"; exit 0; }
dev=$(iio_dev adxc1501)
node=/dev/${dev##*/}
chip=""
for c in /sys/bus/gpio/devices/gpiochip*; do
	[[ $(readlink -f "$c") == */platform/adxc150x-emul/* ]] && chip=${c##*/}
done
[ -n "$chip" ] || { not_ok "the emulator's gpiochip" "none under /sys/devices/platform/adxc150x-emul"; exit 0; }

t0=$SECONDS
if ! udevd_start "$WORK/udevd.log"; then
	not_ok "udevd starts" "$(tail -n 3 "$WORK/udevd.log" | tr '\n' ' ')"
	exit 0
fi
ok "udevd runs with 60-tiltd.rules as installed"
note "udevd answers after $((SECONDS - t0)) s"
t0=$SECONDS
udevd_trigger iio gpio
note "iio and gpio events handled in $((SECONDS - t0)) s"

has_word() { # has_word LIST WORD...: every WORD is a word of LIST
	local l=" $1 " w
	shift
	for w; do
		[[ $l == *" $w "* ]] || return 1
	done
}
# A udev property from `udevadm info` output.
udev_prop() { # udev_prop INFO NAME
	[[ $'\n'$1$'\n' =~ $'\n'$2=([^$'\n']*)$'\n' ]] && echo "${BASH_REMATCH[1]}"
}
info=$(udevadm info --query=property --path="$dev")
check_eq "the part is a tiltd sensor (TILTD_SENSOR)" 1 "$(udev_prop "$info" TILTD_SENSOR)"
check "the part wants tiltd.service (SYSTEMD_WANTS)" has_word "$(udev_prop "$info" SYSTEMD_WANTS)" tiltd.service
check_eq "the emulator's $chip is the alarm chip (TILTD_GPIO, by its parent)" 1 \
	"$(udev_prop "$(udevadm info --query=property --path="/sys/bus/gpio/devices/$chip")" TILTD_GPIO)"
others=0
for c in /sys/bus/gpio/devices/gpiochip*; do
	[ "${c##*/}" = "$chip" ] && continue
	[ -n "$(udev_prop "$(udevadm info --query=property --path="$c")" TILTD_GPIO)" ] &&
		not_ok "no other gpiochip flagged" "${c##*/} has TILTD_GPIO"
	others=$((others + 1))
done
note "$others other gpiochip(s) on the gpio bus"
check_eq "the installed helper prints the chip's label" adxc150x-emul "$("$U/tiltd-gpiochip-label" "$chip")"

# Group and mode of the nodes and attributes, in one stat.
ATTRS=(buffer/enable buffer/length scan_elements/in_accel_x_en trigger/current_trigger sampling_frequency)
declare -A GM
while read -r n g m; do
	GM[$n]="$g $m"
done < <(cd "$dev" && stat -c '%n %G %a' "$node" "/dev/$chip" "${ATTRS[@]}" in_accel_x_calibbias)
check_eq "$node: group tiltd, 0660" "tiltd 660" "${GM[$node]:-}"
check_eq "/dev/$chip: group tiltd, 0660" "tiltd 660" "${GM[/dev/$chip]:-}"
for f in "${ATTRS[@]}"; do
	check_eq "$f: group tiltd, group-writable (tiltd-sysfs-access)" "tiltd 664" "${GM[$f]:-}"
done
check_eq "in_accel_x_calibbias stays root's" "root 644" "${GM[in_accel_x_calibbias]:-}"

# --- tiltd as user tiltd, no capabilities ----------------------------------------------

system_bus_conf "$BUS" "$TILT_ROOT/systemd/org.tiltd.Tilt1.conf" >"$WORK/bus.conf"
dbus-daemon --config-file="$WORK/bus.conf" --nofork --nopidfile >"$WORK/dbus.log" 2>&1 &
DBUS_PID=$!
poll 10 test -S "$WORK/system_bus_socket" || { not_ok "system-like bus" "$(tail -n 2 "$WORK/dbus.log")"; exit 0; }
mkdir -p "$WORK/state"
chown tiltd:tiltd "$WORK/state"

# A command as user and group tiltd, with no capabilities and none to gain
# (setpriv execs it: its pid is the command's).
AS_TILTD=(setpriv --reuid=tiltd --regid=tiltd --init-groups --inh-caps=-all --bounding-set=-all
	--no-new-privs)
start_tiltd() { # start_tiltd LOGNAME RATE
	TILTD_LOG=$WORK/tiltd-$1.log
	"${AS_TILTD[@]}" "$TILTD" --config=/dev/null --bus-address="$BUS" --log=stderr --backend=iio \
		--uri=local: --device=tilt-emul --state-dir="$WORK/state" --sample-rate="$2" \
		--alarm-chip=adxc150x-emul --alarm-line=tilt-alarm --alarm-angle=5 \
		--alarm-hysteresis=1 >"$TILTD_LOG" 2>&1 &
	TILTD_PID=$!
}
tiltd_log() { tail -n 3 "$TILTD_LOG" 2>/dev/null | tr '\n' ' ' | cut -c1-300; }
stop_tiltd() {
	if ! kill -0 "$TILTD_PID" 2>/dev/null; then
		wait "$TILTD_PID" 2>/dev/null
		not_ok "tiltd still running at the end" "exited with $? early: $(tiltd_log)"
	else
		stop_pid "$TILTD_PID"
		check_eq "tiltd exits 0 on SIGTERM" 0 "$?"
	fi
	TILTD_PID=""
}
state_is() { [ "$(prop SensorState)" = "$1" ]; }
alarm_is() { [ "$(emul_get alarm)" = "$1" ]; }
# Pitch and Roll in one call: tiltctl's output is "Pitch=…" and "Roll=…" lines.
angles_are() {
	local out
	out=$(tctl get Pitch Roll 2>/dev/null) || return 1
	[[ $out =~ Pitch=([^$'\n']*) ]] && is_near "${BASH_REMATCH[1]}" "$1" 0.05 &&
		[[ $out =~ Roll=([^$'\n']*) ]] && is_near "${BASH_REMATCH[1]}" "$2" 0.05
}
# attitude PITCH ROLL X Y Z: the emulator at rest with specific force (X, Y, Z)
# LSB (16384 per g; the mount matrix is the identity), which an ideal part
# reads as PITCH, ROLL degrees to within rounding (< 0.004°); tiltd's figures
# must reach them within 0.05°.
attitude() {
	local p=$1 r=$2
	emul_set accel_x "$3"
	emul_set accel_y "$4"
	emul_set accel_z "$5"
	if poll 40 angles_are "$p" "$r"; then
		ok "Pitch/Roll on the bus: ${p}°/${r}° within 0.05°"
	else
		not_ok "Pitch/Roll on the bus: ${p}°/${r}° within 0.05°" \
			"$(tctl get Pitch Roll SensorState 2>&1 | tr '\n' ' ')"
	fi
}
alarm_becomes() { # alarm_becomes VALUE WHAT
	if poll 20 alarm_is "$1"; then ok "alarm $2"; else not_ok "alarm $2" "alarm line $(emul_get alarm)"; fi
}
# run_checks RATE: tiltd's process, and the rate it set.
run_checks() {
	local rate=$1 st
	if ! poll 60 state_is running; then
		not_ok "tiltd runs as user tiltd" "SensorState '$(prop SensorState)': $(tiltd_log)"
		return 1
	fi
	ok "tiltd runs as user tiltd"
	st=$(awk '/^(Uid|Gid):/ { printf "%s %s %s %s %s ", $1, $2, $3, $4, $5 }
		/^Cap(Inh|Prm|Eff|Bnd|Amb):/ { printf "%s %s ", $1, $2 }' "/proc/$TILTD_PID/status")
	check_eq "tiltd's ids are tiltd's, its capability sets empty" \
		"Uid: $ID $ID $ID $ID Gid: $ID $ID $ID $ID CapInh: 0000000000000000 CapPrm: 0000000000000000 CapEff: 0000000000000000 CapBnd: 0000000000000000 CapAmb: 0000000000000000 " \
		"$st"
	check_near "SampleRate on the bus is the requested $rate Hz" "$rate" "$(prop SampleRate)" 0.5
	check_near "the driver's sampling_frequency is $rate Hz (written by tiltd)" "$rate" \
		"$(rd_file "$dev/sampling_frequency")" 0.5
	check_eq "the buffer is enabled (tiltd captures through /dev, not raw reads)" 1 \
		"$(rd_file "$dev/buffer/enable")"
	check "the emulator answers bursts (buffered capture runs)" wait_streaming 30
}

avail=$(rd_file "$dev/sampling_frequency_available")
RATE1=250 RATE2=100
# Offered as decimals ("250.000000").
offered() { awk -v l="$avail" -v r="$1" 'BEGIN { n = split(l, a, " "); for (i = 1; i <= n; i++)
	if (a[i] + 0 == r + 0) exit 0; exit 1 }'; }
check "rate $RATE1 Hz offered ($avail)" offered $RATE1
check "rate $RATE2 Hz offered" offered $RATE2

CTX=rate-$RATE1
t0=$SECONDS
emul_set accel_x 0
emul_set accel_y 0
emul_set accel_z 16384
start_tiltd a "$RATE1"
if run_checks "$RATE1"; then
	attitude 0 0 0 0 16384
	alarm_becomes 0 "off at level"
	# 16384 (sin 10°, 0, cos 10°)
	attitude 10 0 2845 0 16135
	alarm_becomes 1 "on at 10° (beyond 5°)"
	check "tiltctl status as root on the bus" tctl status
fi
stop_tiltd
alarm_becomes 0 "released when tiltd exits"
note "phase took $((SECONDS - t0)) s"

CTX=rate-$RATE2
t0=$SECONDS
start_tiltd b "$RATE2"
if run_checks "$RATE2"; then
	# 16384 (0, sin -7°, cos 7°)
	attitude 0 -7 0 -1997 16262
	alarm_becomes 1 "on at roll -7°"
	attitude 0 0 0 0 16384
	alarm_becomes 0 "off at level again"
fi
stop_tiltd
note "phase took $((SECONDS - t0)) s"
CTX=""
if grep -qiE "permission denied|operation not permitted" "$WORK"/tiltd-*.log; then
	not_ok "tiltd's logs have no permission errors" "$(grep -hiE -m 2 "permission denied|operation not permitted" "$WORK"/tiltd-*.log | tr '\n' ' ')"
else
	ok "tiltd's logs have no permission errors"
fi

# --- calibration bias: root's only ------------------------------------------------------

f=$dev/in_accel_x_calibbias
b0=$(rd_file "$f")
out=$("${AS_TILTD[@]}" sh -c "echo 5 >$f" 2>&1)
rc=$?
if [ $rc -ne 0 ] && [[ $out == *"Permission denied"* || $out == *"Operation not permitted"* ]]; then
	ok "user tiltd may not write in_accel_x_calibbias"
else
	not_ok "user tiltd may not write in_accel_x_calibbias" "status $rc: $out"
fi
check_eq "in_accel_x_calibbias unchanged after the refused write" "$b0" "$(rd_file "$f")"
check "root writes in_accel_x_calibbias" bash -c "echo $((b0 + 5)) >$f"
check_eq "in_accel_x_calibbias reads back root's value" "$((b0 + 5))" "$(rd_file "$f")"
echo "$b0" >"$f"
check_eq "in_accel_x_calibbias restored" "$b0" "$(rd_file "$f")"

# --- teardown ---------------------------------------------------------------------------

t0=$SECONDS
cleanup
note "cleanup took $((SECONDS - t0)) s"
emul_defaults
detach
check "driver unloads" rmmod adxc1500
check "emulator unloads" rmmod adxc150x_emul

# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# systemd-udevd inside the guest, for the suites that need udev's rules applied
# to the emulated part (72-unprivileged, 75-sensor-proxy): start it, replay the
# "add" events of some subsystems, stop it. Sourced after lib.sh and
# tiltd-lib.sh (poll, stop_pid), not run.

UDEVD=/lib/systemd/systemd-udevd
UDEVD_PID=""

# udevd_start LOG: udevd in the background with its debug log in LOG; succeeds
# once it answers. The guest runs chrooted into the host's root, which
# systemd's tools refuse to act in unless told.
udevd_start() {
	export SYSTEMD_IGNORE_CHROOT=1
	"$UDEVD" --debug >"$1" 2>&1 &
	UDEVD_PID=$!
	# A uevent sent before udevd listens is lost: trigger once it answers a
	# ping (its rules and hwdb are read over 9p, slow under emulation).
	poll 120 udevadm control --ping
}

# udevd_trigger SUBSYSTEM...: replay "add" for the devices of these subsystems
# and wait until udevd has handled every event (its RUN programs included).
udevd_trigger() {
	local s args=()
	for s in "$@"; do
		args+=("--subsystem-match=$s")
	done
	udevadm trigger "${args[@]}" --action=add
	udevadm settle --timeout=120
}

udevd_stop() {
	stop_pid "$UDEVD_PID"
	UDEVD_PID=""
}

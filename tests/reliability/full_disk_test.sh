#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A state directory that cannot take the new calibration: tiltd's state directory
# on a tiny tmpfs (64 kB, 64 inodes) that is full when Commit writes — no data
# block left, then no inode left — and then the same tmpfs remounted read-only.
# Each time Commit must fail with org.tiltd.Error.StoreFailed naming the cause,
# the old calibration file must be intact (bytes compared), still applied
# (Export, CalibrationState, Pitch/Roll within the zero calibration's tolerance)
# and the new one still pending; once there is room again the same Commit
# succeeds. A damaged file that tiltd refuses stays where it is when the store
# fails. Needs root (mount); otherwise it says SKIP and why (exit 77).
# usage: tests/reliability/full_disk_test.sh BUILD_DIR
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd) || { echo "full_disk_test: no build directory ${1:-}" >&2; exit 2; }
tiltd_bin=$build/bin/tiltd
tiltctl_bin=$build/bin/tiltctl
for b in "$tiltd_bin" "$tiltctl_bin"; do
	[ -x "$b" ] || { echo "full_disk_test: $b not built (make userspace)" >&2; exit 2; }
done
if [ "$(id -u)" -ne 0 ]; then
	echo "SKIP full_disk_test: mounting the tiny and the read-only tmpfs needs root (uid $(id -u))"
	exit 77
fi
for tool in dbus-daemon gdbus mount umount dd; do
	command -v "$tool" >/dev/null || { echo "full_disk_test: $tool missing (scripts/deps.sh dbus)" >&2; exit 2; }
done

# shellcheck source=tests/dbus/lib.sh
. "$src/tests/dbus/lib.sh"

work=$(mktemp -d /tmp/tilt-full-disk.XXXXXX)
TILTCTL=$tiltctl_bin
mounted=
cleanup() {
	stop_tiltd
	stop_bus
	[ -n "$mounted" ] && umount "$work/state"
	[ "$failed" -eq 0 ] && rm -rf "$work" || echo "logs kept in $work"
}
trap cleanup EXIT

# Zero-calibrated at level, read level: only noise is left (tests/dbus/run.sh).
tol_zero_level=0.2

cal() { # cal METHOD [ARG...]: one Calibration call
	local m=$1
	shift
	gdbus call --address "$ADDR" --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 \
		--timeout 30 --method "org.tiltd.Tilt1.Calibration.$m" "$@"
}
# The active calibration as tiltd exports it (the text of its store file).
exported() { "$TILTCTL" export --bus-address="$ADDR"; }
# new_pending: a fresh level capture computed into a pending zero calibration.
new_pending() { cal Reset false >/dev/null && cal Capture level 300 >/dev/null && cal Compute zero >/dev/null; }
temps_left() { find "$work/state" -maxdepth 1 -name '.*.tmp-*' | wc -l; }

# commit_fails_keeping REASON: Commit fails with StoreFailed naming REASON; the
# file on disk, the applied calibration and the pending one are as before.
commit_fails_keeping() {
	local out
	if out=$(cal Commit 2>&1); then
		echo "Commit succeeded: $out"
		return 1
	fi
	grep -q "GDBus.Error:org.tiltd.Error.StoreFailed: cannot store the calibration: .*$1" <<<"$out" ||
		{ echo "not StoreFailed naming '$1': $out"; return 1; }
	echo "        $out" | cut -c1-220
	cmp "$work/state/calibration.json" "$work/old.json" || { echo "the file on disk changed"; return 1; }
	[ "$(exported)" = "$(cat "$work/old.json")" ] || { echo "tiltd no longer applies the old calibration"; return 1; }
	[ "$(prop_value CalibrationState)" = zero ] || { echo "CalibrationState $(prop_value CalibrationState)"; return 1; }
	[ "$("$TILTCTL" get Pending --bus-address="$ADDR")" = yes ] || { echo "the new calibration is no longer pending"; return 1; }
	near "$(prop_busctl Pitch)" 0 "$tol_zero_level" && near "$(prop_busctl Roll)" 0 "$tol_zero_level" || return 1
	[ "$(temps_left)" -eq 0 ] || { echo "temp files left: $(ls -a "$work/state")"; return 1; }
}

fill_blocks() { dd if=/dev/zero of="$work/state/filler" bs=4096 status=none 2>/dev/null; sync; }
fill_inodes() {
	local i=0
	mkdir -p "$work/state/inodes" || return 0
	while touch "$work/state/inodes/$i" 2>/dev/null; do i=$((i + 1)); done
}
free_blocks() { stat -f -c %a "$work/state"; }
free_inodes() { stat -f -c %d "$work/state"; }
make_room() { rm -rf "$work/state/filler" "$work/state/inodes"; }

t0=$SECONDS
echo "== full disk: tiltd's state directory on a 64 kB tmpfs"
mkdir -p "$work/state"
mount -t tmpfs -o size=64k,nr_inodes=64,mode=0755 tilt-full-disk "$work/state" ||
	{ fail "mount a 64 kB tmpfs"; summary; }
mounted=1
start_bus || { echo "full_disk_test: cannot start dbus-daemon" >&2; exit 1; }
start_tiltd pitch=0,roll=0 || { fail "tiltd starts on the tiny tmpfs"; summary; }

# The tracker's state is written when a period is kept, at shutdown and by
# ResetOffsetTracking: the reset puts it on disk for the checks below.
new_pending && cal Commit >/dev/null && cal ResetOffsetTracking >/dev/null
check "a zero calibration committed while there is room, the tracker state saved" \
	test -s "$work/state/calibration.json" -a -s "$work/state/offset_tracker.json"
cp "$work/state/calibration.json" "$work/old.json"
cp "$work/state/offset_tracker.json" "$work/old-tracker.json"
check "another one computed and pending" new_pending

fill_blocks
check "the tmpfs is full: $(free_blocks) blocks free" test "$(free_blocks)" -eq 0
check "Commit on a full disk: StoreFailed (No space left), old file intact and applied, new one pending" \
	commit_fails_keeping "No space left on device"
check "the offset tracker's state is intact" cmp "$work/state/offset_tracker.json" "$work/old-tracker.json"
check "OffsetTracking still tracking" test "$(prop_value OffsetTracking)" = tracking
make_room

fill_inodes
check "no inode left: $(free_inodes) free" test "$(free_inodes)" -eq 0
check "Commit without a free inode: StoreFailed (No space left), old file intact and applied" \
	commit_fails_keeping "cannot create a temp file in $work/state: No space left on device"
make_room

check "with room again the same Commit succeeds" cal Commit
check "…and the file on disk is the new calibration, applied" \
	bash -c "! cmp -s '$work/state/calibration.json' '$work/old.json' && [ \"\$('$TILTCTL' export --bus-address='$ADDR')\" = \"\$(cat '$work/state/calibration.json')\" ]"
stop_tiltd
start_tiltd pitch=0,roll=0 || fail "tiltd restarts"
check "…and tiltd restarts with it" bash -c "[ \"\$('$TILTCTL' export --bus-address='$ADDR')\" = \"\$(cat '$work/state/calibration.json')\" ]"

echo "== read-only state directory (the tmpfs remounted read-only)"
cal ResetOffsetTracking >/dev/null
cp "$work/state/calibration.json" "$work/old.json"
cp "$work/state/offset_tracker.json" "$work/old-tracker.json"
new_pending
mount -o remount,ro "$work/state" || fail "remount read-only"
check "Commit on a read-only directory: StoreFailed (Read-only file system), old file intact and applied" \
	commit_fails_keeping "Read-only file system"
check "factory Reset on a read-only directory: StoreFailed (cannot delete)" \
	gdbus_error_is org.tiltd.Error.StoreFailed org.tiltd.Tilt1.Calibration.Reset true
check "…the file still there and still applied" \
	bash -c "cmp '$work/state/calibration.json' '$work/old.json' && [ \"\$('$TILTCTL' export --bus-address='$ADDR')\" = \"\$(cat '$work/old.json')\" ] && [ \"\$('$TILTCTL' get CalibrationState --bus-address='$ADDR')\" = zero ]"
check "…and the pending calibration it would have dropped is still pending" \
	test "$("$TILTCTL" get Pending --bus-address="$ADDR")" = yes
seen_before=$(prop_value OffsetPeriodsSeen)
check "ResetOffsetTracking on a read-only directory: StoreFailed" \
	gdbus_error_is org.tiltd.Error.StoreFailed org.tiltd.Tilt1.Calibration.ResetOffsetTracking
check "…the tracker state on disk untouched and nothing forgotten (OffsetPeriodsSeen $seen_before)" \
	bash -c "cmp '$work/state/offset_tracker.json' '$work/old-tracker.json' && [ \"\$('$TILTCTL' get OffsetPeriodsSeen --bus-address='$ADDR')\" = '$seen_before' ]"
stop_tiltd
start_tiltd pitch=0,roll=0 || fail "tiltd starts on a read-only state directory"
check "tiltd starts on the read-only directory with the calibration on disk" \
	bash -c "[ \"\$('$TILTCTL' export --bus-address='$ADDR')\" = \"\$(cat '$work/old.json')\" ]"
check "…and the tracker state on disk is untouched" cmp "$work/state/offset_tracker.json" "$work/old-tracker.json"
stop_tiltd
mount -o remount,rw "$work/state" || fail "remount read-write"

echo "== a refused (damaged) file and a full disk"
printf '{ "format": "tilt-calibration", "truncated' >"$work/state/calibration.json"
cp "$work/state/calibration.json" "$work/damaged.json"
start_tiltd pitch=0,roll=0 || fail "tiltd starts beside a damaged file"
state=$(prop_value CalibrationState)
check "the damaged file is refused: CalibrationState '${state:0:60}…'" refused_naming "$state" "calibration.json"
new_pending
fill_blocks
check "Commit on a full disk: StoreFailed" gdbus_error_is org.tiltd.Error.StoreFailed org.tiltd.Tilt1.Calibration.Commit
check "…the refused file stays where it was, nothing moved aside or left" \
	bash -c "cmp '$work/state/calibration.json' '$work/damaged.json' && [ -z \"\$(find '$work/state' -maxdepth 1 -name '*.refused*' -o -maxdepth 1 -name '.*.tmp-*')\" ]"
check "…and CalibrationState still says why it is refused" test "$(prop_value CalibrationState)" = "$state"
make_room
check "with room again Commit succeeds and moves the refused file aside" \
	bash -c "gdbus call --address '$ADDR' --dest org.tiltd.Tilt1 --object-path /org/tiltd/Tilt1 --method org.tiltd.Tilt1.Calibration.Commit >/dev/null && cmp '$work/state/calibration.json.refused' '$work/damaged.json' && [ \"\$('$TILTCTL' get CalibrationState --bus-address='$ADDR')\" = zero ]"
stop_tiltd
echo "  wall time: $((SECONDS - t0)) s"
summary

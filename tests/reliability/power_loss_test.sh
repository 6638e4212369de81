#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Power loss during a write: kill -9 at random moments inside the atomic write of
# tiltd's Calibration.Commit (the calibration, then the offset tracker's state),
# POWER_LOSS_ITERATIONS times (1000), and of `tiltctl calibrate -o PATH` and
# `tiltctl export PATH`, POWER_LOSS_TILTCTL_ITERATIONS times each (1000 too; each
# costs a process start, slow on a loaded machine). After every kill the file is
# exactly the old or the new one, and the restarted tiltd reports the
# calibration on disk and has removed the temp files the kill left
# (power_loss.py). tiltctl's temp files are left as they are (harmless: a
# hidden unique name nothing reads).
# tiltd runs on the simulated part on a private bus (tests/dbus/lib.sh), its
# state directory under /var/tmp: on disk (real fsyncs), where /tmp may be a tmpfs.
# usage: tests/reliability/power_loss_test.sh BUILD_DIR
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd) || { echo "power_loss_test: no build directory ${1:-}" >&2; exit 2; }
tiltd_bin=$build/bin/tiltd
tiltctl_bin=$build/bin/tiltctl
iterations=${POWER_LOSS_ITERATIONS:-1000}
tiltctl_iterations=${POWER_LOSS_TILTCTL_ITERATIONS:-1000}
# Debian's interpreter: python3-gi is installed for it, not for another python3 on PATH.
py=/usr/bin/python3
for b in "$tiltd_bin" "$tiltctl_bin"; do
	[ -x "$b" ] || { echo "power_loss_test: $b not built (make userspace)" >&2; exit 2; }
done
for tool in dbus-daemon "$py"; do
	command -v "$tool" >/dev/null || { echo "power_loss_test: $tool missing (scripts/deps.sh dbus)" >&2; exit 2; }
done
"$py" -c 'import gi' 2>/dev/null || { echo "power_loss_test: python3-gi missing (scripts/deps.sh dbus)" >&2; exit 2; }

# shellcheck source=tests/dbus/lib.sh
. "$src/tests/dbus/lib.sh"

work=$(mktemp -d /var/tmp/tilt-power-loss.XXXXXX)
trap 'stop_bus; [ "$failed" -eq 0 ] && rm -rf "$work" || echo "logs kept in $work"' EXIT

echo "== power loss: kill -9 inside the write: tiltd $iterations times, tiltctl calibrate and export $tiltctl_iterations times each"
start_bus || { echo "power_loss_test: cannot start dbus-daemon" >&2; exit 1; }

run() { # run WHAT MODE ITERATIONS [ARGS...]
	local what=$1 mode=$2 n=$3 rc
	shift 3
	"$py" "$here/power_loss.py" "$mode" --tiltd="$tiltd_bin" --tiltctl="$tiltctl_bin" \
		--address="$ADDR" --work="$work" --iterations="$n" "$@"
	rc=$?
	if [ "$rc" -eq 0 ]; then pass "$what"; else fail "$what"; fi
}

t0=$SECONDS
run "tiltd Commit killed $iterations times: calibration and tracker state old or new, tiltd restarts with the file on disk" \
	tiltd "$iterations" --state="$work/state" --require-cleanup
t_tiltd=$((SECONDS - t0))

# A level capture (OLD: a zero calibration) and six ±1 g ones (NEW: six-position).
mkdir -p "$work/captures"
for pos in level +x -x +y -y +z -z; do
	"$tiltctl_bin" simulate --seed 3 --position="$pos" --samples 200 -o "$work/captures/$pos.csv" \
		>>"$work/simulate.log" 2>&1 || { cat "$work/simulate.log"; fail "tiltctl simulate --position=$pos"; summary; }
done
t0=$SECONDS
run "tiltctl calibrate -o PATH killed $tiltctl_iterations times: PATH old or new" calibrate "$tiltctl_iterations" \
	--captures="$work/captures"
t_calibrate=$((SECONDS - t0))
t0=$SECONDS
run "tiltctl export PATH killed $tiltctl_iterations times: PATH old or new" export "$tiltctl_iterations" \
	--state="$work/state-export"
t_export=$((SECONDS - t0))
echo "  wall time: tiltd ${t_tiltd} s, tiltctl calibrate ${t_calibrate} s, tiltctl export ${t_export} s"
summary

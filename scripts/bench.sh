#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make bench: the accuracy Monte Carlo and the performance figures. Measures and
# prints each figure beside its target with "met" or "NOT MET"; a missed target
# never changes the exit status (wall-clock figures are not test assertions).
#   scripts/bench.sh BUILD_DIR
# Environment: TILT_BENCH_PARTS (Monte Carlo parts, default 1000),
# TILT_BENCH_SERVICE_PARTS (service-life Monte Carlo parts of each kind, default 100),
# TILT_BENCH_TILTD_SECONDS (tiltd measuring window, default 30), TILT_BENCH_GUEST=0
# (skip the guest's tiltd/iio-sensor-proxy comparison), TILT_KERNELS (the
# guest's kernels, default 61), TILT_BENCH_KERNEL_OUT (its output directory,
# default BUILD_DIR/kernel-bench).
set -euo pipefail

BUILD=$(cd "${1:-build}" && pwd)
BIN=$BUILD/bin
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/tilt-bench.XXXXXX)
TILTD_PID=
BUS_PID=
cleanup() {
	summary
	[ -n "$TILTD_PID" ] && kill -TERM "$TILTD_PID" 2>/dev/null && wait "$TILTD_PID" 2>/dev/null
	[ -n "$BUS_PID" ] && kill "$BUS_PID" 2>/dev/null && wait "$BUS_PID" 2>/dev/null
	rm -rf "$work"
}
trap cleanup EXIT

for b in bench_accuracy_mc bench_service_life_mc bench_pipeline bench_pipeline_instructions; do
	[ -x "$BIN/$b" ] || cmake --build "$BUILD" --target "$b" -j 2
done

section() { printf '\n=== %s\n\n' "$1"; }

# The closing table: the Monte Carlo's own summary, then every performance figure
# with its target. Printed on every exit path, so a skipped section still reports.
summary_rows=()
summary() {
	[ -f "$work/mc.txt" ] || return 0
	section "Summary"
	sed -n '/^Summary (degrees)/,/^  the corner/p' "$work/mc.txt"
	if [ -f "$work/service.txt" ]; then
		printf '\nservice life (worst over pitch and roll)\n'
		sed -n '/^  ADXC150/p' "$work/service.txt"
	fi
	printf '\n%-56s %10s %10s  %s\n' "performance" "measured" "target" "status"
	local r
	for r in "${summary_rows[@]}"; do
		IFS='|' read -r what v t st <<<"$r"
		printf '  %-54s %10s %10s  %s\n' "$what" "$v" "$t" "$st"
	done
}

section "Accuracy Monte Carlo (tests/bench/accuracy_mc.cpp)"
"$BIN/bench_accuracy_mc" --parts "${TILT_BENCH_PARTS:-1000}" | tee "$work/mc.txt"

section "Service-life Monte Carlo: in-service offset tracking (tests/bench/service_life_mc.cpp)"
"$BIN/bench_service_life_mc" --parts "${TILT_BENCH_SERVICE_PARTS:-100}" | tee "$work/service.txt"

section "Pipeline timing (Google Benchmark, tests/bench/pipeline_bench.cpp)"
"$BIN/bench_pipeline" --benchmark_min_time=0.5 2>&1 | grep -v 'Library was built as DEBUG'

section "Instructions per sample (callgrind, tests/bench/pipeline_instructions.cpp)"
# Two runs with different sample counts: the difference of the instruction counts
# over the difference of the samples is the per-sample cost, setup cancelled.
instructions() { # SAMPLES READ_EVERY
	valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" \
		"$BIN/bench_pipeline_instructions" "$1" "$2" >/dev/null 2>"$work/cg.log"
	sed -n 's/^==[0-9]*== Collected : \([0-9]*\)$/\1/p' "$work/cg.log"
}
per_sample() { # READ_EVERY
	local n1=200000 n2=1000000 i1 i2
	i1=$(instructions $n1 "$1")
	i2=$(instructions $n2 "$1")
	echo $(( (i2 - i1) / (n2 - n1) ))
}
if command -v valgrind >/dev/null; then
	ips_read=$(per_sample 100)
	ips_push=$(per_sample 0)
	echo "instructions per sample: $ips_read, target < 200: $( [ "$ips_read" -lt 200 ] && echo met || echo 'NOT MET')   [push, and a reading every 100th sample as tiltd at 10 Hz]"
	echo "instructions per sample: $ips_push (push only)"
	summary_rows+=("instructions per sample, push + reading every 100th|$ips_read|< 200|$( [ "$ips_read" -lt 200 ] && echo met || echo 'NOT MET')")
	summary_rows+=("instructions per sample, push only|$ips_push|-|-")
else
	echo "valgrind not installed (make deps): instructions per sample not measured"
fi

section "tiltd and iio-sensor-proxy following the same emulated part in one guest (tests/kernel/guest/bench/cpu-share.sh)"
# One boot of a test kernel (tests/kernel/vm/run.sh) whose guest runs the
# bench directory instead of the suites. Never fails make bench: a missing tool
# or a failed boot is "not measured", with the reason.
guest_rows() { # guest_rows FIGURES KVER: the table of one kernel's figures
	awk -v kver="$2" -v host="$(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)" '
	function kv(line, key,   n, i, a, b) {
		n = split(line, a, " ")
		for (i = 1; i <= n; i++) { split(a[i], b, "="); if (b[1] == key) return substr(a[i], length(key) + 2) }
		return ""
	}
	/^window_s=/ { win = kv($0, "window_s"); rate = kv($0, "rate_hz") }
	/^error=/ { err = substr($0, 7) }
	/^phase=/ {
		ph = kv($0, "phase"); pr = kv($0, "proc")
		if (pr == "guest") { gb[ph] = 100 * kv($0, "busy_ticks") / kv($0, "total_ticks"); next }
		if (pr == "emulator") { bursts = kv($0, "bursts"); next }
		if (pr == "buffer") { wm = kv($0, "watermark"); blen = kv($0, "length"); next }
		k = ph "/" pr; seen[k] = 1
		pct[k] = 100 * kv($0, "cpu_ns") / kv($0, "wall_ns"); ns[k] = kv($0, "cpu_ns")
		wall[ph] = kv($0, "wall_ns"); hwm[k] = kv($0, "hwm_kb"); thr[k] = kv($0, "threads")
		runs[k] = kv($0, "runs") / (kv($0, "wall_ns") / 1e9); ticks[k] = kv($0, "ticks")
		if (kv($0, "sys_ticks") != "") ticks[k] = ticks[k] " (" kv($0, "sys_ticks") ")"
		if (kv($0, "ended") > 0) thr[k] = thr[k] " (" kv($0, "ended") " ended)"
	}
	function row(what, k) {
		if (!(k in seen)) { printf "  %-38s %14s\n", what, "not measured"; return }
		printf "  %-38s %14.0f %9.3f %% %8.1f %11s %7.2f MB  %s\n", what, ns[k], pct[k], runs[k], ticks[k], hwm[k] / 1024, thr[k]
	}
	END {
		if (err != "") { print "not measured: " err; exit }
		printf "kernel %s, window %s s per process, TCG guest (1 vCPU); host %s\n\n", kver, win, host
		printf "  %-38s %14s %11s %8s %11s %10s  %s\n", "process", "ns on CPU", "of one CPU", "runs/s", "ticks (sys)", "VmHWM", "threads"
		row("iio-sensor-proxy, polling (claimed)", "proxy/iio-sensor-proxy")
		row("tiltd, " rate " Hz buffered", "tiltd/tiltd")
		row("  monitor-sensor (the proxy'"'"'s client)", "proxy/monitor-sensor")
		row("  dbus-daemon, proxy phase", "proxy/dbus-daemon")
		row("  dbus-daemon, tiltd phase", "tiltd/dbus-daemon")
		if (bursts != "" && wall["tiltd"] > 0)
			printf "  the emulator answered %d bursts in tiltd'"'"'s window: %.0f samples/s\n", bursts, bursts / (wall["tiltd"] / 1e9)
		if (wm != "")
			printf "  the driver'"'"'s buffer while tiltd read it: watermark %s, length %s samples\n", wm, blen
		printf "  guest CPU busy (/proc/stat): %.1f %% with nobody reading, %.1f %% with the proxy, %.1f %% with tiltd\n",
			gb["idle"], gb["proxy"], gb["tiltd"]
		p = "proxy/iio-sensor-proxy"; t = "tiltd/tiltd"
		if ((p in seen) && (t in seen) && pct[p] > 0) {
			r = pct[t] / pct[p]
			printf "  ratio tiltd / iio-sensor-proxy: CPU %.3f, VmHWM %.2f; target CPU < 0.1: %s\n",
				r, hwm[t] / hwm[p], (r < 0.1 ? "met" : "NOT MET")
			printf "ROW|tiltd/iio-sensor-proxy CPU, %s guest (ratio)|%.3f|< 0.1|%s\n", kver, r, (r < 0.1 ? "met" : "NOT MET")
			printf "ROW|tiltd/iio-sensor-proxy VmHWM, %s guest (ratio)|%.2f|-|-\n", kver, hwm[t] / hwm[p]
		} else {
			print "  ratio: not measured (a process did not run its window: results/result.txt)"
		}
	}' "$1"
}
guest_bench() {
	if [ "${TILT_BENCH_GUEST:-1}" = 0 ]; then
		echo "not measured: TILT_BENCH_GUEST=0"
		return
	fi
	if [ ! -x "$BIN/tiltd" ] || [ ! -x "$BIN/tiltctl" ]; then
		echo "not measured: tiltd or tiltctl not built in $BUILD"
		return
	fi
	local out=${TILT_BENCH_KERNEL_OUT:-$BUILD/kernel-bench} kernels=${TILT_KERNELS:-61} rc=0 line kver res n=0
	mkdir -p "$out"
	echo "booting test kernel(s) $kernels under QEMU (minutes under software emulation); log in $out/vm.log"
	TILT_KERNELS=$kernels TILT_KERNEL_OUT=$out TILT_BUILD=$BUILD \
		TILT_GUEST_SUITE_DIR=$src/tests/kernel/guest/bench \
		bash "$src/tests/kernel/vm/run.sh" >"$out/vm.log" 2>&1 || rc=$?
	# run.sh's summary: "test-kernel: PASS|FAIL <kver>: ..."
	while read -r line; do
		kver=${line#test-kernel: * }
		kver=${kver%%:*}
		res=$out/$kver/results
		n=$((n + 1))
		echo
		if [ ! -s "$res/cpu-share.txt" ]; then
			echo "$kver: not measured (${line#test-kernel: })"
			continue
		fi
		guest_rows "$res/cpu-share.txt" "$kver" >"$work/guest.txt"
		grep -v '^ROW|' "$work/guest.txt" || true
		while IFS= read -r line; do
			summary_rows+=("${line#ROW|}")
		done < <(grep '^ROW|' "$work/guest.txt")
		grep '^not ok' "$res/result.txt" | sed 's/^/  guest check failed: /' || true
	done < <(grep -E '^test-kernel: (PASS|FAIL) ' "$out/vm.log")
	if [ "$n" = 0 ]; then
		echo "not measured: the test kernel did not run (status $rc): $(grep -m 1 'error:' "$out/vm.log" || tail -n 1 "$out/vm.log")"
	fi
}
guest_bench

section "tiltd at 1 kHz on the dummy backend (CPU share, memory)"
if [ ! -x "$BIN/tiltd" ]; then
	echo "tiltd not built: skipped"
	exit 0
fi
cat >"$work/bus.conf" <<CONF
<!DOCTYPE busconfig PUBLIC "-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd">
<busconfig>
  <type>session</type>
  <listen>unix:path=$work/bus</listen>
  <auth>EXTERNAL</auth>
  <policy context="default">
    <allow send_destination="*" eavesdrop="true"/>
    <allow eavesdrop="true"/>
    <allow own="*"/>
  </policy>
</busconfig>
CONF
dbus-daemon --config-file="$work/bus.conf" --nofork --nopidfile >"$work/dbus.log" 2>&1 &
BUS_PID=$!
for _ in $(seq 50); do [ -S "$work/bus" ] && break; sleep 0.1; done
: >"$work/tiltd.conf" # an empty configuration: every setting at its default
"$BIN/tiltd" --config="$work/tiltd.conf" --bus-address="unix:path=$work/bus" --backend=dummy \
	--sample-rate=1000 --state-dir="$work/state" --log=stderr >"$work/tiltd.log" 2>&1 &
TILTD_PID=$!
secs=${TILT_BENCH_TILTD_SECONDS:-30}
sleep 2 # start-up (bus name, first readings) is not the steady state
if ! kill -0 "$TILTD_PID" 2>/dev/null; then
	echo "tiltd exited:"; sed 's/^/  /' "$work/tiltd.log"; TILTD_PID=; exit 1
fi
# CPU time in nanoseconds: the first field of schedstat, summed over tiltd's
# threads. utime/stime of /proc/PID/stat count 10 ms clock ticks, far too
# coarse for a process that runs a few milliseconds per second.
cpu_ns() {
	local f v _ t=0
	for f in /proc/"$TILTD_PID"/task/*/schedstat; do
		read -r v _ <"$f" 2>/dev/null || continue
		t=$((t + v))
	done
	echo "$t"
}
threads() { ls /proc/"$TILTD_PID"/task | wc -l; }
ticks() { awk '{ print $14 + $15 }' "/proc/$TILTD_PID/stat"; } # utime + stime
n0=$(threads); c0=$(cpu_ns); k0=$(ticks); w0=$(date +%s%N)
sleep "$secs"
c1=$(cpu_ns); k1=$(ticks); w1=$(date +%s%N); n1=$(threads)
hz=$(getconf CLK_TCK)
rss=$(awk '/^VmRSS/ { print $2 }' "/proc/$TILTD_PID/status")
hwm=$(awk '/^VmHWM/ { print $2 }' "/proc/$TILTD_PID/status")
anon=$(awk '/^RssAnon/ { print $2 }' "/proc/$TILTD_PID/status")
file=$(awk '/^RssFile/ { print $2 }' "/proc/$TILTD_PID/status")
read -r cpu_pct hwm_mb < <(awk -v c0="$c0" -v c1="$c1" -v w0="$w0" -v w1="$w1" \
	-v hwm="$hwm" 'BEGIN { printf "%.3f %.2f\n", 100 * (c1 - c0) / (w1 - w0), hwm / 1024 }')
cpu_status=$(awk -v v="$cpu_pct" 'BEGIN { print (v < 0.2 ? "met" : "NOT MET") }')
hwm_status=$(awk -v v="$hwm_mb" 'BEGIN { print (v < 4 ? "met" : "NOT MET") }')
summary_rows+=("tiltd CPU at 1 kHz, % of one core (schedstat, ${secs} s)|$cpu_pct|< 0.2|$cpu_status")
summary_rows+=("tiltd memory VmHWM, MB|$hwm_mb|< 4|$hwm_status")
awk -v c0="$c0" -v c1="$c1" -v w0="$w0" -v w1="$w1" -v k0="$k0" -v k1="$k1" -v hz="$hz" \
	-v n0="$n0" -v n1="$n1" -v st="$cpu_status" 'BEGIN {
	cpu = (c1 - c0) / 1e9; wall = (w1 - w0) / 1e9
	printf "CPU: %.4f s on CPU in %.1f s = %.3f %% of one core, target < 0.2 %%: %s\n",
		cpu, wall, 100 * cpu / wall, st
	printf "     (schedstat ns summed over %d thread(s) at start, %d at end; for comparison utime+stime counted %d clock ticks of %d ms)\n",
		n0, n1, k1 - k0, 1000 / hz
}'
awk -v rss="$rss" -v hwm="$hwm" -v anon="$anon" -v file="$file" -v st="$hwm_status" 'BEGIN {
	printf "memory: VmRSS %.2f MB, VmHWM %.2f MB, target < 4 MB: %s; of it RssAnon %.2f MB, RssFile %.2f MB (shared libraries)\n",
		rss / 1024, hwm / 1024, st, anon / 1024, file / 1024
}'

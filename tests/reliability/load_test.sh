#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Load: tiltd sampling the simulated part at 1 kHz on a private system-like bus
# (tests/dbus/lib.sh: deny by default plus the project's policy), with its
# watchdog on (WATCHDOG_USEC and a NOTIFY_SOCKET listener of our own), while
# 50 clients take every PropertiesChanged and 10 more call GetSnapshot at
# 100 Hz each for 30 s; 5 s in, a slow client subscribes to every signal, sends
# calls and never reads its socket again. All 61 clients are one process
# (load_client, one sd_bus connection each on one sd_event loop), so the load
# itself does not starve tiltd on 2 cores.
#
# What is asserted is what tiltd controls, never how fast the host is: the
# publish rate within its bound (per subscriber, against the grid tiltd
# publishes on), no sample dropped (SamplesDropped, from the samples' own
# timestamps), the watchdog pinged all through the load and never triggered,
# every GetSnapshot answered without error, RSS growth under 1 MB from a third
# of the way to the end (a leak check), signals and answers still flowing
# while the slow client sits there, and tiltd stopping cleanly on SIGTERM.
# CPU and RSS at start, middle and end are printed, not judged.
#
# usage: tests/reliability/load_test.sh BUILD_DIR    (as root, like
#        tests/dbus/run.sh: only root or user tiltd may own org.tiltd.Tilt1)
# TILT_LOAD_SECONDS shortens or lengthens the load (default 30).
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd) || { echo "load_test.sh: no build directory ${1:-}" >&2; exit 2; }
tiltd_bin=$build/bin/tiltd
TILTCTL=$build/bin/tiltctl
load_client=$build/bin/load_client
for b in "$tiltd_bin" "$TILTCTL" "$load_client"; do
	[ -x "$b" ] || { echo "load_test.sh: $b not built (cmake --build $build)" >&2; exit 2; }
done
# The project's policy lets only root (or user tiltd) own the name.
[ "$(id -u)" -eq 0 ] || { echo "SKIP: load_test.sh needs root (tiltd owns org.tiltd.Tilt1 under the project's policy)"; exit 77; }
for tool in dbus-daemon busctl gdbus python3; do
	command -v "$tool" >/dev/null || { echo "load_test.sh: $tool missing (make deps)" >&2; exit 2; }
done

# shellcheck source=tests/dbus/lib.sh
. "$src/tests/dbus/lib.sh"

sample_rate=1000
# Hz: below the 10 Hz at which the simulated part's samples arrive (one wakeup
# per 100 ms), so the rate limit has to hold tiltd back on every other wakeup.
publish_rate=5
subscribers=50
callers=10
call_rate=100          # Hz per caller
duration=${TILT_LOAD_SECONDS:-30}
slow_at=5              # s into the load
watchdog_usec=2000000  # tiltd pings every second (half the interval)
rss_growth_kb=1024

work=$(mktemp -d /tmp/tilt-load.XXXXXX)
LISTENER_PID=
# shellcheck disable=SC2317 # run by the EXIT trap
cleanup() {
	stop_tiltd
	stop_bus
	if [ -n "$LISTENER_PID" ]; then
		kill "$LISTENER_PID" 2>/dev/null
		wait "$LISTENER_PID" 2>/dev/null
	fi
	if [ "$failed" -eq 0 ]; then rm -rf "$work"; else echo "logs kept in $work"; fi
}
trap cleanup EXIT

started=$(date +%s)
echo "== load: tiltd at $sample_rate Hz, publish_rate $publish_rate Hz; $subscribers subscribers," \
	"$callers callers of GetSnapshot at $call_rate Hz, a slow client from ${slow_at} s; ${duration} s" \
	"(load average $(cut -d' ' -f1-3 /proc/loadavg))"
start_bus || { echo "load_test.sh: cannot start dbus-daemon" >&2; exit 1; }

python3 "$here/notify_listener.py" "$work/notify.sock" "$work/notify.log" &
LISTENER_PID=$!
for _ in $(seq 50); do
	[ -S "$work/notify.sock" ] && break
	sleep 0.1
done
[ -S "$work/notify.sock" ] || { fail "the NOTIFY_SOCKET listener starts"; summary; }

# Deadband 0: every publish period has a changed reading (the part's noise), so
# tiltd publishes as often as its rate limit lets it.
export NOTIFY_SOCKET=$work/notify.sock WATCHDOG_USEC=$watchdog_usec
start_tiltd pitch=5,roll=-3 --sample-rate=$sample_rate --publish-rate=$publish_rate --deadband=0 ||
	{ fail "tiltd starts with the watchdog on"; summary; }
export -n NOTIFY_SOCKET WATCHDOG_USEC
unset NOTIFY_SOCKET WATCHDOG_USEC
pass "tiltd starts with the watchdog on (WATCHDOG_USEC=$watchdog_usec, NOTIFY_SOCKET of the test)"
check "tiltd told the listener READY=1" grep -q ' READY=1$' "$work/notify.log"
check "SamplesDropped is 0 before the load" test "$(prop_busctl SamplesDropped)" = 0
# The name is on the bus before the first batch is averaged: until then Pitch
# is NaN ("not available", as it should be). The load asserts a reading in
# every snapshot, so it starts once there is one.
first_reading() {
	local i p
	for i in $(seq 100); do
		p=$(prop_busctl Pitch)
		case $p in '' | *nan* | *NaN*) sleep 0.1 ;; *) return 0 ;; esac
	done
	return 1
}
check "tiltd publishes a finite Pitch before the load" first_reading

bus_ticks() { awk '{print $14 + $15}' "/proc/$BUS_PID/stat"; }
bus_before=$(bus_ticks)
TIMEFORMAT='%U %S %R'
{ time "$load_client" --address="$ADDR" --tiltd-pid="$TILTD_PID" --subscribers=$subscribers \
	--callers=$callers --call-rate=$call_rate --duration="$duration" --slow-at=$slow_at \
	>"$work/load.json" 2>"$work/load.err"; } 2>"$work/load.time"
client_rc=$?
bus_after=$(bus_ticks)
cat "$work/load.err"
check "the load client ran to the end" test "$client_rc" -eq 0
[ "$client_rc" -eq 0 ] || summary

# After the load: tiltd still pings (it did not stop), then stops cleanly.
ping_after() {
	python3 - "$work/notify.log" "$work/load.json" <<'PY'
import json, sys
end = json.load(open(sys.argv[2]))
end = end["t0_monotonic"] + end["load_end"]
sys.exit(0 if any(l.split()[1] == "WATCHDOG=1" and float(l.split()[0]) > end
                  for l in open(sys.argv[1]) if len(l.split()) >= 2) else 1)
PY
}
for _ in $(seq 60); do
	ping_after && break
	sleep 0.1
done
check "tiltd still pings the watchdog after the load" ping_after
check "SamplesDropped is 0 after the load (busctl)" test "$(prop_busctl SamplesDropped)" = 0
term_tiltd
check "tiltd stops on SIGTERM with exit 0 after the load" test "$TILTD_RC" = 0
# shellcheck disable=SC2016 # $1 is the inner shell's
check "tiltd logged no failure to send on the bus" \
	bash -c '! grep -E "Failed to (emit|send)|Event loop failed" "$1"' _ "$work/tiltd.$tiltd_runs.log"

# The judgement of the load client's counts and the listener's pings.
python3 - "$work/load.json" "$work/notify.log" "$work/load.time" "$bus_before" "$bus_after" \
	"$publish_rate" "$watchdog_usec" "$rss_growth_kb" "$subscribers" "$callers" \
	"$(getconf CLK_TCK)" >"$work/judge.txt" <<'PY'
import json, math, sys

load = json.load(open(sys.argv[1]))
pings, triggers = [], []
for line in open(sys.argv[2]):
    parts = line.split(maxsplit=1)
    if len(parts) == 2:
        t, field = float(parts[0]), parts[1].strip()
        if field == "WATCHDOG=1":
            pings.append(t)
        elif field.startswith("WATCHDOG=trigger"):
            triggers.append(t)
user, system, real = map(float, open(sys.argv[3]).read().split())
bus_ticks = int(sys.argv[5]) - int(sys.argv[4])
rate, wd_usec, rss_limit = float(sys.argv[6]), int(sys.argv[7]), int(sys.argv[8])
n_subs, n_callers, clk_tck = int(sys.argv[9]), int(sys.argv[10]), int(sys.argv[11])
t0, duration, load_end = load["t0_monotonic"], load["duration"], load["load_end"]
results = []

def check(ok, what):
    results.append(bool(ok))
    print(("  ok    " if ok else "  FAIL  ") + what)

def note(what):
    print("  note  " + what)

subs, callers, slow = load["subscribers"], load["callers"], load["slow"]
check(len(subs) == n_subs and all(s["error"] == 0 for s in subs),
      f"all {n_subs} subscribers' matches accepted by the bus")

# The publish grid: in any stretch of T s of tiltd's clock at most floor(R·T)+2
# publications (two may fall in one period at its ends); one more for a signal
# already on its way when the match went in. The window is from sending the
# match to the end of the load.
over = [(s["id"], s["main"], math.floor(rate * s["window"]) + 3) for s in subs
        if s["main"] > math.floor(rate * s["window"]) + 3]
counts = [s["main"] for s in subs]
window = max(s["window"] for s in subs)
check(not over, f"publish rate within its bound for every subscriber: {min(counts)}..{max(counts)} "
      f"PropertiesChanged of org.tiltd.Tilt1 in {window:.1f} s, bound {math.floor(rate * window) + 3} "
      f"(floor({rate:g}/s × window) + 3)" + (f"; over: {over[:5]}" if over else ""))
# Loose lower bound from the samples the signals covered (their Timestamps'
# span, i.e. sample count / SampleRate): a starved tiltd may merge wakeups, so a
# quarter of the grid is asked for, not the grid.
under = [(s["id"], s["main"], s["ts_span"]) for s in subs
         if s["main"] < max(1.0, rate * s["ts_span"] / 4.0)]
spans = [s["ts_span"] for s in subs]
check(not under, f"every subscriber got at least a quarter of the grid over the sample time its "
      f"signals span ({min(spans):.2f}..{max(spans):.2f} s of samples)" + (f"; under: {under[:5]}" if under else ""))
other = sum(s["other"] for s in subs)
note(f"PropertiesChanged of the Calibration interface: {other} in all (state changes, not rate-limited)")
note(f"longest wait between two signals at a subscriber: {max(s['max_gap'] for s in subs):.3f} s "
     f"(not asserted: the host's scheduling)")

answered = sum(c["answered"] for c in callers)
errors = sum(c["errors"] for c in callers)
first_errors = [c["first_error"] for c in callers if c["first_error"]]
check(len(callers) == n_callers and errors == 0 and all(c["answered"] > 0 for c in callers),
      f"every GetSnapshot answered without error: {answered} answers to {n_callers} callers, {errors} errors"
      + (f" ({first_errors[0]})" if first_errors else ""))
bad = [c for c in callers if c["not_running"] or c["no_pitch"]]
check(not bad, "every snapshot says SensorState running with a finite Pitch"
      + (f": {sum(c['not_running'] for c in bad)} not running, {sum(c['no_pitch'] for c in bad)} without "
         f"a Pitch; first {min((c['first_bad'] for c in bad), key=lambda w: float(w.split()[1]))}" if bad else ""))
sent = sum(c["sent"] for c in callers)
skipped = sum(c["skipped"] for c in callers)
note(f"GetSnapshot: {sent} sent ({sent / load_end:.0f}/s of {n_callers * 100} asked; {skipped} ticks "
     f"skipped with the previous call unanswered), slowest answer {max(c['max_latency'] for c in callers) * 1000:.1f} ms")

dropped = max([c["max_dropped"] for c in callers] + [s["max_dropped"] for s in subs])
check(dropped == 0, f"no sample dropped: SamplesDropped 0 in every snapshot and signal (max {dropped})")

check(not triggers, f"the watchdog never triggered (WATCHDOG=trigger: {len(triggers)})")
during = [t for t in pings if t0 <= t <= t0 + load_end]
thirds = [sum(1 for t in during if t0 + k * load_end / 3 <= t < t0 + (k + 1) * load_end / 3) for k in range(3)]
check(all(n > 0 for n in thirds), f"tiltd kept pinging the watchdog through the load: {len(during)} "
      f"WATCHDOG=1 during it, {thirds[0]}/{thirds[1]}/{thirds[2]} in its thirds")
gaps = [b - a for a, b in zip(during, during[1:])]
if gaps:
    note(f"watchdog pings {min(gaps):.2f}..{max(gaps):.2f} s apart (tiltd pings every "
         f"{wd_usec / 2e6:g} s, interval {wd_usec / 1e6:g} s; not asserted)")

ok_slow = slow["joined"] >= 0
check(ok_slow and all(s["after_slow"] > 0 for s in subs) and all(c["after_slow"] > 0 for c in callers),
      f"the slow client (joined at {slow['joined']:.1f} s, {slow['calls_sent']} calls it never read) "
      f"stalls nothing: after it, {min(s['after_slow'] for s in subs)}..{max(s['after_slow'] for s in subs)} "
      f"signals per subscriber, {min(c['after_slow'] for c in callers)}..{max(c['after_slow'] for c in callers)} "
      f"answers per caller")
note(f"the slow client at the end: {slow['state']} ({slow['socket_bytes']} bytes unread in its socket, "
     f"{slow['messages_read']} messages handed over when it finally reads)")

proc = {p["mark"]: p for p in load["proc"]}
for m in ("start", "third", "middle", "end"):
    p = proc[m]
    note(f"tiltd at {m:6} ({p['t']:5.1f} s): CPU {p['cpu_ns'] / 1e9:.3f} s, VmRSS {p['vmrss_kb']} kB, "
         f"VmHWM {p['vmhwm_kb']} kB, RssAnon {p['rssanon_kb']} kB")
cpu = (proc["end"]["cpu_ns"] - proc["start"]["cpu_ns"]) / 1e9
span = proc["end"]["t"] - proc["start"]["t"]
note(f"tiltd's CPU under load: {100 * cpu / span:.1f} % of one core ({cpu:.2f} s in {span:.1f} s); "
     f"dbus-daemon {100 * bus_ticks / clk_tck / span:.1f} %; load client {100 * (user + system) / real:.1f} %")
growth = proc["end"]["vmrss_kb"] - proc["third"]["vmrss_kb"]
check(growth < rss_limit, f"RSS growth from a third of the way to the end: {growth} kB (< {rss_limit} kB)")
sys.exit(0 if all(results) else 1)
PY
judge_rc=$?
cat "$work/judge.txt"
passed=$((passed + $(grep -c '^  ok' "$work/judge.txt")))
failed=$((failed + $(grep -c '^  FAIL' "$work/judge.txt")))
[ "$judge_rc" -eq 0 ] || grep -q '^  FAIL' "$work/judge.txt" || fail "the judgement of the load ran (exit $judge_rc)"
echo "load test wall time: $(($(date +%s) - started)) s"
summary

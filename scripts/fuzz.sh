#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make fuzz: build the libFuzzer harnesses of tests/fuzz with clang (AddressSanitizer
# and UndefinedBehaviorSanitizer, every report fatal, leaks included) in their own
# build directory, run each for SECONDS from its seed corpus, and print per harness
# the executions and the coverage reached (cov: edges, ft: features). Any crash,
# leak, timeout or broken invariant fails the run; the input is kept under
# BUILD_DIR/fuzz-artifacts/<name>/ — add it to tests/fuzz/regressions/<name>/ once
# the bug is fixed, so the unit tests replay it.
# usage: scripts/fuzz.sh BUILD_DIR SECONDS
set -uo pipefail

src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build-fuzz}
seconds=${2:-60}
case $seconds in '' | *[!0-9]*) echo "fuzz.sh: SECONDS must be a number" >&2; exit 2 ;; esac

if [ ! -f "$build/CMakeCache.txt" ]; then
	CC=clang CXX=clang++ cmake -S "$src" -B "$build" -DTILT_FUZZ=ON >"$build.configure.log" 2>&1 ||
		{ cat "$build.configure.log" >&2; exit 1; }
fi
cmake --build "$build" -j "${JOBS:-2}" --target fuzzers || exit 1

export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

work=$(mktemp -d /tmp/tilt-fuzz.XXXXXX)
trap 'rm -rf "$work"' EXIT
failed=0
summary=()
for seeds in "$src"/tests/fuzz/corpus/*/; do
	name=$(basename "$seeds")
	bin=$build/bin/fuzz_$name
	[ -x "$bin" ] || { echo "fuzz.sh: $bin not built" >&2; failed=1; continue; }
	art=$build/fuzz-artifacts/$name
	mkdir -p "$art" "$work/$name"
	log=$build/fuzz-$name.log
	echo "== fuzz_$name: ${seconds} s from $(find "$seeds" -type f | wc -l) seeds"
	# New inputs go to a scratch corpus; the seeds in the repository stay as they are.
	"$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
		-artifact_prefix="$art/" "$work/$name" "$seeds" >"$log" 2>&1
	rc=$?
	last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
	cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
	ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
	corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p' <<<"$last")
	if [ $rc -eq 0 ]; then
		result=ok
	else
		result="FAILED (exit $rc)"
		failed=1
		grep -E 'ERROR: |SUMMARY: |invariant broken|Test unit written' "$log" | head -n 8
		echo "   log: $log"
	fi
	echo "   $last"
	summary+=("$(printf '%-22s %12s %7s %7s %12s  %s' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result")")
done

echo "== fuzz summary (${seconds} s per harness)"
printf '%-22s %12s %7s %7s %12s  %s\n' harness executions cov ft corpus result
printf '%s\n' "${summary[@]}"
[ $failed -eq 0 ] && echo "fuzz: all harnesses clean" || echo "fuzz: FAILED"
exit $failed

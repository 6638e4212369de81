#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make test-sanitize: the unit tests (CTest) and the D-Bus integration with
# AddressSanitizer + UndefinedBehaviorSanitizer (gcc, -fno-sanitize-recover: the
# first report ends the process and fails its test; LeakSanitizer at every exit),
# built in their own directory; then one tiltd session under valgrind memcheck
# from the plain build (valgrind and ASan do not mix).
# usage: scripts/sanitize.sh ASAN_BUILD_DIR PLAIN_BUILD_DIR
set -uo pipefail

src=$(cd "$(dirname "$0")/.." && pwd)
asan=${1:-$src/build-asan}
plain=${2:-$src/build}
jobs=${JOBS:-$(nproc)}
start=$(date +%s)

if [ ! -f "$asan/CMakeCache.txt" ]; then
	cmake -S "$src" -B "$asan" -DTILT_SANITIZE=ON -DTILT_BENCH=OFF >"$asan.configure.log" 2>&1 ||
		{ cat "$asan.configure.log" >&2; exit 1; }
fi
cmake --build "$asan" -j "$jobs" || exit 1

export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

rc=0
echo "== sanitizers: unit tests ($asan)"
(cd "$asan" && ctest --output-on-failure -j "$jobs") || rc=1
echo "== sanitizers: D-Bus integration ($asan)"
bash "$src/tests/dbus/run.sh" "$asan" || rc=1
echo "== valgrind memcheck: a tiltd session ($plain)"
bash "$src/tests/valgrind/tiltd_session.sh" "$plain" || rc=1
[ $rc -eq 0 ] && echo "test-sanitize: passed" || echo "test-sanitize: FAILED"
echo "test-sanitize: wall time $(($(date +%s) - start)) s"
exit $rc

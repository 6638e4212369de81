#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The reliability tests (make test-reliability): every tests/reliability/*_test.sh,
# each given the build directory, one after the other; then a summary line per
# test with its result and wall time. A test that cannot run here (not root,
# say) exits 77 and counts as skipped, having said why.
# usage: tests/reliability/run.sh BUILD_DIR
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: tests/reliability/run.sh BUILD_DIR}

results=()
failed=0
start=$SECONDS
shopt -s nullglob
tests=("$here"/*_test.sh)
[ ${#tests[@]} -gt 0 ] || { echo "run.sh: no *_test.sh in $here" >&2; exit 2; }
for t in "${tests[@]}"; do
	name=$(basename "$t" .sh)
	echo "=== $name"
	t0=$SECONDS
	bash "$t" "$build"
	rc=$?
	case $rc in
	0) verdict=PASS ;;
	77) verdict=SKIP ;;
	*) verdict="FAIL (exit $rc)"; failed=$((failed + 1)) ;;
	esac
	results+=("$(printf '  %-22s %-14s %5d s' "$name" "$verdict" $((SECONDS - t0)))")
done
echo "=== reliability summary"
printf '%s\n' "${results[@]}"
echo "  ${#tests[@]} tests, $failed failed, wall time $((SECONDS - start)) s"
[ "$failed" -eq 0 ]

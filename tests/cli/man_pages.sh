#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The man pages render without a warning, and tiltctl(1) names every command
# tiltctl has.   man_pages.sh MAN_DIR TILTCTL PAGE...
set -uo pipefail
dir=$1 tiltctl=$2
shift 2
fail=0
for page in "$@"; do
	f=$dir/$page
	if [ ! -s "$f" ]; then
		echo "not ok - $page: not generated"; fail=1; continue
	fi
	warn=$(MANWIDTH=80 LC_ALL=C.UTF-8 man --warnings=all -l "$f" 2>&1 >/dev/null)
	text=$(MANWIDTH=80 LC_ALL=C.UTF-8 man -l "$f" 2>/dev/null)
	if [ -n "$warn" ]; then
		echo "not ok - $page renders without warnings: $warn"; fail=1
	elif ! grep -q '^NAME' <<<"$text" || ! grep -q '^SEE ALSO' <<<"$text"; then
		echo "not ok - $page has NAME and SEE ALSO"; fail=1
	else
		echo "ok - $page renders without warnings ($(wc -l <<<"$text") lines)"
	fi
done
# Every command in tiltctl's help is documented (bold in the page: *name*).
src=$(dirname "$0")/../../docs/man/tiltctl.1.scd
cmds=$("$tiltctl" --help | awk '$0 == "Subcommands:" { on = 1; next } on && /^  [a-z]/ { print $1 }')
for c in $cmds; do
	if grep -qE "^\*$c[* ]" "$src"; then
		echo "ok - tiltctl(1) documents '$c'"
	else
		echo "not ok - tiltctl(1) documents '$c'"; fail=1
	fi
done
exit $fail

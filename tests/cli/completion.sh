#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tiltctl's bash completion, in a scripted bash: a command, a nested command,
# an option, an option's value.   completion.sh COMPLETION_SCRIPT TILTCTL
set -uo pipefail
script=$1
PATH=$(dirname "$2"):$PATH
# shellcheck source=/dev/null
. "$script"
fail=0
expect() { # expect WANTED WORD...: completing the last WORD offers WANTED
	local want=$1
	shift
	COMP_WORDS=("$@")
	COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
	COMPREPLY=()
	_tiltctl
	if printf '%s\n' "${COMPREPLY[@]}" | grep -qxF -- "$want"; then
		echo "ok - '$*' offers $want"
	else
		echo "not ok - '$*' offers $want: got '${COMPREPLY[*]}'"; fail=1
	fi
}
expect replay tiltctl rep
expect status tiltctl --json st
expect six-position tiltctl cal si
expect --average tiltctl replay --av
expect --bus-address tiltctl cal flip --bus-a
expect flip tiltctl calibrate --method f
expect session tiltctl watch --bus se
complete -p tiltctl >/dev/null || { echo "not ok - complete -F registered"; fail=1; }
exit $fail

# SPDX-License-Identifier: MIT
# bash completion for tiltctl. The commands and options come from tiltctl's
# own --help, so this file never falls behind the program.

# _tiltctl_help_words SECTION ARGS...: the words of "SECTION:" in tiltctl's help
_tiltctl_help_words()
{
	local section=$1
	shift
	"${COMP_WORDS[0]}" "$@" --help 2>/dev/null | awk -v s="$section:" '
		$0 == s { on = 1; next }
		/^[A-Z][a-z]*:$/ { on = 0 }
		on && /^  [^ ]/ {
			n = split($1, w, ",")
			for (i = 1; i <= n; i++) {
				sub(/=.*/, "", w[i]); print w[i]
			}
		}'
}

_tiltctl()
{
	local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD - 1]}
	local -a path=()
	local i w subs

	# The command path so far: words that are subcommands of what precedes them.
	for ((i = 1; i < COMP_CWORD; i++)); do
		w=${COMP_WORDS[i]}
		[[ $w == -* ]] && continue
		subs=$(_tiltctl_help_words Subcommands "${path[@]}")
		grep -qxF -- "$w" <<<"$subs" && path+=("$w")
	done

	case $prev in
	--position)
		mapfile -t COMPREPLY < <(compgen -W 'level +x -x +y -y +z -z angle: roll:' -- "$cur")
		return ;;
	--method)
		mapfile -t COMPREPLY < <(compgen -W 'auto zero flip six-position' -- "$cur")
		return ;;
	--model)
		mapfile -t COMPREPLY < <(compgen -W 'adxc1500 adxc1501' -- "$cur")
		return ;;
	--mode)
		mapfile -t COMPREPLY < <(compgen -W 'running block' -- "$cur")
		return ;;
	--bus)
		mapfile -t COMPREPLY < <(compgen -W 'system session' -- "$cur")
		return ;;
	-o | --output | -c | --calibration | --calibration-set | --chart-js)
		mapfile -t COMPREPLY < <(compgen -f -- "$cur")
		return ;;
	esac

	if [[ $cur == -* ]]; then
		mapfile -t COMPREPLY < <(compgen -W "$(_tiltctl_help_words Options "${path[@]}")" -- "$cur")
		return
	fi
	subs=$(_tiltctl_help_words Subcommands "${path[@]}")
	if [ -n "$subs" ]; then
		mapfile -t COMPREPLY < <(compgen -W "$subs" -- "$cur")
	else
		mapfile -t COMPREPLY < <(compgen -f -- "$cur")
	fi
}
complete -F _tiltctl tiltctl

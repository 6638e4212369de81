#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The Debian suites this machine's apt already uses, for the throwaway root:
# the deb822 stanzas (/etc/apt/sources.list.d/*.sources) and one-line entries
# (/etc/apt/sources.list, sources.list.d/*.list) of type deb whose suite is
# SUITE or SUITE-something, written in one-line format to stdout. No mirror is
# named here: whatever this machine uses is used.
#
#   tests/packaging/apt-sources.sh [SUITE]    SUITE: bookworm
set -euo pipefail
suite=${1:-bookworm}
dir=${TILT_APT_ETC:-/etc/apt}

for f in "$dir"/sources.list.d/*.sources; do
	[ -f "$f" ] || continue
	# One stanza per paragraph; continuation lines and comments dropped.
	awk -v suite="$suite" '
		function flush() {
			if (types ~ /(^| )deb( |$)/ && uris != "" && suites != "") {
				n = split(suites, s, " "); m = split(uris, u, " ")
				opt = (signed != "") ? " [signed-by=" signed "]" : ""
				for (i = 1; i <= n; i++) if (s[i] == suite || index(s[i], suite "-") == 1)
					for (j = 1; j <= m; j++) print "deb" opt " " u[j] " " s[i] " " comps
			}
			types = uris = suites = comps = signed = ""; enabled = 1
		}
		/^[ \t]*#/ { next }
		/^[ \t]*$/ { flush(); next }
		/^[^ \t]/ {
			key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^[ \t]+/, "")
			if (key == "types") types = $0
			else if (key == "uris") uris = $0
			else if (key == "suites") suites = $0
			else if (key == "components") comps = $0
			else if (key == "signed-by") signed = $0
			else if (key == "enabled" && tolower($0) == "no") types = ""
		}
		END { flush() }' "$f"
done
for f in "$dir"/sources.list "$dir"/sources.list.d/*.list; do
	[ -f "$f" ] || continue
	awk -v suite="$suite" '
		$1 == "deb" {
			i = 2; if ($i ~ /^\[/) { while ($i !~ /\]$/) i++; i++ }
			if ($(i + 1) == suite || index($(i + 1), suite "-") == 1) print
		}' "$f"
done

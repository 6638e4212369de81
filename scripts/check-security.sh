#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Fails when a unit's sandbox weakens (tiltd.service, tilt-mqtt.service): systemd-analyze's overall exposure
# (0 = fully locked down, 10 = nothing) must stay at or below the limit.
# For scale: iio-sensor-proxy 7.7, systemd-timesyncd 2.3, systemd-hostnamed 1.5.
# usage: scripts/check-security.sh [UNIT_FILE] [LIMIT]
set -euo pipefail
cd "$(dirname "$0")/.."
unit=${1:-systemd/tiltd.service}
limit=${2:-1.5}

if ! command -v systemd-analyze >/dev/null; then
	echo "check-security: systemd-analyze not found (install systemd: make deps)" >&2
	exit 1
fi
# --offline=yes reads the unit file itself, no running systemd needed. Its
# ExecStart binary need not exist. The output is also kept for the failure case.
out=$(systemd-analyze security --offline=yes --no-pager "$unit" 2>&1) || true
line=$(grep -E 'Overall exposure level for' <<<"$out" | tail -n1)
score=$(sed -E 's/.*: ([0-9]+(\.[0-9]+)?) .*/\1/' <<<"$line")
if ! [[ $score =~ ^[0-9]+(\.[0-9]+)?$ ]]; then
	echo "check-security: could not read an exposure level for $unit:" >&2
	echo "$out" >&2
	exit 1
fi
if awk -v s="$score" -v l="$limit" 'BEGIN { exit !(s > l) }'; then
	echo "check-security: $unit exposure $score > $limit; what is exposed:" >&2
	grep -E '✗' <<<"$out" >&2 || true
	exit 1
fi
echo "check-security: $unit exposure $score (limit $limit)"

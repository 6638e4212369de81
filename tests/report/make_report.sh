#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A report from a known calibration of the simulated part, as a user makes one:
# the calibration captures (three temperatures, angles for the linearity fit),
# tiltctl calibrate, four captures of known angles to replay, tiltctl report.
#   make_report.sh TILTCTL DIR [REPORT OPTIONS...]
# Leaves DIR/set/*.csv, DIR/cal.json, DIR/known_*.csv and DIR/report.html.
set -euo pipefail

TILTCTL=$1
DIR=$2
shift 2
mkdir -p "$DIR"
"$TILTCTL" simulate --model adxc1501 --seed 7 --samples 300 --calibration-set "$DIR/set" >/dev/null
"$TILTCTL" calibrate "$DIR"/set/*.csv -o "$DIR/cal.json" >/dev/null
k=0
for case in "3 -2 25" "-5 4 60" "8 1 -10" "2 -7 40"; do
	read -r pitch roll temp <<<"$case"
	k=$((k + 1))
	"$TILTCTL" simulate --model adxc1501 --seed 7 --pitch "$pitch" --roll "$roll" \
		--temperature "$temp" --samples 3000 -o "$DIR/known_$k.csv"
done
# From inside DIR: the page names the files as a user who made them there sees them.
TILTCTL=$(realpath "$TILTCTL")
cd "$DIR"
"$TILTCTL" report cal.json set/*.csv known_*.csv -o report.html "$@"

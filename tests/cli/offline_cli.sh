#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tiltctl's offline subcommands, end to end on real files: one test case per run.
#   offline_cli.sh TILTCTL CASE
# Exit status 0 when every check of the case passed.
set -uo pipefail

TILTCTL=$1
CASE=$2
work=$(mktemp -d /tmp/tilt-cli.XXXXXX)
trap 'rm -rf "$work"' EXIT
failures=0

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok: $*"; }

# expect_rc WANT DESCRIPTION [PATTERN] -- COMMAND...: exit status WANT, and with a
# pattern, stdout+stderr matching it (grep -E).
expect_rc() {
	local want=$1 what=$2 pattern=
	shift 2
	if [ "$1" != "--" ]; then pattern=$1; shift; fi
	shift
	local out rc
	out=$("$@" 2>&1)
	rc=$?
	if [ "$rc" -ne "$want" ]; then
		fail "$what: exit $rc, expected $want"; sed 's/^/    /' <<<"$out" | head -n 10
	elif [ -n "$pattern" ] && ! grep -qE -- "$pattern" <<<"$out"; then
		fail "$what: output does not match /$pattern/"; sed 's/^/    /' <<<"$out" | head -n 10
	else
		ok "$what"
	fi
}

# py EXPRESSION_FILE_CHECK: a Python assertion over the JSON document on stdin.
json_check() {
	local what=$1 code=$2
	if python3 -c "import json, sys; d = json.load(sys.stdin); assert $code, d" 2>"$work/py.err"; then
		ok "$what"
	else
		fail "$what"; sed 's/^/    /' "$work/py.err" | tail -n 3
	fi
}

tc() { "$TILTCTL" "$@"; }

calibration_set() { # DIR MODEL SEED
	tc simulate --model "$2" --seed "$3" --samples 300 --calibration-set "$1" >/dev/null
}

case_budget() {
	expect_rc 0 "Table 1 before" '129\.0 mg' -- tc budget
	expect_rc 0 "Table 1 after" '22\.4 mg' -- tc budget
	expect_rc 0 "worst-case degrees" '7\.41 deg.*1\.28 deg' -- tc budget
	tc --json budget | json_check "JSON totals are the article's" \
		'abs(d["columns"][0]["total_mg"] - 129) < 1e-9 and abs(d["columns"][1]["total_mg"] - 22.4) < 1e-9 and abs(d["columns"][1]["worst_case_deg"] - 1.28) < 0.005'
	tc --json budget --averaging 10000 | json_check "more averaging lowers the total" \
		'len(d["columns"]) == 3 and abs(d["columns"][2]["noise_mg"] - 0.24) < 1e-9 and d["columns"][2]["total_mg"] < 22.4'
	tc --json budget --sensitivity-mg 30 --offset-mg 15 --nonlinearity-mg 10 \
		--offset-variation-mg 50 --noise-rms-mg 4 --averaging 1 --k 6 |
		json_check "custom = Table 1 before" 'abs(d["columns"][2]["total_mg"] - 129) < 1e-9'
	# P(|z| > k) = 1e-6 gives k = 4.8916...
	tc --json budget --runs 1000000 --exceedances 1 |
		json_check "k from the mission profile" 'abs(d["columns"][2]["k_sigma"] - 4.8916) < 1e-3'
}

case_budget_errors() {
	expect_rc 2 "--k 0 refused" 'k' -- tc budget --k 0
	expect_rc 2 "negative mg refused" 'sensitivity' -- tc budget --sensitivity-mg -1
	expect_rc 2 "--averaging 0 refused" 'averaging' -- tc budget --averaging 0
	expect_rc 2 "--runs needs --exceedances" -- tc budget --runs 100
	expect_rc 2 "exceedances above runs refused" 'exceedances' -- tc budget --runs 10 --exceedances 20
	expect_rc 2 "--k and --runs exclude each other" -- tc budget --k 3 --runs 10 --exceedances 1
	expect_rc 2 "not a number" -- tc budget --noise-rms-mg abc
}

case_simulate() {
	tc simulate --position -x --temperature 85 --samples 250 --seed 3 -o "$work/a.csv"
	expect_rc 0 "position in the metadata" '^# position=-x$' -- cat "$work/a.csv"
	expect_rc 0 "temperature in the metadata" '^# temperature_c=85$' -- cat "$work/a.csv"
	local rows
	rows=$(grep -vc -e '^#' -e '^time_s' "$work/a.csv")
	[ "$rows" -eq 250 ] && ok "250 rows" || fail "$rows rows, expected 250"
	awk -F, '!/^#/ && $1 != "time_s" { s += $2; n++ } END { m = s / n; exit !(m < -0.9 && m > -1.1) }' \
		"$work/a.csv" && ok "x reads about -1 g" || fail "x does not read -1 g"
	tc simulate --position -x --temperature 85 --samples 250 --seed 3 -o "$work/b.csv"
	cmp -s "$work/a.csv" "$work/b.csv" && ok "deterministic from the seed" || fail "same seed, different file"
	tc simulate --position -x --temperature 85 --samples 250 --seed 4 -o "$work/c.csv"
	cmp -s "$work/a.csv" "$work/c.csv" && fail "another seed, same file" || ok "another seed, another part"
	tc simulate --model adxc1500 --pitch 12 --roll -4 --samples 10 -o "$work/d.csv"
	expect_rc 0 "2-axis part leaves accel_z empty" '^0\.000000000,[^,]+,[^,]+,,' -- cat "$work/d.csv"
	expect_rc 0 "pitch and roll in the metadata" '^# roll_deg=-4$' -- cat "$work/d.csv"
	calibration_set "$work/set3" adxc1501 1
	[ "$(ls "$work/set3" | wc -l)" -eq 30 ] && ok "3-axis set: 6 positions x 3 temperatures + 6 angles + 6 rolls" ||
		fail "3-axis set has $(ls "$work/set3" | wc -l) files"
	expect_rc 0 "roll capture labelled" '^# position=roll:-20$' -- cat "$work/set3/t25_roll-20.csv"
	expect_rc 0 "roll capture's pose" '^# roll_deg=-20$' -- cat "$work/set3/t25_roll-20.csv"
	calibration_set "$work/set2" adxc1500 1
	[ "$(ls "$work/set2" | wc -l)" -eq 27 ] && ok "2-axis set: 5 positions x 3 temperatures + 6 angles + 6 rolls" ||
		fail "2-axis set has $(ls "$work/set2" | wc -l) files"
	tc simulate --calibration-set "$work/set4" --samples 50 --temperatures 25 --angles 15 --roll-angles '' >/dev/null
	[ "$(ls "$work/set4" | wc -l)" -eq 7 ] && ok "--roll-angles '' writes no roll capture" ||
		fail "set4 has $(ls "$work/set4" | wc -l) files"
	tc simulate --pitch 0 --roll 12.5 --samples 10 -o "$work/r.csv"
	expect_rc 0 "a pure roll is a known position" '^# position=roll:12.5$' -- cat "$work/r.csv"
}

case_simulate_errors() {
	expect_rc 2 "bad position" "unknown position 'sideways'" -- tc simulate --position sideways -o "$work/x.csv"
	expect_rc 2 "wrong model" "unknown model 'adxl345'" -- tc simulate --model adxl345 -o "$work/x.csv"
	expect_rc 2 "temperature out of range" 'temperature' -- tc simulate --temperature 200 -o "$work/x.csv"
	expect_rc 2 "no output" '-o FILE' -- tc simulate --position +x
	expect_rc 2 "position and pitch" 'either' -- tc simulate --position +x --pitch 3 -o "$work/x.csv"
	expect_rc 2 "zero samples" 'samples' -- tc simulate --samples 0 -o "$work/x.csv"
	expect_rc 1 "unwritable output" 'cannot|create|open' -- tc simulate -o "$work/no/such/dir/x.csv"
	[ ! -e "$work/x.csv" ] && ok "nothing written on errors" || fail "a file was written"

	# "--angles=" must not take the next option for its value.
	expect_rc 2 "--angles= does not swallow --seed" 'got the option .--seed.' -- \
		tc simulate --calibration-set "$work/e" --angles= --seed 3
	expect_rc 2 "-o '' refused" 'needs a value' -- tc simulate --position +x -o ''
	expect_rc 2 "--samples -1 refused" 'samples' -- tc simulate --samples -1 -o "$work/x.csv"
	[ ! -e "$work/e" ] && [ ! -e "$work/x.csv" ] && ok "nothing written on option errors" ||
		fail "an option error wrote files"
}

case_calibrate() {
	calibration_set "$work/set" adxc1501 5
	tc --json calibrate "$work"/set/*.csv -o "$work/cal.json" >"$work/out.json"
	json_check "auto: six-position with temperature and linearity" \
		'd["steps"] == "temp-offset+temp-gain+six-position+linearity" and len(d["temperature_points_c"]) == 3 and d["model"] == "adxc1501"' <"$work/out.json"
	json_check "small residual" 'd["residual_rms_mg"] < 2.0' <"$work/out.json"
	# Residuals per axis and position: every axis at -1, 0 and +1 g at least,
	# ascending, each under the 10 mg nonlinearity limit on this part.
	json_check "residual points per axis and position" \
		'all({-1.0, 0.0, 1.0} <= {p["expected_g"] for p in d["axes"][a]["residuals"]} and [p["expected_g"] for p in d["axes"][a]["residuals"]] == sorted(p["expected_g"] for p in d["axes"][a]["residuals"]) and all(0 <= p["rms_mg"] < 10 for p in d["axes"][a]["residuals"]) for a in "xyz")' <"$work/out.json"
	expect_rc 0 "the file is a valid calibration" '"format": "tilt-calibration"' -- cat "$work/cal.json"
	expect_rc 0 "with residual points it is format version 2" '"version": 2' -- cat "$work/cal.json"
	tc --json calibrate --method flip "$work"/set/t25_[+-][xyz].csv -o "$work/flip.json" |
		json_check "flip at one temperature" 'd["steps"] == "flip" and len(d["temperature_points_c"]) == 1'
	expect_rc 0 "text summary" 'residual .* mg rms; most at [xyz] = [-+][0-9.]* g: [0-9.]* mg' -- tc calibrate "$work"/set/t25_*.csv -o "$work/c2.json"

	# The calibration makes a measurement at a known angle right.
	tc simulate --seed 5 --pitch 10 --roll 0 --temperature 60 --samples 1000 -o "$work/m.csv"
	tc --json replay "$work/m.csv" -c "$work/cal.json" --average 1000 |
		json_check "calibrated pitch error below 0.2 deg" 'abs(d["pitch_error_deg"]) < 0.2 and abs(d["roll_error_deg"]) < 0.2'

	calibration_set "$work/set2" adxc1500 5
	tc --json calibrate "$work"/set2/*.csv -o "$work/cal2.json" |
		json_check "2-axis: auto is flip" 'd["steps"].startswith("flip+temp-offset")'
	expect_rc 1 "2-axis: no six-position" 'six-position' -- tc calibrate --method six-position "$work"/set2/*.csv -o "$work/x.json"

	# --position overrides the metadata: a +x capture claimed as +x with the right label.
	expect_rc 0 "--position per file" -- tc calibrate "$work/set/t25_+z.csv" --position level -o "$work/z.json"
}

case_calibrate_errors() {
	calibration_set "$work/set" adxc1501 2
	calibration_set "$work/set2" adxc1500 2
	expect_rc 2 "missing file" 'nope\.csv' -- tc calibrate "$work/nope.csv" -o "$work/x.json"
	expect_rc 2 "no -o" -- tc calibrate "$work/set/t25_+x.csv"
	expect_rc 2 "bad --position" "unknown position 'up'" -- tc calibrate "$work/set/t25_+x.csv" --position up -o "$work/x.json"
	expect_rc 2 "--position count" 'once per file' -- tc calibrate "$work/set/t25_+x.csv" "$work/set/t25_-x.csv" --position +x -o "$work/x.json"
	expect_rc 2 "bad --method" 'method' -- tc calibrate "$work/set/t25_+x.csv" --method best -o "$work/x.json"
	expect_rc 1 "mislabelled capture" 'not held in that position' -- tc calibrate "$work/set/t25_+x.csv" --position +y -o "$work/x.json"
	expect_rc 1 "missing flip partner" 'needs captures at' -- tc calibrate --method flip "$work/set/t25_+x.csv" "$work/set/t25_-x.csv" -o "$work/x.json"
	expect_rc 1 "captures of two models" 'same part' -- tc calibrate "$work/set/t25_+x.csv" "$work/set2/t25_-x.csv" -o "$work/x.json"
	expect_rc 1 "wrong --model" "model 'adxc1501'" -- tc calibrate --model adxc1500 "$work/set/t25_+z.csv" -o "$work/x.json"
	expect_rc 2 "unknown --model" 'unknown model' -- tc calibrate --model bogus "$work/set/t25_+z.csv" -o "$work/x.json"
	tc simulate --pitch 3 --roll 2 --samples 100 -o "$work/nopos.csv"
	expect_rc 1 "file without a position" 'give --position' -- tc calibrate "$work/nopos.csv" -o "$work/x.json"
	printf '# position=+x\ntime_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n0.0,1.0,0.0,abc,0,25\n' >"$work/bad.csv"
	expect_rc 1 "corrupt capture" 'bad\.csv:3' -- tc calibrate "$work/bad.csv" -o "$work/x.json"
	expect_rc 1 "too many --samples" 'holds 300 rows' -- tc calibrate --samples 5000 "$work/set/t25_+z.csv" -o "$work/x.json"
	[ ! -e "$work/x.json" ] && ok "no calibration written on errors" || fail "a calibration was written"

	# A failed calibration leaves the previous file as it was.
	tc calibrate "$work/set/t25_+z.csv" -o "$work/keep.json" >/dev/null
	cp "$work/keep.json" "$work/keep.orig"
	tc calibrate "$work/set/t25_+x.csv" --position +y -o "$work/keep.json" >/dev/null 2>&1
	cmp -s "$work/keep.json" "$work/keep.orig" && ok "previous calibration intact" || fail "previous calibration changed"

	# -o naming a FIFO or a symlink to a device is refused, and the node is left
	# as it was (as root, -o /dev/null used to replace /dev/null with a file).
	mkfifo "$work/fifo"
	expect_rc 1 "-o FIFO refused" 'fifo: it is a FIFO, not a regular file' -- tc calibrate "$work/set/t25_+z.csv" -o "$work/fifo"
	[ -p "$work/fifo" ] && ok "the FIFO is still a FIFO" || fail "the FIFO was replaced"
	ln -s /dev/null "$work/null"
	expect_rc 1 "-o symlink to a device refused" 'null: it is a symbolic link to a character device' -- tc calibrate "$work/set/t25_+z.csv" -o "$work/null"
	[ "$(readlink "$work/null")" = /dev/null ] && ok "the symlink still names the device" || fail "the symlink was replaced"
	mkdir "$work/dir.json"
	expect_rc 1 "-o directory refused" 'it is a directory' -- tc calibrate "$work/set/t25_+z.csv" -o "$work/dir.json"
	[ -z "$(find "$work" -maxdepth 1 -name '.*.tmp-*')" ] && ok "no temp file left behind" || fail "a temp file was left behind"

	# A part 5° nose up is no level: refused naming the axis and how far off.
	tc simulate --ideal --pitch 5 --samples 300 -o "$work/p5.csv"
	expect_rc 1 "5° off level refused as level" "axis x .* 87\.2 mg off" -- \
		tc calibrate "$work/p5.csv" --position level -o "$work/x.json"
	tc simulate --ideal --pitch 1 --samples 300 -o "$work/p1.csv"
	expect_rc 0 "1° off level accepted" -- tc calibrate "$work/p1.csv" --position level -o "$work/p1.json"
	expect_rc 2 "--samples -1 refused" 'samples' -- tc calibrate --samples -1 "$work/set/t25_+z.csv" -o "$work/x.json"
	expect_rc 2 "--output= does not swallow --method" 'got the option|File does not exist: zero' -- \
		tc calibrate "$work/set/t25_+z.csv" --output= --method zero
	expect_rc 2 "-o=FILE refused" "short option" -- tc calibrate "$work/set/t25_+z.csv" -o="$work/x.json"
	# Without temp_c there is no temperature point, and no 25 °C pretending one.
	awk -F, 'BEGIN { OFS = "," } /^#/ || $1 == "time_s" { print; next } { $6 = ""; print }' \
		"$work/set/t25_+z.csv" >"$work/notemp.csv"
	tc --json calibrate "$work/notemp.csv" -o "$work/nt.json" |
		json_check "no temp_c: no temperature point" 'd["temperature_points_c"] == [] and d["steps"] == "zero"'
	expect_rc 1 "temp_c in one capture, not in another" 'no temperature' -- \
		tc calibrate "$work/set/t25_+x.csv" "$work/notemp.csv" -o "$work/x.json"
	[ ! -e "$work/x.json" ] && ok "no calibration written on these errors" || fail "a calibration was written"
}

case_replay() {
	calibration_set "$work/set" adxc1501 9
	tc calibrate "$work"/set/*.csv -o "$work/cal.json" >/dev/null
	tc simulate --seed 9 --pitch -7 --roll 4 --temperature 30 --samples 1000 -o "$work/m.csv"
	tc replay "$work/m.csv" -c "$work/cal.json" -o "$work/r.csv"
	expect_rc 0 "CSV header" '^time_s,pitch_deg,roll_deg,accuracy_deg,temp_c,stationary$' -- head -n 1 "$work/r.csv"
	local rows
	rows=$(tail -n +2 "$work/r.csv" | wc -l)
	# Running mean of 100: the first complete at sample 100, then one row per 100.
	[ "$rows" -eq 10 ] && ok "one row per 100 samples" || fail "$rows rows, expected 10"
	awk -F, 'NR > 1 { if ($2 < -7.3 || $2 > -6.7 || $3 < 3.7 || $3 > 4.3 || $6 != 1 || $4 <= 0) bad = 1 } END { exit bad }' \
		"$work/r.csv" && ok "rows near -7/4 deg, stationary, with an accuracy" || fail "rows off"
	expect_rc 0 "every sample with --every 1" -- test "$(tc replay "$work/m.csv" --every 1 | tail -n +2 | wc -l)" -eq 901
	expect_rc 0 "block mode" -- test "$(tc replay "$work/m.csv" --mode block --average 250 | tail -n +2 | wc -l)" -eq 4
	tc --json replay "$work/m.csv" --average 1000 >"$work/u.json"
	tc --json replay "$work/m.csv" -c "$work/cal.json" --average 1000 >"$work/c.json"
	json_check "uncalibrated summary" 'd["calibration"] == "uncalibrated" and d["averaged"] == 1000' <"$work/u.json"
	json_check "calibrated summary" 'd["calibration"].endswith("linearity") and abs(d["pitch_error_deg"]) < 0.2' <"$work/c.json"
	expect_rc 0 "text summary" 'error' -- tc replay "$work/m.csv" -c "$work/cal.json" --summary
	# Captures with only the documented header (no '# model=' / '# serial=' lines):
	# their calibration is an unidentified part's and replays such captures.
	mkdir -p "$work/bare"
	local f files=() positions=()
	for f in "$work"/set/t25_[+-][xyz].csv; do
		grep -v '^#' "$f" >"$work/bare/${f##*/}"
		files+=("$work/bare/${f##*/}")
		positions+=("--position=$(basename "$f" .csv | sed 's/^t25_//')")
	done
	grep -v '^#' "$work/m.csv" >"$work/bare_m.csv"
	expect_rc 0 "headerless captures calibrate" -- tc calibrate "${files[@]}" "${positions[@]}" -o "$work/bare_cal.json"
	expect_rc 0 "…and replay a headerless capture, warning that the part cannot be verified" \
		'warning: .*cannot verify the part' -- tc replay "$work/bare_m.csv" -c "$work/bare_cal.json" --summary
	expect_rc 1 "an identified calibration on a headerless capture is refused" \
		"wrong part: calibration is for serial 'sim-0000000000000009', this part has no serial" -- \
		tc replay "$work/bare_m.csv" -c "$work/cal.json"
	expect_rc 1 "a headerless calibration on an identified capture is refused" \
		"wrong part: calibration was made on an unidentified part \(no serial\), this part is 'sim-0000000000000009'" -- \
		tc replay "$work/m.csv" -c "$work/bare_cal.json"
	expect_rc 0 "mount matrix turns pitch into roll" -- python3 -c '
import subprocess, json, sys
d = json.loads(subprocess.check_output([sys.argv[1], "--json", "replay", sys.argv[2], "--mount", "0,-1,0; 1,0,0; 0,0,1", "--average", "1000"]))
assert abs(d["roll_deg"] - -7) < 0.8 and abs(d["pitch_deg"] + 4) < 0.8, d' "$TILTCTL" "$work/m.csv"
}

case_replay_errors() {
	calibration_set "$work/set" adxc1501 9
	tc calibrate "$work"/set/*.csv -o "$work/cal.json" >/dev/null
	tc simulate --seed 9 --pitch 3 --samples 200 -o "$work/m.csv"
	expect_rc 2 "missing capture" 'nope' -- tc replay "$work/nope.csv"
	expect_rc 1 "missing calibration" 'nope\.json' -- tc replay "$work/m.csv" -c "$work/nope.json"
	sed 's/"version": 2/"version": 3/' "$work/cal.json" >"$work/v3.json"
	expect_rc 1 "other version" 'version' -- tc replay "$work/m.csv" -c "$work/v3.json"
	sed '0,/"c": /s/"c": \(-\?\)[0-9]/"c": \19/' "$work/cal.json" >"$work/crc.json"
	cmp -s "$work/cal.json" "$work/crc.json" && fail "corruption did not change the file"
	expect_rc 1 "corrupt calibration" 'checksum' -- tc replay "$work/m.csv" -c "$work/crc.json"
	head -c 200 "$work/cal.json" >"$work/trunc.json"
	expect_rc 1 "truncated calibration" 'truncated' -- tc replay "$work/m.csv" -c "$work/trunc.json"
	: >"$work/empty.json"
	expect_rc 1 "empty calibration" 'empty' -- tc replay "$work/m.csv" -c "$work/empty.json"
	tc simulate --model adxc1500 --seed 9 --pitch 3 --samples 200 -o "$work/m2.csv"
	expect_rc 1 "calibration of another model" 'wrong part' -- tc replay "$work/m2.csv" -c "$work/cal.json"
	tc simulate --seed 10 --pitch 3 --samples 200 -o "$work/m10.csv"
	expect_rc 1 "calibration of another part" 'wrong part' -- tc replay "$work/m10.csv" -c "$work/cal.json"
	expect_rc 2 "bad --mode" 'mode' -- tc replay "$work/m.csv" --mode fast
	expect_rc 2 "--average 0" 'average' -- tc replay "$work/m.csv" --average 0
	expect_rc 2 "bad mount matrix" 'mount' -- tc replay "$work/m.csv" --mount "1,0,0; 0,1,0; 0,0,-1"
	printf 'time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n0.0,0,0,1,0,25\n0.0,0,0,1,0,25\n' >"$work/dup.csv"
	expect_rc 1 "time not rising" 'dup\.csv:3' -- tc replay "$work/dup.csv"
	expect_rc 1 "unwritable output" -- tc replay "$work/m.csv" -o "$work/no/dir/r.csv"

	# A failing replay leaves -o FILE as it was, not overwritten with partial rows.
	echo "the previous readings" >"$work/keep.csv"
	expect_rc 1 "failing replay with -o" 'dup\.csv:3' -- tc replay "$work/dup.csv" -o "$work/keep.csv" --every 1 --average 1
	[ "$(cat "$work/keep.csv")" = "the previous readings" ] && ok "-o FILE intact after a failed replay" ||
		fail "-o FILE changed by a failed replay"
	mkfifo "$work/rows.fifo"
	expect_rc 1 "-o FIFO refused" 'it is a FIFO, not a regular file' -- tc replay "$work/m.csv" -o "$work/rows.fifo"
	[ -p "$work/rows.fifo" ] && ok "the FIFO is still a FIFO" || fail "the FIFO was replaced"
	[ -z "$(find "$work" -maxdepth 1 -name '.*.tmp-*')" ] && ok "no temp file left behind" || fail "a temp file was left behind"

	# Allocation bounded: a usage error (exit 2), never bad_alloc.
	expect_rc 2 "--average 4294967295 refused" 'average.*100000' -- tc replay "$work/m.csv" --average 4294967295
	expect_rc 2 "--average 100000000 refused" 'average' -- tc replay "$work/m.csv" --average 100000000
	expect_rc 2 "-c '' refused" 'calibration needs a value' -- tc replay "$work/m.csv" -c ''
	expect_rc 2 "-c then an option refused" 'got the option' -- tc replay "$work/m.csv" -c --summary
	# Error messages quote a field short and escaped.
	{
		printf 'time_s,accel_x_g,accel_y_g,accel_z_g,anglvel_z_dps,temp_c\n0,0,'
		head -c 1048576 /dev/zero | tr '\0' 'x'
		printf '\033[2J,1,0,25\n'
	} >"$work/long.csv"
	local out
	out=$(tc replay "$work/long.csv" 2>&1)
	[ "$?" -eq 1 ] && [ "${#out}" -lt 400 ] && grep -q '(1048580 bytes)' <<<"$out" &&
		! grep -q $'\033' <<<"$out" && ok "1 MB field: short, escaped message" ||
		fail "1 MB field: ${#out} bytes of message"
	# One huge row in 10 000 poisons nothing: rejected and counted.
	tc simulate --seed 9 --pitch 3 --roll -2 --samples 10000 -o "$work/m10k.csv"
	for big in 1e308 1e200; do
		awk -F, -v big="$big" 'BEGIN { OFS = "," } /^#/ || $1 == "time_s" { print; next }
			{ if (++n == 5000) $2 = big; print }' "$work/m10k.csv" >"$work/big.csv"
		tc --json replay "$work/big.csv" --summary -o "$work/big_rows.csv" |
			json_check "$big row: rejected, reading right and stationary" \
				'd["rejected"] == 1 and abs(d["pitch_error_deg"]) < 0.3 and abs(d["roll_error_deg"]) < 0.3 and d["stationary"]'
		awk -F, 'NR > 1 { if ($2 !~ /^-?[0-9.]+$/ || $4 !~ /^[0-9.]+$/ || $2 + 0 < 2.5 || $2 + 0 > 3.5 || $6 != 1) bad = 1 } END { exit bad }' \
			"$work/big_rows.csv" && ok "$big row: every row finite, near 3°, stationary" ||
			fail "$big row: a row is NaN, off or moving"
	done
	# A capture without temperatures and a temperature-compensated calibration.
	awk -F, 'BEGIN { OFS = "," } /^#/ || $1 == "time_s" { print; next } { $6 = ""; print }' \
		"$work/m.csv" >"$work/notemp.csv"
	expect_rc 1 "no temp_c with temperature compensation refused" 'no temperatures' -- \
		tc replay "$work/notemp.csv" -c "$work/cal.json"
	tc --json replay "$work/notemp.csv" --summary | json_check "no temp_c: temperature null" 'd["temperature_c"] is None'
}

# A service life as one capture: parkings at everyday slopes (12, each 4 s at rest)
# with driving (vibration) between them. CAT FILE... joins captures end to end.
join_captures() { # OUT FILE...
	python3 - "$@" <<'PY'
import sys
out, files = sys.argv[1], sys.argv[2:]
t0, rows, head = 0.0, [], []
for k, f in enumerate(files):
    last = 0.0
    for line in open(f):
        if line.startswith('#') or line.startswith('time_s'):
            if k == 0 and not line.startswith('# pitch') and not line.startswith('# roll') and not line.startswith('# position'):
                head.append(line)
            continue
        c = line.split(',')
        last = float(c[0])
        c[0] = '%.6f' % (t0 + last)
        rows.append(','.join(c))
    t0 += last + 0.001
open(out, 'w').write(''.join(head) + ''.join(rows))
PY
}

case_replay_track_state() {
	calibration_set "$work/set" adxc1501 9
	tc calibrate "$work"/set/*.csv -o "$work/cal.json" >/dev/null
	local k=0 parts=() p r
	for pr in "4 -3" "-6 2" "1 8" "-2 -7" "9 1" "-8 -5" "3 5" "-4 9" "7 -8" "0 -2" "-9 4" "5 6"; do
		read -r p r <<<"$pr"
		k=$((k + 1))
		tc simulate --seed 9 --pitch "$p" --roll "$r" --vibration 0.3 --samples 1000 -o "$work/d$k.csv"
		tc simulate --seed 9 --pitch "$p" --roll "$r" --samples 4000 -o "$work/p$k.csv"
		parts+=("$work/d$k.csv" "$work/p$k.csv")
	done
	join_captures "$work/life.csv" "${parts[@]}"
	join_captures "$work/first.csv" "${parts[@]:0:12}"
	join_captures "$work/second.csv" "${parts[@]:12}"

	tc --json replay "$work/life.csv" -c "$work/cal.json" --track-state "$work/one.json" >"$work/one.out"
	json_check "one run: 12 parkings seen, all used, every axis tracked within the limit" \
		'd["offset_tracking"]["periods_seen"] == 12 and d["offset_tracking"]["periods_used"] == 12 and all(a["tracked"] and abs(a["offset_mg"]) <= 10 for a in d["offset_tracking"]["axes"])' <"$work/one.out"
	tc --json replay "$work/first.csv" -c "$work/cal.json" --track-state "$work/two.json" >"$work/two_a.out"
	json_check "first half: a new state, 6 periods" \
		'd["offset_tracking"]["loaded"] == False and d["offset_tracking"]["periods_seen"] == 6' <"$work/two_a.out"
	tc --json replay "$work/second.csv" -c "$work/cal.json" --track-state "$work/two.json" >"$work/two_b.out"
	json_check "second half: the state loaded, 6 more" \
		'd["offset_tracking"]["loaded"] == True and d["offset_tracking"]["periods_this_run"] == 6 and d["offset_tracking"]["periods_seen"] == 12' <"$work/two_b.out"
	cmp -s "$work/one.json" "$work/two.json" && ok "two runs in sequence leave the state one run leaves" ||
		fail "the split service life differs from the whole"
	python3 -c '
import json, sys
a = json.load(open(sys.argv[1]))["offset_tracking"]["axes"]
b = json.load(open(sys.argv[2]))["offset_tracking"]["axes"]
assert all(x["offset_mg"] == y["offset_mg"] and x["uncertainty_mg"] == y["uncertainty_mg"] for x, y in zip(a, b)), (a, b)
' "$work/one.out" "$work/two_b.out" && ok "the same correction either way" || fail "corrections differ"
	expect_rc 0 "text summary names the tracking" 'offset tracking .*13 stationary periods seen \(1 in this capture\)' -- \
		tc replay "$work/p1.csv" -c "$work/cal.json" --track-state "$work/one.json" --summary
	# Errors: nothing overwritten.
	cp "$work/two.json" "$work/keep.json"
	expect_rc 2 "--track-state needs -c" 'needs a calibration' -- tc replay "$work/life.csv" --track-state "$work/keep.json"
	python3 -c '
import re, sys
t = open(sys.argv[1]).read()
m = re.compile(r"[1-9]").search(t, t.index("\"periods\":"))
t = t[:m.start()] + ("2" if m.group() == "1" else "1") + t[m.end():]
open(sys.argv[2], "w").write(t)
' "$work/keep.json" "$work/bad.json"
	cp "$work/bad.json" "$work/bad_before.json"
	expect_rc 1 "a damaged state refused" 'checksum mismatch' -- tc replay "$work/p1.csv" -c "$work/cal.json" --track-state "$work/bad.json"
	cmp -s "$work/bad.json" "$work/bad_before.json" && ok "the damaged state is left as it was" || fail "the damaged state was overwritten"
	tc simulate --seed 10 --pitch 3 --samples 3000 -o "$work/other.csv"
	calibration_set "$work/set10" adxc1501 10
	tc calibrate "$work"/set10/*.csv -o "$work/cal10.json" >/dev/null
	expect_rc 1 "another part's state refused" "wrong part.*sim-0000000000000009.*sim-000000000000000a" -- \
		tc replay "$work/other.csv" -c "$work/cal10.json" --track-state "$work/keep.json"
	tc calibrate "$work"/set/t25_*.csv -o "$work/cal_new.json" >/dev/null
	expect_rc 1 "a state of another calibration refused" 'not this one' -- \
		tc replay "$work/p1.csv" -c "$work/cal_new.json" --track-state "$work/keep.json"
	cmp -s "$work/keep.json" "$work/two.json" && ok "the state is untouched by refused runs" || fail "a refused run changed the state"
	# A 2-axis part: periods are seen, nothing is corrected.
	calibration_set "$work/set2" adxc1500 9
	tc calibrate "$work"/set2/*.csv -o "$work/cal2.json" >/dev/null
	parts=()
	for k in 1 2 3 4 5 6 7 8 9; do
		tc simulate --model adxc1500 --seed 9 --pitch "$k" --roll "-$k" --vibration 0.3 --samples 1000 -o "$work/e$k.csv"
		tc simulate --model adxc1500 --seed 9 --pitch "$k" --roll "-$k" --samples 4000 -o "$work/f$k.csv"
		parts+=("$work/e$k.csv" "$work/f$k.csv")
	done
	join_captures "$work/life2.csv" "${parts[@]}"
	tc --json replay "$work/life2.csv" -c "$work/cal2.json" --track-state "$work/s2.json" |
		json_check "2-axis part: 9 periods seen, none used, nothing tracked" \
			'd["offset_tracking"]["periods_seen"] == 9 and d["offset_tracking"]["periods_used"] == 0 and not any(a["tracked"] for a in d["offset_tracking"]["axes"]) and all(a["uncertainty_mg"] == 10 for a in d["offset_tracking"]["axes"])'
}

# A misnamed case is a failure, not a pass with "command not found".
if [ "$(type -t "case_$CASE")" != function ]; then
	echo "offline_cli.sh: no case '$CASE' (cases: $(declare -F | awk '$3 ~ /^case_/ { printf "%s ", substr($3, 6) }'))" >&2
	exit 2
fi
"case_$CASE"
if [ "$failures" -ne 0 ]; then
	echo "$CASE: $failures check(s) failed"
	exit 1
fi
echo "$CASE: all checks passed"

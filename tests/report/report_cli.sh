#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tiltctl report end to end on files: the HTML holds the calibration's numbers and
# the points of the captures, computed here from the files themselves; outside
# text is escaped; bad input is refused with a clear message.
#   report_cli.sh TILTCTL CASE       CASE: report, report_escaping, report_errors
set -uo pipefail

TILTCTL=$1
CASE=$2
HERE=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d /tmp/tilt-report.XXXXXX)
trap 'rm -rf "$work"' EXIT
failures=0

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok: $*"; }

# expect_rc WANT DESCRIPTION PATTERN -- COMMAND...
expect_rc() {
	local want=$1 what=$2 pattern=$3
	shift 4
	local out rc
	out=$("$@" 2>&1)
	rc=$?
	if [ "$rc" -ne "$want" ]; then
		fail "$what: exit $rc, expected $want"; sed 's/^/    /' <<<"$out" | head -n 10
	elif ! grep -qE -- "$pattern" <<<"$out"; then
		fail "$what: output does not match /$pattern/"; sed 's/^/    /' <<<"$out" | head -n 10
	else
		ok "$what"
	fi
}

# check WHAT PYTHON_FILE ARGS...: a Python script of assertions, one "ok" per line it prints.
check() {
	local what=$1
	shift
	if python3 "$@" >"$work/py.out" 2>"$work/py.err"; then
		ok "$what"; sed 's/^/    /' "$work/py.out"
	else
		fail "$what"; sed 's/^/    /' "$work/py.err" | tail -n 5
	fi
}

case_report() {
	bash "$HERE/make_report.sh" "$TILTCTL" "$work" >"$work/out.txt" 2>&1 ||
		{ fail "tiltctl report failed"; cat "$work/out.txt"; return; }
	grep -qE 'report of adxc1501 sim-0000000000000007 .*from 34 captures, [0-9]+ replayed readings, written to' \
		"$work/out.txt" && ok "summary line" || { fail "summary line"; cat "$work/out.txt"; }
	check "the HTML holds the calibration, the captures' points, the budget and the errors" \
		"$HERE/check_report_data.py" "$work" "$TILTCTL"
}

case_report_escaping() {
	# A serial that is markup: every calibration capture claims it.
	local serial=$'</script><script>alert(1)</script>&"\'<b>'
	"$TILTCTL" simulate --model adxc1501 --seed 3 --samples 300 --calibration-set "$work/set" \
		--temperatures 25 --angles '' --roll-angles '' >/dev/null
	for f in "$work"/set/*.csv; do
		python3 - "$f" "$serial" <<'PY'
import sys
path, serial = sys.argv[1], sys.argv[2]
lines = open(path).read().split('\n')
lines = ['# serial=' + serial if l.startswith('# serial=') else l for l in lines]
open(path, 'w').write('\n'.join(lines))
PY
	done
	"$TILTCTL" calibrate "$work"/set/*.csv -o "$work/cal.json" >/dev/null ||
		{ fail "calibrate with the markup serial"; return; }
	expect_rc 0 "report of a part with a markup serial" 'written to' -- \
		"$TILTCTL" report "$work/cal.json" "$work"/set/*.csv -o "$work/report.html"
	check "the serial is escaped everywhere and still reads back" - "$work/report.html" "$serial" <<'PY'
import html, json, re, sys
page, serial = open(sys.argv[1], encoding='utf-8').read(), sys.argv[2]
assert '<script>alert(1)' not in page, 'raw markup reached the page'
assert page.count('</script>') == 3, page.count('</script>')  # data, library, drawing
assert page.count('<script') == 3, page.count('<script')
m = re.search(r'<span id="serial">(.*?)</span>', page)
assert m and html.unescape(m.group(1)) == serial, m and m.group(1)
assert m.group(1) == '&lt;/script&gt;&lt;script&gt;alert(1)&lt;/script&gt;&amp;&quot;&#39;&lt;b&gt;', m.group(1)
t = re.search(r'<title>(.*?)</title>', page).group(1)
assert html.unescape(t) == 'Calibration report: adxc1501 ' + serial, t
d = json.loads(re.search(r'<script id="report-data" type="application/json">(.*?)</script>', page, re.S).group(1))
assert d['part']['serial'] == serial, d['part']['serial']
print('span, title and data: escaped, and the serial reads back exactly')
PY
	# No linearity captures and no replays: the sections say so instead of plotting.
	grep -q 'No capture of known angles was given' "$work/report.html" && ok "no replay: the errors section says so" ||
		fail "no replay: no note"
}

case_report_errors() {
	bash "$HERE/make_report.sh" "$TILTCTL" "$work/r" >/dev/null 2>&1 || { fail "make_report"; return; }
	local cal=$work/r/cal.json
	echo "kept" >"$work/keep.html"
	head -c 300 "$cal" >"$work/truncated.json"
	expect_rc 2 "a truncated calibration: exit 2, named" 'truncated\.json is not a usable calibration' -- \
		"$TILTCTL" report "$work/truncated.json" -o "$work/keep.html"
	python3 - "$cal" "$work/tampered.json" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
m = re.search(r'"residual_rms_mg": *([0-9])', t)
d = m.group(1)
t = t[:m.start(1)] + ('1' if d != '1' else '2') + t[m.end(1):]
open(sys.argv[2], 'w').write(t)
PY
	expect_rc 2 "a tampered calibration: exit 2, checksum mismatch" 'not a usable calibration: .*checksum mismatch' -- \
		"$TILTCTL" report "$work/tampered.json" -o "$work/keep.html"
	printf 'time_s,accel_x_g\n' >"$work/not_json.json"
	expect_rc 2 "a file that is not JSON: exit 2" 'not_json\.json is not a usable calibration' -- \
		"$TILTCTL" report "$work/not_json.json" -o "$work/keep.html"
	expect_rc 2 "a directory as calibration: exit 2" '' -- "$TILTCTL" report "$work" -o "$work/keep.html"
	[ "$(cat "$work/keep.html")" = kept ] && ok "refused runs leave the output file as it was" ||
		fail "a refused run changed the output file"
	expect_rc 2 "no -o: exit 2" 'needs -o FILE' -- "$TILTCTL" report "$cal"
	expect_rc 1 "the plotting library missing: exit 1, named" 'plotting library is not readable: .*no-such-chart\.js' -- \
		"$TILTCTL" report "$cal" -o "$work/x.html" --chart-js "$work/no-such-chart.js"
	[ ! -e "$work/x.html" ] && ok "no report without its library" || fail "a report was written without the library"
	grep -v '^# position=' "$work/r/set/t25_+x.csv" >"$work/nopos.csv"
	expect_rc 2 "a capture of neither kind: exit 2" 'nopos\.csv: neither a calibration capture' -- \
		"$TILTCTL" report "$cal" "$work/nopos.csv" -o "$work/x.html"
	"$TILTCTL" simulate --model adxc1501 --seed 8 --pitch 2 --roll 1 --samples 500 -o "$work/other.csv"
	expect_rc 1 "a replay of another part: exit 1, both serials named" \
		'other\.csv: wrong part: .*sim-0000000000000007.*sim-0000000000000008' -- \
		"$TILTCTL" report "$cal" "$work/other.csv" -o "$work/x.html"
	"$TILTCTL" simulate --model adxc1501 --seed 8 --samples 300 --calibration-set "$work/set8" --temperatures 25 >/dev/null
	expect_rc 1 "a calibration capture of another part: exit 1" "serial 'sim-0000000000000008'" -- \
		"$TILTCTL" report "$cal" "$work/set8/t25_+x.csv" -o "$work/x.html"
}

"case_$CASE"
[ "$failures" -eq 0 ] && echo "PASS: $CASE" || echo "FAILED: $CASE ($failures)"
[ "$failures" -eq 0 ]

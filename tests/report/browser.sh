#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The report in a real browser: headless Chromium opens a report made from a known
# calibration of the simulated part (tests/report/make_report.sh), its plots are
# located in the rendered page, a screenshot is taken, and every plot's area must
# hold its datasets' colours (check_screenshot.py).
#   browser.sh BUILD_DIR [SCREENSHOT_COPY]
# SCREENSHOT_COPY: also write a small copy of the screenshot there (docs/report.png).
set -euo pipefail

BUILD=$1
COPY=${2:-}
HERE=$(cd "$(dirname "$0")" && pwd)
TILTCTL=$BUILD/bin/tiltctl
CHROMIUM=${CHROMIUM:-chromium}
work=$(mktemp -d /tmp/tilt-report-browser.XXXXXX)
trap 'rm -rf "$work"' EXIT
WIDTH=1200

bash "$HERE/make_report.sh" "$TILTCTL" "$work"

# The browser, without a profile of its own, a GPU, or anything from the network.
browser() {
	local sandbox=()
	[ "$(id -u)" -ne 0 ] || sandbox=(--no-sandbox) # Chromium refuses root with its sandbox
	timeout 120 "$CHROMIUM" --headless "${sandbox[@]}" --disable-gpu --hide-scrollbars \
		--no-first-run --disable-extensions --disable-sync --disable-background-networking \
		--user-data-dir="$work/profile" --force-device-scale-factor=1 \
		--virtual-time-budget=10000 "$@" "file://$work/report.html" 2>>"$work/chromium.log"
}

# The page's height at this width, then the DOM (the page records where each plot
# landed) and the screenshot at the same window size, so both show one layout.
browser --window-size=$WIDTH,800 --dump-dom >"$work/first.html"
height=$(python3 -c 'import re, sys; print(re.search(r"data-height=\"(\d+)\"", open(sys.argv[1]).read()).group(1))' \
	"$work/first.html") || { echo "FAIL: the page's script did not run (no data-height)"; tail -n 20 "$work/chromium.log"; exit 1; }
browser --window-size=$WIDTH,"$height" --dump-dom >"$work/dom.html"
browser --window-size=$WIDTH,"$height" --screenshot="$work/report.png" >/dev/null
[ -s "$work/report.png" ] || { echo "FAIL: no screenshot"; tail -n 20 "$work/chromium.log"; exit 1; }
echo "chromium: $("$CHROMIUM" --version 2>/dev/null), page ${WIDTH}x$height"

# Debian's python3 is the one with python3-pil, whatever python3 PATH finds first.
/usr/bin/python3 "$HERE/check_screenshot.py" "$work/report.png" "$work/dom.html" ${COPY:+--copy "$COPY"}

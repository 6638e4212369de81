#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make test-deb: the packages of make deb (in DEB_OUT), checked as installed.
#
#   tests/packaging/run.sh [DEB_OUT]     DEB_OUT: build-deb
#
#   lintian.sh  lintian on the .changes: no error, no warning (overrides say why)
#   dkms.sh     adxc1500-dkms on this machine: built and installed for 6.1, purged
#   root.sh     tiltd, tiltctl, libtilt-dev, tilt-mqtt in a throwaway mmdebstrap root: the
#               paths, the user, the units (tiltd enabled), systemd-analyze verify, a
#               program built against libtilt-dev, and a purge that leaves nothing
#   cross.sh    for cross-built packages (make deb ARCH=arm64) instead of
#               dkms.sh: their contents as built; root.sh then installs and runs
#               them in a root of their architecture, through qemu-user
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-build-deb}
case $out in /*) ;; *) out=$root/$out ;; esac
ls "$out"/*.changes >/dev/null 2>&1 || { echo "test-deb: no packages in $out (make deb)" >&2; exit 1; }

start=$(date +%s)
rc=0
tests="lintian dkms root"
grep -q "^Architecture:.* $(dpkg --print-architecture)\b" "$out"/*.changes || tests="lintian cross root"
for t in $tests; do
	t0=$(date +%s)
	echo "== test-deb: $t"
	if bash "$here/$t.sh" "$out"; then
		echo "== test-deb: $t: passed ($(( $(date +%s) - t0 )) s)"
	else
		echo "== test-deb: $t: FAILED ($(( $(date +%s) - t0 )) s)"
		rc=1
	fi
done
echo "test-deb: wall time $(( $(date +%s) - start )) s"
exit $rc

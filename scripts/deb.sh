#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The Debian packages of this tree (make deb), built by dpkg-buildpackage in a
# copy of the working tree so its outputs land in OUT, not in the repository's
# parent directory, and no build directory of the tree goes into the source.
#
#   scripts/deb.sh [ARCH] [OUT]   ARCH: the host's (default: source + all
#                                 binaries) or another, cross-built (binaries
#                                 of Architecture: any only); OUT: build-deb
#
# The unit tests are not built here (nocheck): make test-unit runs them.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build_arch=$(dpkg --print-architecture)
arch=${1:-$build_arch}
out=${2:-build-deb}
case $out in /*) ;; *) out=$root/$out ;; esac
jobs=${JOBS:-$(nproc)}

version=$(dpkg-parsechangelog -l "$root/debian/changelog" -S Version)
src=$out/tilt-$version
rm -rf "$out"
mkdir -p "$src"

# The files git knows or would add (tracked, and new but not ignored), as they
# are now: a developer's uncommitted change is packaged, build-*/ never is.
if [ "$(git -C "$root" rev-parse --show-toplevel 2>/dev/null)" = "$root" ]; then
	git -C "$root" ls-files -z --cached --others --exclude-standard |
		tar -C "$root" --null -T - --ignore-failed-read -cf - 2>/dev/null | tar -C "$src" -xf -
else
	tar -C "$root" --exclude='./build' --exclude='./build-*' -cf - . | tar -C "$src" -xf -
fi

if [ "$arch" = "$build_arch" ]; then
	export DEB_BUILD_OPTIONS="nocheck parallel=$jobs"
	(cd "$src" && dpkg-buildpackage -us -uc -Pnocheck)
else
	JOBS=$jobs bash "$root/scripts/deb-cross.sh" "$arch" "$src" "$out"
fi
cd "$out"
rm -rf "$src"
echo "deb: packages in $out:"
ls -1 "$out"

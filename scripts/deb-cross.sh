#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Cross-built binary packages (make deb ARCH=arm64), the way sbuild --host
# builds them: dpkg-buildpackage -a ARCH in a throwaway bookworm root that has
# the build machine's tools, Debian's cross compiler and ARCH's build
# dependencies (dpkg --add-architecture there, not here). The host's own
# packages are never touched: an ARCH library is co-installable only at
# exactly the version of its host twin, so installing it here could upgrade
# the host's libc6, libsystemd0... (scripts/cross.sh says more).
#
#   scripts/deb-cross.sh ARCH SRC OUT   SRC: the unpacked source tree
#                                       (scripts/deb.sh makes it); OUT: where
#                                       the .debs, .buildinfo and .changes go
#
# The root is made once per machine by mmdebstrap from this machine's own apt
# sources (tests/packaging/apt-sources.sh) and cached as a tarball in
# $TILT_PACKAGING_CACHE (/var/cache/tilt/packaging), keyed by the sources, the
# architecture and debian/control's Build-Depends; each build unpacks it afresh.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
arch=$1 src=$2 out=$3
cache=${TILT_PACKAGING_CACHE:-/var/cache/tilt/packaging}
build_arch=$(dpkg --print-architecture)
jobs=${JOBS:-$(nproc)}
[ "$(id -u)" = 0 ] || { echo "deb: a cross build runs in a chroot: run as root" >&2; exit 1; }
command -v mmdebstrap >/dev/null || { echo "deb: mmdebstrap missing (scripts/deps.sh deb)" >&2; exit 1; }

mapfile -t sources < <(bash "$root/tests/packaging/apt-sources.sh" bookworm)
[ ${#sources[@]} -gt 0 ] || { echo "deb: no bookworm entry in this machine's apt sources" >&2; exit 1; }
key=$( {
	printf '%s\n' "${sources[@]}" "$arch"
	sed -n '/^Build-Depends:/,/^[^ ]/p' "$src/debian/control"
} | sha256sum | cut -c1-16)
tarball=$cache/bookworm-cross-$arch-$key.tar
if [ ! -s "$tarball" ]; then
	mkdir -p "$cache"
	log=$cache/mmdebstrap-cross-$arch.log
	echo "deb: making $tarball (once per machine): bookworm, crossbuild-essential-$arch and the $arch build dependencies" >&2
	bd=$(mktemp -d)
	mkdir -p "$bd/debian"
	cp "$src/debian/control" "$src/debian/changelog" "$bd/debian/"
	# apt-get build-dep -a resolves each Build-Depends as dpkg-buildpackage
	# will check it: tools of the build architecture (Multi-Arch: foreign),
	# libraries of ARCH.
	if ! mmdebstrap --verbose --variant=buildd --architectures="$build_arch,$arch" \
		--include="crossbuild-essential-$arch" \
		--customize-hook="mkdir -p \"\$1/tmp/bd\"" \
		--customize-hook="copy-in $bd/debian /tmp/bd" \
		--customize-hook="chroot \"\$1\" apt-get -y --no-install-recommends build-dep -a $arch -P cross,nocheck /tmp/bd" \
		--customize-hook="rm -rf \"\$1/tmp/bd\"" \
		bookworm "$cache/partial-cross.tar" "${sources[@]}" >"$log" 2>&1; then
		rm -rf "$bd"
		tail -40 "$log" >&2
		echo "deb: mmdebstrap failed (all of it in $log)" >&2
		exit 1
	fi
	rm -rf "$bd"
	mv "$cache/partial-cross.tar" "$tarball"
fi

# shellcheck source=tests/packaging/lib.sh
. "$root/tests/packaging/lib.sh"
unpack_root "$tarball" tilt-deb-cross
name=$(basename "$src")
mkdir -p "$R/build"
cp -a "$src" "$R/build/$name"
in_root DEB_BUILD_OPTIONS="nocheck parallel=$jobs" \
	sh -c "cd /build/$name && dpkg-buildpackage -us -uc -B -a $arch -Pcross,nocheck"
mkdir -p "$out"
find "$R/build" -maxdepth 1 -type f \( -name '*.deb' -o -name '*.buildinfo' -o -name '*.changes' \) \
	-exec cp {} "$out/" \;

#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The cross-built packages (make deb ARCH=arm64) as built: they cannot be
# installed and run on this machine (no binfmt_misc for the foreign
# architecture), so their contents are checked instead: the architecture of
# every package and of every ELF file in it, each file of lib.sh's table at its
# path with its mode and owner, and the Depends that dpkg-shlibdeps derived
# from the foreign libraries the binaries link.
#
#   tests/packaging/cross.sh DEB_OUT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$1
# shellcheck source=tests/packaging/lib.sh
. "$here/lib.sh"
arch=$(changes_arch "$out")
multiarch=$(dpkg-architecture -a"$arch" -qDEB_HOST_MULTIARCH 2>/dev/null)
machine=$(case $arch in arm64) echo AArch64 ;; armhf) echo ARM ;; *) echo "?" ;; esac)
fail=0

X=$(mktemp -d)
trap 'rm -rf "$X"' EXIT
declare -A deb
for p in $OURS; do
	deb[$p]=$(ls "$out/${p}_"*"_$arch.deb" 2>/dev/null | head -n1)
	check "$p: a $arch package" test "$(dpkg-deb -f "${deb[$p]}" Architecture 2>&1)" = "$arch"
	dpkg-deb -x "${deb[$p]}" "$X/$p"
done

# Every ELF file of the packages is built for the foreign machine.
elf_check() {
	local f n=0 bad=""
	while IFS= read -r -d '' f; do
		head -c 4 "$f" | grep -q $'^\x7fELF' || continue
		n=$((n + 1))
		readelf -h "$f" | grep -q "Machine:[[:space:]]*$machine" || bad="$bad ${f#"$X"/}"
	done < <(find "$X" -type f -print0)
	[ -z "$bad" ] || { echo "not $machine:$bad"; return 1; }
	[ "$n" -ge 2 ] || { echo "only $n ELF files (tiltd, tiltctl, libtilt.a's objects expected)"; return 1; }
	echo "$n ELF files"
}
check "every ELF file is $machine (tiltd, tiltctl)" elf_check
check "libtilt.a holds $machine objects" bash -c \
	"cd '$X' && ar x '$X/libtilt-dev/usr/lib/$multiarch/libtilt.a' pipeline.cpp.o && readelf -h pipeline.cpp.o | grep -q 'Machine:[[:space:]]*$machine'"

expected_files "$multiarch"
# The modes and owners as the package holds them (dpkg-deb -c).
declare -A contents
for p in $OURS; do
	while read -r perms owner _ _ _ path _; do
		contents[${path#.}]="$perms $owner"
	done < <(dpkg-deb -c "${deb[$p]}")
done
symbolic() { case $1 in 755) echo -rwxr-xr-x ;; 644) echo -rw-r--r-- ;; *) echo "?" ;; esac; }
for e in "${expected[@]}"; do
	read -r _ mode path <<<"$e"
	check "$path ($mode, root:root)" test "${contents[$path]:-missing}" = "$(symbolic "$mode") root/root"
done

# dpkg-shlibdeps found the foreign libraries' packages: each NEEDED library
# of the binaries is named by the package's Depends.
depends_check() { # depends_check PKG BINARY LIBPKG...
	local p=$1 bin=$2 dep
	dep=$(dpkg-deb -f "${deb[$p]}" Depends)
	shift 2
	for l in "$@"; do
		[[ ", $dep," == *", $l "* || ", $dep," == *", $l,"* ]] || { echo "$l missing from: $dep"; return 1; }
	done
	readelf -d "$X/$p$bin" | grep -q 'NEEDED.*libsystemd.so.0'
}
check "tiltd's Depends: the $arch libraries it links" \
	depends_check tiltd /usr/sbin/tiltd libc6 libstdc++6 libsystemd0 libgpiod2 libinih1 zlib1g libiio0
check "tiltctl's Depends: the $arch libraries it links" \
	depends_check tiltctl /usr/bin/tiltctl libc6 libstdc++6 libsystemd0 zlib1g
check "tilt-mqtt's Depends: the $arch libraries it links" \
	depends_check tilt-mqtt /usr/sbin/tilt-mqtt libc6 libstdc++6 libsystemd0 libmosquitto1 libinih1
exit $fail

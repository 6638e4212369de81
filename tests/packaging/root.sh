#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tiltd, tiltctl, libtilt-dev and tilt-mqtt installed into a throwaway Debian 12 root.
#
#   tests/packaging/root.sh DEB_OUT      (as root: dpkg and chroot)
#   tests/packaging/root.sh --base DEB_OUT   only make (or find) the cached root
#
# The root is a minimal bookworm (mmdebstrap --variant=minbase) with systemd,
# dbus, udev, a compiler and the packages' dependencies, from this machine's
# own apt sources (apt-sources.sh), made once per machine and kept as a tarball
# in $TILT_PACKAGING_CACHE (/var/cache/tilt/packaging); each run unpacks it
# afresh. In it: every file where Debian policy and systemd expect it, the
# conffile, user tiltd and group tilt, the unit enabled, `systemd-analyze
# verify` of the unit, a program built against libtilt-dev through pkg-config
# and through find_package(tilt) that links and runs, and a purge after which
# the root's file list is the one from before the install.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache=${TILT_PACKAGING_CACHE:-/var/cache/tilt/packaging}

# What the root holds besides minbase: the tools the checks use (man-db:
# systemd-analyze verify opens each man: page of a unit's Documentation=), and the
# packages' own dependencies (their Depends, first alternative), so a run needs
# no network; a change of those Depends makes a new root.
TOOLS="systemd dbus udev man-db g++ make cmake pkg-config"
# shellcheck source=tests/packaging/lib.sh
. "$here/lib.sh"
out=${1:-}
[ "$out" != --base ] || out=$2
# The packages' architecture: this machine's, or another's (make deb ARCH=arm64),
# whose root is made and run through qemu-user (foreign_exec in lib.sh).
arch=$(changes_arch "$out")
foreign=()
if [ "$arch" != "$(dpkg --print-architecture)" ]; then
	foreign_exec "$arch"
	foreign=(--architectures="$arch")
fi

depends_of() { # the packages' Depends, names only, without ours
	local p
	for p in $OURS; do dpkg-deb -f "$(ls "$1/${p}_"*"_$arch.deb")" Depends; done |
		tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/:any//; s/[[:space:]]//g' | grep . |
		grep -vxF -f <(tr ' ' '\n' <<<"$OURS") | sort -u | tr '\n' ' '
}

base_tarball() {
	local sources key tarball log
	BASE_PACKAGES="$TOOLS $(depends_of "$1")"
	mapfile -t sources < <(bash "$here/apt-sources.sh" bookworm)
	[ ${#sources[@]} -gt 0 ] || { echo "root: no bookworm entry in this machine's apt sources" >&2; return 1; }
	key=$(printf '%s\n' "${sources[@]}" $BASE_PACKAGES minbase "$arch" | sha256sum | cut -c1-16)
	tarball=$cache/bookworm-minbase-$key.tar
	if [ ! -s "$tarball" ]; then
		mkdir -p "$cache"
		echo "root: making $tarball (once per machine) from: ${sources[*]}" >&2
		log=$cache/mmdebstrap.log
		mmdebstrap --verbose --variant=minbase "${foreign[@]}" --include="$(echo $BASE_PACKAGES | tr ' ' ,)" \
			bookworm "$cache/partial.tar" "${sources[@]}" >"$log" 2>&1 ||
			{ tail -40 "$log" >&2; echo "root: mmdebstrap failed (all of it in $log)" >&2; return 1; }
		mv "$cache/partial.tar" "$tarball"
	fi
	echo "$tarball"
}

if [ "${1:-}" = --base ]; then base_tarball "$out"; exit; fi
tarball=$(base_tarball "$out")
multiarch=$(dpkg-architecture -a"$arch" -qDEB_HOST_MULTIARCH 2>/dev/null)
debs=()
for p in $OURS; do debs+=("$(ls "$out/${p}_"*"_$arch.deb")"); done
unpack_root "$tarball" tilt-root

fail=0
# Every file, directory and link of the root but the kernel's and the logs.
file_list() {
	(cd "$R" && find . -xdev \( -path ./proc -o -path ./sys -o -path ./dev -o -path ./run \
		-o -path ./tmp -o -path ./var/log -o -path ./var/cache \) -prune -o -printf '%y %m %u:%g %p %l\n') | sort
}

mkdir -p "$R/tmp/debs"
cp "${debs[@]}" "$R/tmp/debs/"
file_list > "$R/tmp/before.list"

check "dpkg -i $OURS (their Depends met by Debian's packages)" \
	in_root sh -c 'dpkg -i /tmp/debs/*.deb'

expected_files "$multiarch"
for e in "${expected[@]}"; do
	read -r type mode path <<<"$e"
	check "$path ($type, $mode, root:root)" \
		test "$(stat -c '%F %a %U:%G' "$R$path" 2>/dev/null)" = "regular file $mode root:root"
done
# shellcheck disable=SC2086 # the package list
check "nothing in /usr/local, /opt or /usr/lib/systemd/system" \
	test -z "$(in_root dpkg -L $OURS | grep -E '^(/usr/local|/opt|/usr/lib/systemd/system)/')"
check "/etc/tiltd/tiltd.conf is tiltd's conffile" \
	bash -c "chroot '$R' dpkg-query -W -f='\${Conffiles}' tiltd | grep -q '^ /etc/tiltd/tiltd.conf [0-9a-f]\{32\}$'"
check "system user tiltd (nologin, home /var/lib/tiltd)" \
	bash -c "chroot '$R' getent passwd tiltd | grep -Eq '^tiltd:x:[0-9]+:[0-9]+:[^:]*:/var/lib/tiltd:/usr/sbin/nologin$' && [ \$(chroot '$R' id -u tiltd) -lt 1000 ]"
check "system groups tiltd and tilt" bash -c "chroot '$R' getent group tiltd && chroot '$R' getent group tilt"
check "tiltd.service enabled (multi-user.target.wants)" \
	test "$(readlink "$R/etc/systemd/system/multi-user.target.wants/tiltd.service")" = /lib/systemd/system/tiltd.service
check "systemctl --root says enabled" test "$(systemctl --root="$R" is-enabled tiltd.service 2>&1)" = enabled
check "systemd-analyze verify tiltd.service" in_root systemd-analyze verify /lib/systemd/system/tiltd.service
check "/etc/tilt-mqtt/tilt-mqtt.conf is tilt-mqtt's conffile" \
	bash -c "chroot '$R' dpkg-query -W -f='\${Conffiles}' tilt-mqtt | grep -q '^ /etc/tilt-mqtt/tilt-mqtt.conf [0-9a-f]\{32\}$'"
check "tilt-mqtt.service installed disabled (its broker is set first)" \
	test "$(systemctl --root="$R" is-enabled tilt-mqtt.service 2>&1)" = disabled
check "systemd-analyze verify tilt-mqtt.service" in_root systemd-analyze verify /lib/systemd/system/tilt-mqtt.service
check "the programs the udev rules run are installed" \
	bash -c "grep -v '^#' '$R/lib/udev/rules.d/60-tiltd.rules' | grep -oE '(PROGRAM|RUN\\+)=\"[^ \"]+' | cut -d'\"' -f2 | sort -u |
		{ n=0; while read -r h; do n=\$((n + 1)); test -x '$R/lib/udev/'\$h || { echo \"missing /lib/udev/\$h\"; exit 1; }; done; [ \$n -gt 0 ]; }"
check "tiltd --help runs (its libraries resolve)" in_root /usr/sbin/tiltd --help
check "tiltctl --help runs" in_root /usr/bin/tiltctl --help
check "tilt-mqtt --help runs" in_root /usr/sbin/tilt-mqtt --help

# Someone else's program against the installed libtilt-dev.
cp -r "$here/consumer" "$R/tmp/consumer"
check "pkg-config: tilt_consumer builds, links and runs" in_root sh -c \
	'cd /tmp/consumer && g++ -O2 -o pc tilt_consumer.cpp $(pkg-config --cflags --libs tilt) && ./pc'
check "find_package(tilt): tilt_consumer builds, links and runs" in_root sh -c \
	'cd /tmp/consumer && cmake -S . -B build >/dev/null && cmake --build build >/dev/null && ./build/tilt_consumer'
rm -rf "$R/tmp/consumer"

# shellcheck disable=SC2086 # the package list
check "dpkg --purge $OURS" in_root dpkg --purge $OURS
file_list > "$R/tmp/after.list"
# The user and groups stay (Debian keeps system users): /etc/passwd and the
# rest change content only, and their backups may appear.
check "the purge leaves the root's file list as before the install" bash -c \
	"diff '$R/tmp/before.list' '$R/tmp/after.list' | grep '^[<>]' | grep -Ev ' \\./etc/(passwd|group|shadow|gshadow)- ' | sed 's/^/  /' | { ! grep .; }"
check "the user is kept, as Debian keeps system users" bash -c "chroot '$R' getent passwd tiltd >/dev/null"
exit $fail

# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# A throwaway root unpacked from a cached mmdebstrap tarball, for the package
# tests (root.sh) and the cross-built packages (scripts/deb-cross.sh). Sourced.

# unpack_root TARBALL NAME: the root in a new directory $R under /var/tmp, with
# /proc mounted; removed (and /proc unmounted) when the script exits.
unpack_root() {
	R=$(mktemp -d "/var/tmp/$2.XXXXXX")
	trap 'mountpoint -q "$R/proc" && umount "$R/proc"; rm -rf --one-file-system "$R"' EXIT
	tar -C "$R" -xf "$1"
	mount -t proc proc "$R/proc"
}

# in_root CMD...: CMD in the root, with a clean environment.
in_root() { chroot "$R" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LC_ALL=C.UTF-8 "$@"; }

#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The two kernels tilt's driver is built and tested against: Debian 12's 6.1 LTS
# (main archive) and the newest 6.12 LTS of bookworm-backports.
#
#   scripts/kernels.sh headers   headers for both, usable as KDIR=/lib/modules/VER/build
#   scripts/kernels.sh images    vmlinuz + modules of both, unpacked into the cache
#   scripts/kernels.sh versions  only print the versions (resolving them if needed)
#
# Prints KEY=VALUE lines (KVER_61, KVER_612, and for images VMLINUZ_*, MODDIR_*),
# everything else goes to stderr, so callers may `eval "$(scripts/kernels.sh ...)"`.
# Idempotent; downloads are cached in $TILT_KERNEL_CACHE (default
# /var/cache/tilt/kernels), which a kept machine reuses between sessions.
#
# Why no `apt-get -t bookworm-backports install`: the 6.12 headers depend on the
# 6.12 image, and -t takes every dependency from backports (it upgraded systemd
# and udev on a test machine). The backports packages are only downloaded and
# unpacked, through a private apt configuration that leaves the machine's own
# sources, lists and package state untouched.
set -euo pipefail

CACHE=${TILT_KERNEL_CACHE:-/var/cache/tilt/kernels}
# The backports index is refreshed when older than this (seconds); a failed
# refresh falls back to the cached index so an offline kept machine still works.
MAX_AGE=${TILT_KERNEL_INDEX_MAX_AGE:-86400}
SUITE=bookworm-backports

log() { echo "kernels: $*" >&2; }
die() { echo "kernels: error: $*" >&2; exit 1; }

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo

# The mirror the machine already uses for Debian's main archive: never a host
# name written here.
debian_mirror() {
	local f uri=""
	for f in /etc/apt/sources.list.d/*.sources; do
		[ -f "$f" ] || continue
		# deb822 stanzas: take the URIs of the stanza whose Suites has "bookworm".
		uri=$(awk '
			/^[[:space:]]*$/ { if (ok && u != "") { print u; exit } ok = 0; u = ""; next }
			/^URIs:/ { u = $2 }
			/^Suites:/ { for (i = 2; i <= NF; i++) if ($i == "bookworm") ok = 1 }
			END { if (ok && u != "") print u }
		' "$f" | head -n1)
		[ -n "$uri" ] && break
	done
	if [ -z "$uri" ] && [ -f /etc/apt/sources.list ]; then
		uri=$(awk '$1 == "deb" {
				i = 2; if ($i ~ /^\[/) { while ($i !~ /\]$/) i++; i++ }
				if ($(i + 1) == "bookworm") { print $i; exit }
			}' /etc/apt/sources.list)
	fi
	[ -n "$uri" ] || die "no Debian bookworm mirror found in /etc/apt/sources.list{,.d/*.sources}"
	echo "$uri"
}

BPO_APT=()
bpo_apt_setup() {
	[ ${#BPO_APT[@]} -eq 0 ] || return 0
	local d=$CACHE/apt
	mkdir -p "$d/lists/partial" "$d/cache/archives/partial"
	local keyring=/usr/share/keyrings/debian-archive-keyring.gpg
	[ -f "$keyring" ] || die "$keyring missing (package debian-archive-keyring)"
	echo "deb [signed-by=$keyring] $(debian_mirror) $SUITE main" >"$d/sources.list.new"
	mv "$d/sources.list.new" "$d/sources.list"
	# status=/dev/null: only the backports index is visible, so the metapackage
	# resolves to its backports version, not to the installed 6.1 one.
	BPO_APT=(-o "Dir::Etc::sourcelist=$d/sources.list" -o Dir::Etc::sourceparts=-
		-o "Dir::State::Lists=$d/lists" -o "Dir::Cache=$d/cache"
		-o Dir::State::status=/dev/null -o APT::Get::List-Cleanup=0
		-o APT::Sandbox::User=root)
	local stamp=$d/lists/.updated now age
	now=$(date +%s)
	age=$MAX_AGE
	[ -f "$stamp" ] && age=$((now - $(stat -c %Y "$stamp")))
	if [ ! -f "$stamp" ] || [ "$age" -ge "$MAX_AGE" ]; then
		log "refreshing the $SUITE index"
		if apt-get -qq "${BPO_APT[@]}" update >&2; then
			touch "$stamp"
		elif [ -f "$stamp" ]; then
			log "warning: refresh failed, using the cached $SUITE index"
		else
			die "cannot fetch the $SUITE index"
		fi
	fi
}

# Field of a package record ("Depends", "Version") from the backports index.
bpo_field() {
	apt-cache "${BPO_APT[@]}" show "$1" 2>/dev/null |
		awk -v f="$2:" '$1 == f { sub(/^[^:]*:[[:space:]]*/, ""); print; exit }'
}

# The 6.1 version is the one of the installed linux-headers-amd64 metapackage.
resolve_61() {
	if ! dpkg-query -W -f='${db:Status-Status}' linux-headers-amd64 2>/dev/null | grep -qx installed; then
		log "installing linux-headers-amd64"
		DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends linux-headers-amd64 >&2
	fi
	local dep
	dep=$(dpkg-query -W -f='${Depends}' linux-headers-amd64 | grep -o 'linux-headers-[^ ,]*-amd64' | head -n1)
	[ -n "$dep" ] || die "cannot resolve linux-headers-amd64's Depends"
	KVER_61=${dep#linux-headers-}
	PKGVER_61=$(dpkg-query -W -f='${Version}' "linux-headers-$KVER_61")
}

# The 6.12 version is the newest the backports index (fresh, or cached when
# offline) offers, through the linux-headers-amd64 metapackage.
resolve_612() {
	bpo_apt_setup
	local dep
	dep=$(bpo_field linux-headers-amd64 Depends | grep -o 'linux-headers-6\.12[^ ,]*-amd64' | head -n1)
	[ -n "$dep" ] || die "$SUITE offers no 6.12 linux-headers-amd64"
	KVER_612=${dep#linux-headers-}
	PKGVER_612=$(bpo_field "$dep" Version)
	[ -n "$PKGVER_612" ] || die "no version for $dep in $SUITE"
}

# apt-get download into the cache, once per package version.
fetch() { # fetch <system|bpo> <pkg> <version>
	local where=$1 pkg=$2 ver=$3 deb
	mkdir -p "$CACHE/debs"
	deb=$(find "$CACHE/debs" -maxdepth 1 -name "${pkg}_${ver//:/%3a}_*.deb" | head -n1)
	if [ -z "$deb" ]; then
		log "downloading $pkg $ver"
		if [ "$where" = bpo ]; then
			bpo_apt_setup
			(cd "$CACHE/debs" && apt-get -qq "${BPO_APT[@]}" download "$pkg=$ver" >&2)
		else
			(cd "$CACHE/debs" && apt-get -qq -o APT::Sandbox::User=root download "$pkg=$ver" >&2)
		fi
		deb=$(find "$CACHE/debs" -maxdepth 1 -name "${pkg}_${ver//:/%3a}_*.deb" | head -n1)
		[ -n "$deb" ] || die "download of $pkg $ver gave no .deb"
	fi
	echo "$deb"
}

# Unpack a .deb into / without maintainer scripts. Through a staging tree and
# tar --keep-directory-symlink, because / has merged-usr symlinks (/lib -> usr/lib)
# that a plain extraction could replace by directories.
unpack_into_root() {
	local deb=$1 stage
	stage=$(mktemp -d "$CACHE/stage.XXXXXX")
	dpkg-deb -x "$deb" "$stage"
	$SUDO tar -C "$stage" -cf - . | $SUDO tar -C / -xf - --keep-directory-symlink --no-overwrite-dir
	rm -rf "$stage"
}

headers_612() {
	local build=/lib/modules/$KVER_612/build
	if [ -f "$build/Makefile" ] && [ -e "$build/scripts/basic/fixdep" ] &&
		[ -f "$CACHE/headers-$KVER_612.done" ]; then
		return 0
	fi
	bpo_apt_setup
	local base=${KVER_612%-amd64} kbuild
	kbuild=$(bpo_field "linux-headers-$KVER_612" Depends | grep -o 'linux-kbuild-[^ ,]*' | head -n1)
	[ -n "$kbuild" ] || die "cannot find the linux-kbuild package of linux-headers-$KVER_612"
	local pkg
	for pkg in "linux-headers-$KVER_612" "linux-headers-$base-common" "$kbuild"; do
		unpack_into_root "$(fetch bpo "$pkg" "$(bpo_field "$pkg" Version)")"
	done
	[ -f "$build/Makefile" ] || die "$build/Makefile missing after unpacking the 6.12 headers"
	touch "$CACHE/headers-$KVER_612.done"
	log "6.12 headers ready in $build"
}

# Image: vmlinuz and the module tree (with modules.dep), unpacked into
# $CACHE/image/KVER.
image() { # image <system|bpo> <kver> <pkgver>
	local where=$1 kver=$2 ver=$3 dir=$CACHE/image/$2
	if [ ! -f "$dir/.done" ]; then
		local deb
		deb=$(fetch "$where" "linux-image-$kver" "$ver")
		rm -rf "$dir"
		mkdir -p "$dir"
		dpkg-deb -x "$deb" "$dir"
		[ -f "$dir/boot/vmlinuz-$kver" ] || die "no vmlinuz in $deb"
		touch "$dir/.done"
		log "image $kver unpacked into $dir"
	fi
	# The package leaves modules.dep to its postinst; modprobe -d needs it.
	if [ ! -f "$dir/lib/modules/$kver/modules.dep" ]; then
		depmod -b "$dir" "$kver"
	fi
}

main() {
	[ $# -gt 0 ] || set -- headers
	mkdir -p "$CACHE"
	# Several engineers call this at once: one at a time.
	exec 9>"$CACHE/.lock"
	flock 9

	resolve_61
	resolve_612
	local cmd did_images=0
	for cmd in "$@"; do
		case $cmd in
		headers)
			[ -f "/lib/modules/$KVER_61/build/Makefile" ] ||
				die "/lib/modules/$KVER_61/build missing although linux-headers-$KVER_61 is installed"
			headers_612
			;;
		images)
			image system "$KVER_61" "$PKGVER_61"
			image bpo "$KVER_612" "$PKGVER_612"
			did_images=1
			;;
		versions) ;;
		*) die "unknown command '$cmd' (headers, images, versions)" ;;
		esac
	done
	echo "KVER_61=$KVER_61"
	echo "KVER_612=$KVER_612"
	if [ $did_images -eq 1 ]; then
		echo "VMLINUZ_61=$CACHE/image/$KVER_61/boot/vmlinuz-$KVER_61"
		echo "MODDIR_61=$CACHE/image/$KVER_61/lib/modules/$KVER_61"
		echo "VMLINUZ_612=$CACHE/image/$KVER_612/boot/vmlinuz-$KVER_612"
		echo "MODDIR_612=$CACHE/image/$KVER_612/lib/modules/$KVER_612"
	fi
}

# Sourced (scripts/cross.sh reuses debian_mirror): define only.
[ "${BASH_SOURCE[0]}" != "$0" ] || main "$@"

#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# arm64 cross builds: the sysroot the userspace is built against, and the driver
# and the chip emulator built against Debian's arm64 kernels (6.1 of the main
# archive, the 6.12 of bookworm-backports that scripts/kernels.sh picks).
#
#   scripts/cross.sh sysroot        the arm64 sysroot (prints its path)
#   scripts/cross.sh headers VER    the arm64 headers of VER (6.1, 6.12; prints KDIR)
#   scripts/cross.sh modules VER    adxc1500.ko and adxc150x_emul.ko built for
#                                   arm64 with W=1, any warning fails (prints the
#                                   directory holding both)
#
# Only the path asked for goes to stdout, everything else to stderr, so callers
# may write `dir=$(bash scripts/cross.sh modules 6.1)`. Idempotent; downloads and
# the sysroot are cached in $TILT_CROSS_CACHE (default /var/cache/tilt/cross),
# modules are built in $TILT_CROSS_OUT (default build-arm64/modules).
#
# Why a sysroot and not `dpkg --add-architecture arm64`: an arm64 library is
# Multi-Arch: same, co-installable only at exactly the host's version of it, so
# on a host a security update behind the archive apt would upgrade the host's
# libc6, libssl3, dbus... to install the arm64 one. The arm64 packages are only
# downloaded, through a private apt configuration (the machine's own sources,
# arm64, an empty package state), and unpacked into the sysroot; the host's
# packages and its dpkg state are never touched.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
# debian_mirror (and the 6.1/6.12 versions through its command line).
# shellcheck source=scripts/kernels.sh
source "$ROOT/scripts/kernels.sh"

XCACHE=${TILT_CROSS_CACHE:-/var/cache/tilt/cross}
OUT=${TILT_CROSS_OUT:-$ROOT/build-arm64/modules}
DEB_ARCH=arm64
TRIPLET=aarch64-linux-gnu
CROSS_COMPILE=$TRIPLET-

# What the userspace build links against (the arm64 side of deps.sh's userspace
# set) and the C/C++ runtime it is compiled for.
SYSROOT_PKGS=(libc6-dev libstdc++-12-dev
	libiio-dev libgpiod-dev libsystemd-dev nlohmann-json3-dev libcli11-dev
	libinih-dev zlib1g-dev libgtest-dev libgmock-dev libbenchmark-dev
	libmosquitto-dev)

log() { echo "cross: $*" >&2; }
die() { echo "cross: error: $*" >&2; exit 1; }

XAPT=()
xapt_setup() {
	[ ${#XAPT[@]} -eq 0 ] || return 0
	local d=$XCACHE/apt
	mkdir -p "$d/lists/partial" "$d/cache/archives/partial"
	local keyring=/usr/share/keyrings/debian-archive-keyring.gpg
	# The machine's sources (its sources.list.d stays in effect) plus backports
	# for the 6.12 headers, which are not installable from there (NotAutomatic).
	{
		[ ! -f /etc/apt/sources.list ] || cat /etc/apt/sources.list
		echo "deb [signed-by=$keyring] $(debian_mirror) bookworm-backports main"
	} >"$d/sources.list.new"
	mv "$d/sources.list.new" "$d/sources.list"
	XAPT=(-o "APT::Architecture=$DEB_ARCH" -o "APT::Architectures=$DEB_ARCH"
		-o "Dir::Etc::sourcelist=$d/sources.list"
		-o "Dir::State::Lists=$d/lists" -o "Dir::Cache=$d/cache"
		-o Dir::State::status=/dev/null -o APT::Get::List-Cleanup=0
		-o APT::Sandbox::User=root)
	local stamp=$d/lists/.updated age=$MAX_AGE
	[ ! -f "$stamp" ] || age=$(($(date +%s) - $(stat -c %Y "$stamp")))
	if [ "$age" -ge "$MAX_AGE" ]; then
		log "refreshing the $DEB_ARCH package index"
		if apt-get -qq "${XAPT[@]}" update >&2; then
			touch "$stamp"
		elif [ -f "$stamp" ]; then
			log "warning: refresh failed, using the cached $DEB_ARCH index"
		else
			die "cannot fetch the $DEB_ARCH package index"
		fi
	fi
}

cached_deb() { # cached_deb <pkg>=<version>
	local ver=${1#*=}
	find "$XCACHE/debs" -maxdepth 1 -name "${1%%=*}_${ver//:/%3a}_*.deb" | head -n1
}

# The .debs of pkg=ver..., downloaded once (in one apt call), listed in order.
xfetch() { # xfetch <pkg>=<version>...
	local p need=()
	mkdir -p "$XCACHE/debs"
	for p in "$@"; do
		[ -n "$(cached_deb "$p")" ] || need+=("$p")
	done
	if [ ${#need[@]} -gt 0 ]; then
		xapt_setup
		log "downloading ${#need[@]} $DEB_ARCH packages"
		(cd "$XCACHE/debs" && apt-get -qq "${XAPT[@]}" download "${need[@]}" >&2)
	fi
	for p in "$@"; do
		[ -n "$(cached_deb "$p")" ] || die "download of $p ($DEB_ARCH) gave no .deb"
		cached_deb "$p"
	done
}

# Absolute symlinks in an unpacked tree point into the host: make them
# relative, so they resolve inside the tree wherever it is.
relativize_links() { # relativize_links <root>
	local root=$1 link target
	while IFS= read -r -d '' link; do
		target=$(readlink "$link")
		ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$root$target")" "$link"
	done < <(find "$root" -type l -lname '/*' -print0)
}

# ---- sysroot ----

# The closure of SYSROOT_PKGS, resolved against an empty package state and
# unpacked with merged /usr, as a Debian 12 root is. Rebuilt when the resolved
# set changes (a point release, a package added here).
sysroot() {
	local root=$XCACHE/sysroot-$DEB_ARCH plan
	xapt_setup
	plan=$(apt-get "${XAPT[@]}" -s install --no-install-recommends "${SYSROOT_PKGS[@]}" |
		awk '$1 == "Inst" { sub(/^\(/, "", $3); print $2 "=" $3 }' | sort)
	[ -n "$plan" ] || die "no install plan for the sysroot (${SYSROOT_PKGS[*]})"
	if [ -f "$root/.plan" ] && [ "$plan" = "$(cat "$root/.plan")" ]; then
		echo "$root"
		return 0
	fi
	log "building the $DEB_ARCH sysroot in $root ($(wc -l <<<"$plan") packages)"
	local new=$root.new
	rm -rf "$new"
	mkdir -p "$new/usr/bin" "$new/usr/sbin" "$new/usr/lib" "$new/etc"
	ln -s usr/bin "$new/bin"
	ln -s usr/sbin "$new/sbin"
	ln -s usr/lib "$new/lib"
	local deb
	# shellcheck disable=SC2086 # the plan is a word list
	for deb in $(xfetch $plan); do
		dpkg-deb --fsys-tarfile "$deb" | tar -C "$new" -xf - --keep-directory-symlink
	done
	relativize_links "$new"
	echo "$plan" >"$new/.plan"
	rm -rf "$root"
	mv "$new" "$root"
	echo "$root"
}

# ---- kernel headers ----

# arm64 flavour of an amd64 kernel release: 6.1.0-58-amd64 -> 6.1.0-58-arm64.
arm64_kver() { echo "${1%-amd64}-$DEB_ARCH"; }

# The arm64 flavour's own package (.config, Module.symvers, generated headers)
# unpacked into the cache. The sources it builds from (linux-headers-*-common)
# and the host's Kbuild tools (linux-kbuild-*) are architecture-independent or
# the host's own: scripts/kernels.sh puts them in place for the amd64 kernels,
# the same releases.
headers() { # headers <6.1|6.12>
	local amd64 kver
	case $1 in
	6.1) amd64=$KVER_61 ;;
	6.12) amd64=$KVER_612 ;;
	*) die "unknown kernel '$1' (6.1, 6.12)" ;;
	esac
	kver=$(arm64_kver "$amd64")
	local root=$XCACHE/headers/$kver
	local kdir=$root/usr/src/linux-headers-$kver
	if [ ! -f "$root/.done" ]; then
		xapt_setup
		local ver
		ver=$(apt-cache "${XAPT[@]}" show "linux-headers-$kver" 2>/dev/null |
			awk '$1 == "Version:" { print $2; exit }')
		[ -n "$ver" ] || die "no linux-headers-$kver in the $DEB_ARCH index"
		rm -rf "$root"
		mkdir -p "$root"
		dpkg-deb -x "$(xfetch "linux-headers-$kver=$ver")" "$root"
		# scripts and tools -> ../../lib/linux-kbuild-*: the host's Kbuild.
		local kbuild
		kbuild=$(readlink "$kdir/scripts")
		kbuild=${kbuild%/scripts}
		kbuild=${kbuild##*/}
		[ -d "/usr/lib/$kbuild" ] || die "/usr/lib/$kbuild missing (scripts/kernels.sh headers)"
		mkdir -p "$root/usr/lib"
		ln -sfn "/usr/lib/$kbuild" "$root/usr/lib/$kbuild"
		touch "$root/.done"
		log "$kver headers ready in $kdir"
	fi
	echo "$kdir"
}

# ---- modules ----

# One Kbuild run over a copy of a source directory (the trees in the repository
# are left to the host builds), W=1; its log must hold no warning.
kbuild_copy() { # kbuild_copy <kdir> <src dir> <out dir> [make vars...]
	local kdir=$1 src=$2 out=$3
	shift 3
	rm -rf "$out"
	mkdir -p "$out"
	cp "$src"/Kbuild "$src"/*.c "$src"/*.h "$out"/
	if ! make -s -C "$kdir" M="$out" ARCH=arm64 CROSS_COMPILE=$CROSS_COMPILE W=1 "$@" modules \
		>"$out/build.log" 2>&1; then
		cat "$out/build.log" >&2
		die "$(basename "$src"): arm64 build against $(basename "$kdir") failed"
	fi
	if grep -Ei 'warning|error' "$out/build.log" >&2; then
		die "$(basename "$src"): arm64 build against $(basename "$kdir") has warnings"
	fi
}

modules() { # modules <6.1|6.12>
	local kdir kver dir
	kdir=$(headers "$1")
	kver=${kdir##*/linux-headers-}
	dir=$OUT/$kver
	mkdir -p "$dir"
	kbuild_copy "$kdir" "$ROOT/driver" "$dir/driver" CONFIG_ADXC1500=m
	kbuild_copy "$kdir" "$ROOT/tests/kernel/emulator" "$dir/emulator"
	cp "$dir/driver/adxc1500.ko" "$dir/emulator/adxc150x_emul.ko" "$dir"/
	readelf -h "$dir/adxc1500.ko" | grep -q "Machine:.*AArch64" || die "$dir/adxc1500.ko is not an arm64 object"
	log "$kver: adxc1500.ko adxc150x_emul.ko built, W=1 clean"
	echo "$dir"
}

cross_main() {
	[ $# -ge 1 ] || die "usage: cross.sh sysroot | headers VER | modules VER"
	mkdir -p "$XCACHE"
	# One at a time: the cache and the sysroot are shared.
	exec 8>"$XCACHE/.lock"
	flock 8
	case $1 in
	sysroot) sysroot ;;
	headers | modules)
		[ $# -eq 2 ] || die "usage: cross.sh $1 6.1|6.12"
		eval "$(bash "$ROOT/scripts/kernels.sh" headers)"
		"$1" "$2"
		;;
	*) die "unknown command '$1' (sysroot, headers, modules)" ;;
	esac
}

cross_main "$@"

# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# What the package checks share (root.sh, cross.sh) and the cross build's
# throwaway root (scripts/deb-cross.sh): the check line, the table of installed
# files, a root unpacked from a cached mmdebstrap tarball, and another
# architecture's programs run through qemu-user. Sourced.

# check NAME COMMAND...: one line per check, the output kept on failure; a
# failure sets fail=1.
check() {
	local name=$1 log
	shift
	# shellcheck disable=SC2034 # the caller's verdict
	if log=$("$@" 2>&1); then echo "ok   $name"; else echo "FAIL $name"; echo "$log" | sed 's/^/     /'; fail=1; fi
}

# The binary packages of Architecture: any, which these checks install or
# unpack (adxc1500-dkms, Architecture: all, has dkms.sh).
# shellcheck disable=SC2034 # used by the scripts that source this
OURS="tiltd tiltctl libtilt-dev tilt-mqtt"

# changes_arch DEB_OUT: the architecture of the binary packages in DEB_OUT's
# .changes (not source, not all).
changes_arch() {
	sed -n 's/^Architecture: //p' "$(ls "$1"/*.changes)" | tr ' ' '\n' | grep -vx -e source -e all | head -n1
}

# Where Debian 12's policy and systemd look for each file of tiltd, tiltctl,
# libtilt-dev and tilt-mqtt: one table for the installed root (root.sh) and the cross-built
# packages' contents (cross.sh).
#
# expected_files MULTIARCH: the table into the array `expected`, one
# "TYPE MODE PATH" per entry (f: regular file, owner root:root).
expected_files() {
	local multiarch=$1
	# shellcheck disable=SC2034 # the caller's array
	expected=(
		"f 755 /usr/sbin/tiltd"
		"f 755 /usr/bin/tiltctl"
		"f 644 /lib/systemd/system/tiltd.service"
		"f 644 /usr/lib/sysusers.d/tiltd.conf"
		"f 644 /usr/share/dbus-1/system.d/org.tiltd.Tilt1.conf"
		"f 644 /usr/share/dbus-1/system-services/org.tiltd.Tilt1.service"
		"f 644 /usr/share/dbus-1/interfaces/org.tiltd.Tilt1.xml"
		"f 644 /lib/udev/rules.d/60-tiltd.rules"
		"f 755 /lib/udev/tiltd-sysfs-access"
		"f 755 /lib/udev/tiltd-gpiochip-label"
		"f 644 /etc/tiltd/tiltd.conf"
		"f 644 /usr/share/man/man8/tiltd.8.gz"
		"f 644 /usr/share/man/man5/tiltd.conf.5.gz"
		"f 644 /usr/share/man/man1/tiltctl.1.gz"
		"f 644 /usr/share/bash-completion/completions/tiltctl"
		"f 644 /usr/share/doc/tiltd/copyright"
		"f 644 /usr/share/doc/tiltctl/copyright"
		"f 644 /usr/share/doc/libtilt-dev/copyright"
		"f 644 /usr/include/tilt/pipeline.hpp"
		"f 644 /usr/lib/$multiarch/libtilt.a"
		"f 644 /usr/lib/$multiarch/pkgconfig/tilt.pc"
		"f 644 /usr/lib/$multiarch/cmake/tilt/tiltConfig.cmake"
		"f 644 /usr/lib/$multiarch/cmake/tilt/tiltConfigVersion.cmake"
		"f 644 /usr/lib/$multiarch/cmake/tilt/tiltTargets.cmake"
		"f 755 /usr/sbin/tilt-mqtt"
		"f 644 /lib/systemd/system/tilt-mqtt.service"
		"f 644 /etc/tilt-mqtt/tilt-mqtt.conf"
		"f 644 /usr/share/man/man8/tilt-mqtt.8.gz"
		"f 644 /usr/share/doc/tilt-mqtt/copyright"
	)
}

# at_exit COMMAND: run COMMAND when the script exits, the last registered first.
_at_exit=()
_run_at_exit() { local c; for c in "${_at_exit[@]}"; do eval "$c"; done; }
at_exit() {
	_at_exit=("$1" "${_at_exit[@]}")
	trap _run_at_exit EXIT
}

# A throwaway root.
# unpack_root TARBALL NAME: the root in a new directory $R under /var/tmp, with
# /proc mounted; removed (and /proc unmounted) when the script exits.
unpack_root() {
	R=$(mktemp -d "/var/tmp/$2.XXXXXX")
	# shellcheck disable=SC2016 # expanded at exit
	at_exit 'mountpoint -q "$R/proc" && umount "$R/proc"; rm -rf --one-file-system "$R"'
	tar -C "$R" -xf "$1"
	mount -t proc proc "$R/proc"
}

# foreign_exec ARCH: from here on this machine runs ARCH's programs, through
# qemu-user-static and binfmt_misc: mounted if it is not (these machines boot
# without it), and a handler registered with flag F, so that the interpreter is
# opened now and also serves inside a chroot. What it mounted or registered is
# undone at exit; a handler of the same kind already there is used as it is.
foreign_exec() {
	local cpu conf magic mask h bf=/proc/sys/fs/binfmt_misc name=tilt-qemu-$1
	case $1 in
	arm64) cpu=aarch64 ;;
	*) echo "foreign_exec: no qemu-user handler for $1" >&2; return 1 ;;
	esac
	conf=/usr/lib/binfmt.d/qemu-$cpu.conf
	if [ ! -x "/usr/bin/qemu-$cpu-static" ] || [ ! -f "$conf" ]; then
		echo "foreign_exec: qemu-user-static missing (scripts/deps.sh cross)" >&2
		return 1
	fi
	if ! mountpoint -q "$bf"; then
		mount -t binfmt_misc binfmt_misc "$bf" || return 1
		at_exit "umount $bf"
	fi
	for h in "$bf"/*; do
		grep -qsx enabled "$h" && grep -qs "^interpreter .*qemu-$cpu" "$h" &&
			grep -qs '^flags: .*F' "$h" && return 0
	done
	magic=$(cut -d: -f5 "$conf")
	mask=$(cut -d: -f6 "$conf")
	printf ':%s:M::%s:%s:/usr/bin/qemu-%s-static:F\n' "$name" "$magic" "$mask" "$cpu" >"$bf/register" ||
		return 1
	at_exit "echo -1 > $bf/$name"
}

# in_root CMD...: CMD in the root, with a clean environment.
in_root() { chroot "$R" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LC_ALL=C.UTF-8 "$@"; }

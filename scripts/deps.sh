#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Install the Debian 12 packages a make target needs, and only those.
#
#   scripts/deps.sh [SET...]    SET: userspace (default), dbus, mqtt, bench, fuzz, sanitize, report, kernel, debugkernel, arm64vm, deb, cross, all
#
#   userspace  build libtilt, tiltd, tiltctl; run the unit tests and make demo
#   dbus       the D-Bus integration tests (make test-dbus)
#   mqtt       tilt-mqtt's tests against a real broker (make test-mqtt)
#   bench      make bench (callgrind)
#   fuzz       make fuzz: clang and its libFuzzer/sanitizer runtimes
#   sanitize   make test-sanitize: valgrind (gcc's ASan/UBSan runtimes come
#              with build-essential)
#   report     make test-report: headless Chromium renders a report, Pillow
#              reads its screenshot
#   kernel     the driver: build, lint and the tests inside QEMU (make driver,
#              make lint-driver, make test-kernel)
#   debugkernel make test-kernel-debug (with kernel): what building a kernel
#              from linux-source needs beyond the kernel set (scripts/debug-kernel.sh)
#   cross      make cross, make test-cross: the arm64 cross compilers and
#              qemu-user (the arm64 libraries are unpacked into a sysroot by
#              scripts/cross.sh, never installed)
#   arm64vm    make test-kernel-arm64 (with kernel): the arm64 system emulator,
#              the cross compiler for the modules, fdtoverlay/fdtput
#   deb        make deb, make test-deb: the package tools, DKMS and the 6.1
#              headers it builds for, mmdebstrap for the throwaway root,
#              libmosquitto-dev (a Build-Depends: the tilt-mqtt package), and for
#              the arm64 packages' root qemu-user-static and arch-test (which
#              mmdebstrap needs to make a root of another architecture)
#
# Idempotent: only packages that are missing are installed, and they are named.
# Installing needs root (or sudo); without it the missing packages are listed
# and the script fails, so a target never runs half-equipped. The README says
# why each package is here.
set -euo pipefail

declare -A SETS=(
	[userspace]="build-essential cmake pkg-config
		libiio-dev libgpiod-dev libsystemd-dev
		nlohmann-json3-dev libcli11-dev libinih-dev zlib1g-dev
		libgtest-dev libgmock-dev libbenchmark-dev python3 dbus-daemon
		scdoc man-db libjs-chart.js"
	[dbus]="dbus-daemon dbus-bin libglib2.0-bin systemd python3-gi gir1.2-glib-2.0"
	[mqtt]="mosquitto mosquitto-clients libmosquitto-dev openssl"
	[bench]="valgrind"
	[fuzz]="clang libclang-rt-dev"
	[sanitize]="valgrind"
	[report]="chromium python3-pil fonts-dejavu-core"
	[kernel]="linux-headers-amd64 linux-source sparse dwarves
		device-tree-compiler dt-schema
		qemu-system-x86 busybox-static cpio gzip xz-utils kmod
		libiio-utils iiod gpiod udev iio-sensor-proxy"
	[debugkernel]="flex bison bc libelf-dev"
	[cross]="crossbuild-essential-arm64 qemu-user-static"
	[arm64vm]="qemu-system-arm gcc-aarch64-linux-gnu device-tree-compiler debian-archive-keyring"
	[deb]="dpkg-dev debhelper dh-dkms dkms lintian mmdebstrap linux-headers-amd64
		libmosquitto-dev arch-test qemu-user-static"
)

want=("$@")
[ ${#want[@]} -gt 0 ] || want=(userspace)
[ "${want[0]}" = all ] && want=(userspace dbus mqtt bench fuzz sanitize report kernel debugkernel cross arm64vm deb)

PKGS=()
for set in "${want[@]}"; do
	[ -n "${SETS[$set]+x}" ] || { echo "deps: unknown set '$set' (userspace dbus mqtt bench fuzz sanitize report kernel debugkernel arm64vm deb cross all)" >&2; exit 2; }
	# shellcheck disable=SC2206 # the sets are word lists
	PKGS+=(${SETS[$set]})
done

missing=()
for p in $(printf '%s\n' "${PKGS[@]}" | sort -u); do
	if ! dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed; then
		missing+=("$p")
	fi
done

if [ ${#missing[@]} -eq 0 ]; then
	echo "deps: ${want[*]}: all present"
	exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
	if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
		SUDO=sudo
	else
		echo "deps: ${want[*]}: missing ${missing[*]}; installing them needs root (run 'sudo make deps')" >&2
		exit 1
	fi
fi
echo "deps: ${want[*]}: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "deps: done"

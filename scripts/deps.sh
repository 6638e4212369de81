#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Install every Debian 12 package tilt needs to build, test, demo and bench.
# Idempotent: only packages that are missing are installed, and they are named.
set -euo pipefail

PKGS=(
	# build
	build-essential cmake pkg-config
	# libtilt / tiltd / tiltctl
	libiio-dev libiio-utils iiod
	libgpiod-dev gpiod
	libsystemd-dev
	nlohmann-json3-dev libcli11-dev libinih-dev zlib1g-dev
	# scripts: JSON checks in tests and the demo
	python3
	# unit tests and benchmarks
	libgtest-dev libgmock-dev libbenchmark-dev valgrind
	# D-Bus integration tests: a private bus, real clients
	dbus-daemon dbus-bin libglib2.0-bin systemd
	# driver: kernel build, lint, device tree
	linux-headers-amd64 linux-source sparse
	device-tree-compiler dt-schema
	# driver tests in real kernels under QEMU
	qemu-system-x86 busybox-static cpio gzip xz-utils kmod
	# pahole: the 6.12 headers (CONFIG_DEBUG_INFO_BTF_MODULES) run it for every module
	dwarves
)

missing=()
for p in "${PKGS[@]}"; do
	if ! dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed; then
		missing+=("$p")
	fi
done

if [ ${#missing[@]} -eq 0 ]; then
	echo "deps: all ${#PKGS[@]} packages present"
	exit 0
fi

echo "deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "deps: done"

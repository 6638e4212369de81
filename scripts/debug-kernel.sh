#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The debug kernel of make test-kernel-debug: Debian's 6.1 source (package
# linux-source-6.1, /usr/src/linux-source-6.1.tar.xz) built with a small
# configuration — `make tinyconfig`, then the fragments in tests/kernel/debug/
# (vm.config: what the QEMU guest needs; driver.config: what the driver and the
# emulator use; debug.config: KASAN, lockdep, kmemleak, ...), merged with the
# kernel's scripts/kconfig/merge_config.sh. After olddefconfig every option of
# the fragments must be in the .config as written, or the build stops.
#
#   scripts/debug-kernel.sh           build once (cached), print the KEY=VALUE lines
#   scripts/debug-kernel.sh key       only print the cache key
#   scripts/debug-kernel.sh cached    print the KEY=VALUE lines if this machine
#                                     has built it, else exit 3 (never builds)
#
# Prints KVER_debug, VMLINUZ_debug, MODDIR_debug, KDIR_debug (the lines
# tests/kernel/vm/run.sh evals for its kernel tag "debug"); the rest goes to
# stderr. The kernel is cached in $TILT_DEBUG_KERNEL_CACHE/<key> (default
# /var/cache/tilt/debug-kernel), the key a hash of the fragments, the build
# recipe's number (RECIPE) and the source package's version, so a machine builds it once:
#   <key>/src      the unpacked source
#   <key>/build    the object tree (O=), also KDIR for out-of-tree modules
#   <key>/root     boot/vmlinuz-KVER and lib/modules/KVER (modules_install)
# A build runs in <cache>/tmp.* and is renamed into place when complete.
# TILT_DEBUG_KERNEL_JOBS: make -j (default: nproc).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
CACHE=${TILT_DEBUG_KERNEL_CACHE:-/var/cache/tilt/debug-kernel}
JOBS=${TILT_DEBUG_KERNEL_JOBS:-$(nproc)}
FRAG_DIR=$ROOT/tests/kernel/debug
FRAGS=("$FRAG_DIR/vm.config" "$FRAG_DIR/driver.config" "$FRAG_DIR/debug.config")
SRC_PKG=linux-source-6.1
TARBALL=/usr/src/linux-source-6.1.tar.xz
# Part of the cache key: raise it when build() changes what it makes.
RECIPE=1

log() { echo "debug-kernel: $*" >&2; }
die() { echo "debug-kernel: error: $*" >&2; exit 1; }

src_version() {
	dpkg-query -W -f='${Version}' "$SRC_PKG" 2>/dev/null ||
		die "$SRC_PKG is not installed: run 'make deps' (scripts/deps.sh kernel)"
}

cache_key() {
	{
		echo "recipe $RECIPE $SRC_PKG $(src_version)"
		cat "${FRAGS[@]}"
	} | sha256sum | cut -c1-16
}

# Every CONFIG_ line of the fragments, exactly as written, in the .config
# ("# CONFIG_X is not set" lines too).
verify_config() { # verify_config <.config>
	local cfg=$1 f name line bad=0
	for f in "${FRAGS[@]}"; do
		name=${f##*/}
		while IFS= read -r line; do
			case $line in
			CONFIG_*=* | "# CONFIG_"*" is not set") ;;
			*) continue ;;
			esac
			grep -qxF -- "$line" "$cfg" && continue
			local opt=${line#\# }
			opt=${opt%%[= ]*}
			log "$name: '$line' did not stick, .config has: $(grep -E "^$opt=|^# $opt is not set" "$cfg" || echo nothing)"
			bad=1
		done <"$f"
	done
	[ $bad -eq 0 ] || die "the configuration misses options of the fragments (a dependency is off)"
}

build() { # build <final dir>
	local final=$1 tmp t0
	t0=$(date +%s)
	tmp=$(mktemp -d "$CACHE/tmp.XXXXXX")
	log "building $SRC_PKG $(src_version) in $tmp (make -j$JOBS, this takes a while)"
	mkdir -p "$tmp/src" "$tmp/build" "$tmp/root/boot"
	tar -xJf "$TARBALL" -C "$tmp/src" --strip-components=1
	local mk=(make -C "$tmp/src" O="$tmp/build")
	if ! {
		"${mk[@]}" -s tinyconfig &&
			(cd "$tmp/build" && "$tmp/src/scripts/kconfig/merge_config.sh" -m .config "${FRAGS[@]}") &&
			"${mk[@]}" -s olddefconfig
	} >"$tmp/config.log" 2>&1; then
		cat "$tmp/config.log" >&2
		die "configuring the kernel failed"
	fi
	verify_config "$tmp/build/.config"
	"${mk[@]}" -j"$JOBS" bzImage modules >"$tmp/build.log" 2>&1 || {
		tail -n 40 "$tmp/build.log" >&2
		die "kernel build failed (log: $tmp/build.log)"
	}
	"${mk[@]}" -s INSTALL_MOD_PATH="$tmp/root" modules_install >&2
	local kver
	kver=$(cat "$tmp/build/include/config/kernel.release")
	cp "$tmp/build/arch/x86/boot/bzImage" "$tmp/root/boot/vmlinuz-$kver"
	cp "$tmp/build/.config" "$tmp/root/boot/config-$kver"
	# The paths that name the temporary directory: the object tree's Makefile
	# (it includes the source's), its source link and the module tree's
	# build/source links. Nothing else in the object tree is read when
	# out-of-tree modules are built against it.
	sed -i "s|$tmp/|$final/|g" "$tmp/build/Makefile"
	ln -sfn ../src "$tmp/build/source"
	local md=$tmp/root/lib/modules/$kver
	rm -f "$md/build" "$md/source"
	ln -s ../../../../build "$md/build"
	ln -s ../../../../src "$md/source"
	echo "$kver" >"$tmp/kver"
	echo "$(($(date +%s) - t0))" >"$tmp/build.seconds"
	rm -rf "$final"
	mv "$tmp" "$final"
	log "built $kver in $(cat "$final/build.seconds") s: $final"
}

print_paths() { # print_paths <cache dir of a complete build>
	local dir=$1 kver
	kver=$(cat "$dir/kver")
	echo "KVER_debug=$kver"
	echo "VMLINUZ_debug=$dir/root/boot/vmlinuz-$kver"
	echo "MODDIR_debug=$dir/root/lib/modules/$kver"
	echo "KDIR_debug=$dir/build"
}

main() {
	[ -f "$TARBALL" ] || die "$TARBALL missing: run 'make deps' (scripts/deps.sh kernel)"
	local key
	key=$(cache_key)
	if [ "${1:-}" = key ]; then
		echo "$key"
		return 0
	fi
	if [ "${1:-}" = cached ]; then
		[ -f "$CACHE/$key/kver" ] || return 3
		print_paths "$CACHE/$key"
		return 0
	fi
	local tool
	for tool in gcc make flex bison bc perl depmod; do
		command -v "$tool" >/dev/null || die "$tool is missing: run 'make deps' (scripts/deps.sh debugkernel)"
	done
	[ -f /usr/include/libelf.h ] || die "libelf.h is missing: run 'make deps' (scripts/deps.sh debugkernel)"
	mkdir -p "$CACHE"
	exec 9>"$CACHE/.lock"
	flock 9
	local dir=$CACHE/$key
	# Only complete builds are renamed into place; an interrupted one leaves a
	# tmp.* directory behind, removed here.
	rm -rf "$CACHE"/tmp.*
	[ -f "$dir/kver" ] || build "$dir"
	print_paths "$dir"
}

main "$@"

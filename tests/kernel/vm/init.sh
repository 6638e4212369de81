#!/bin/busybox sh
# SPDX-License-Identifier: MIT
# /init of the test initramfs: reach the host's root over 9p, run the guest
# tests in it, power off. /tilt.env and /modules* are written by run.sh.
/bin/busybox --install -s /bin
export PATH=/bin

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

. /tilt.env

fail() {
	echo "init: FATAL: $*"
	poweroff -f
}

for m in $(cat /modules.order); do
	insmod "/modules/$m" || fail "insmod $m"
done

P9=trans=virtio,version=9p2000.L,msize=262144
mount -t 9p -o "$P9,ro" hostroot /newroot || fail "mount of the host root"
mount -t proc proc /newroot/proc
mount -t sysfs sysfs /newroot/sys
mount -t devtmpfs devtmpfs /newroot/dev
# What udev would add: bash's process substitution needs /dev/fd.
ln -sf /proc/self/fd /newroot/dev/fd
ln -sf /proc/self/fd/0 /newroot/dev/stdin
ln -sf /proc/self/fd/1 /newroot/dev/stdout
ln -sf /proc/self/fd/2 /newroot/dev/stderr
mount -t debugfs debugfs /newroot/sys/kernel/debug
mount -t tmpfs -o mode=1777 tmpfs /newroot/tmp
mount -t tmpfs -o mode=0755 tmpfs /newroot/run
[ -d /newroot/dev/shm ] && mount -t tmpfs tmpfs /newroot/dev/shm
# A checkout under /tmp or /run (CI clones anywhere) is hidden by the tmpfs
# above, and a root that is not the host's (arm64) has none: run.sh shares
# it on its own and it goes back at the same path.
case "${TILT_SHARE_CHECKOUT:-0}:$TILT_ROOT" in
1:* | *:/tmp/* | *:/run/*)
	mkdir -p "/newroot$TILT_ROOT"
	mount -t 9p -o "$P9,ro" checkout "/newroot$TILT_ROOT" || fail "mount of the checkout"
	;;
esac
mount -t 9p -o "$P9,rw" results "/newroot$TILT_RESULTS" || fail "mount of the results share"

chroot /newroot /usr/bin/env -i \
	PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
	HOME=/tmp TMPDIR=/tmp LANG=C.UTF-8 \
	TILT_ROOT="$TILT_ROOT" TILT_KVER="$TILT_KVER" TILT_OUT="$TILT_OUT" \
	TILT_TOOLS="$TILT_TOOLS" TILT_RESULTS="$TILT_RESULTS" \
	TILT_EXTRA_SUITES="${TILT_EXTRA_SUITES:-}" \
	TILT_GUEST_SUITES="$TILT_GUEST_SUITES" TILT_BUILD="$TILT_BUILD" \
	TILT_CONSOLE_RESULTS="${TILT_CONSOLE_RESULTS:-}" \
	TILT_SUITE_TIMEOUT="${TILT_SUITE_TIMEOUT:-}" \
	TILT_GUEST_SUITE_DIR="${TILT_GUEST_SUITE_DIR:-}" \
	/bin/bash "$TILT_ROOT/tests/kernel/guest/run-guest.sh" "$TILT_MODDIR"
echo "init: guest runner exited with $?"
sync
umount "/newroot$TILT_RESULTS"
poweroff -f

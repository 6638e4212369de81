#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make test-kernel-arm64: the driver on Debian's arm64 6.1 kernel under
# qemu-system-aarch64 (-M virt, software emulation), probed from a device
# tree as on a board. QEMU's own virt tree gets the emulator and the sensor
# from adxc150x-emul.dtso (fdtoverlay, offline: the kernel has no
# CONFIG_OF_OVERLAY), the emulator is the platform driver of that node and
# the driver probes through its of_match_table.
#
# Three boots, each with its own tree:
#   main   the overlay as it is: the driver's guest suites
#          (tests/kernel/guest/suites/[0-6]*), tiltd end to end as root
#          (70-tiltd) and unprivileged as installed (72-unprivileged) with
#          the cross-built tiltd and tiltctl of build-arm64/, then
#          suites/65-devicetree.sh
#   alt    another label and mount-matrix and a falling-edge DRDY (fdtput):
#          65-devicetree checks sysfs and the chip follow the tree
#   noirq  no interrupts property: the probe fails and says why
#
# The guest's root is an arm64 Debian root unpacked (never installed) from
# the machine's own apt sources into the cache, shared over 9p like the x86
# harness shares the host's (tests/kernel/vm/init.sh runs in both).
#
# usage: tests/kernel/arm64/run.sh [--prepare]   --prepare: only download and
# unpack the guest's root and kernel into the cache, boot nothing.
#
# Environment: TILT_ARM64_OUT (default build/kernel-arm64), TILT_ARM64_CACHE
# (default /var/cache/tilt/arm64), TILT_VM_TIMEOUT (s per boot, 2400: a bound
# against a hang, not a speed target), TILT_ARM64_VARIANTS ("main alt noirq"),
# TILT_GUEST_SUITES (the main boot's glob, default '@([0-6]*|70-*|72-*)').
set -uo pipefail

START=$(date +%s)
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
HERE=$ROOT/tests/kernel/arm64
OUT_BASE=${TILT_ARM64_OUT:-$ROOT/build/kernel-arm64}
CACHE=${TILT_ARM64_CACHE:-/var/cache/tilt/arm64}
TIMEOUT=${TILT_VM_TIMEOUT:-2400}
VARIANTS=${TILT_ARM64_VARIANTS:-main alt noirq}
CROSS=aarch64-linux-gnu-
# The machine the tree is dumped for and booted on: the same options both times.
MACHINE=(-M virt -cpu cortex-a57 -m 512 -smp 1)

say() { echo "test-kernel-arm64: $*"; }
die() {
	echo "test-kernel-arm64: error: $*" >&2
	echo "test-kernel-arm64: wall time $(($(date +%s) - START)) s" >&2
	exit 1
}

for tool in qemu-system-aarch64 "${CROSS}gcc" "${CROSS}gcc-12" dtc fdtoverlay fdtput \
	cpio gzip make modprobe depmod timeout apt-get dpkg-deb flock; do
	command -v "$tool" >/dev/null || die "$tool is missing: run 'bash scripts/deps.sh kernel arm64'"
done

# The guest sees the checkout (over 9p) and its own root, nothing else of the
# host: the modules, tools and results must be under the checkout.
case $OUT_BASE in
"$ROOT"/*) ;;
*) die "TILT_ARM64_OUT=$OUT_BASE is outside the checkout $ROOT, which is all the guest sees" ;;
esac
mkdir -p "$OUT_BASE" "$CACHE"
exec 8>"$OUT_BASE/.lock"
if ! flock -n 8; then
	say "waiting for the other run using $OUT_BASE"
	flock 8
fi

# The 6.1 ABI of the machine's own amd64 headers, which scripts/cross.sh
# builds the arm64 modules for.
eval "$(bash "$ROOT/scripts/kernels.sh" versions)" || die "scripts/kernels.sh failed"
KVER=${KVER_61%-amd64}-arm64
PKGVER=$(dpkg-query -W -f='${Version}' "linux-headers-$KVER_61") ||
	die "linux-headers-$KVER_61 not installed"

# ---- arm64 packages: a private apt configuration over the machine's sources ----

APT=(-o APT::Architecture=arm64 -o APT::Architectures::=arm64
	-o "Dir::State=$CACHE/apt/state" -o "Dir::State::Lists=$CACHE/apt/lists"
	-o "Dir::State::status=$CACHE/apt/state/status" -o "Dir::Cache=$CACHE/apt/cache"
	-o APT::Sandbox::User=root -o Debug::NoLocking=1)
# What the guest's userspace needs: bash and coreutils for the suites, kmod,
# libiio-utils (iio_info, iio_attr, iio_readdev), util-linux (dmesg, mountpoint,
# setpriv, unshare); for tiltd end to end (70-tiltd, 72-unprivileged): the
# libraries the cross-built tiltd and tiltctl link (ARM64_RUNTIME), dbus-daemon,
# iiod and iproute2 (its loopback), udev and systemd (udevd, udevadm, busctl),
# gpiod (gpiodetect), libc-bin (getent), base-passwd (/etc/passwd, /etc/group).
ARM64_RUNTIME="libstdc++6 libsystemd0 libgpiod2 libinih1 zlib1g libiio0"
ROOT_PKGS="bash dash coreutils grep sed mawk findutils procps util-linux kmod libiio-utils
$ARM64_RUNTIME dbus-daemon iiod iproute2 udev systemd gpiod libc-bin base-passwd"

exec 9>"$CACHE/.lock"
flock 9
mkdir -p "$CACHE/apt/lists/partial" "$CACHE/apt/cache/archives/partial" "$CACHE/apt/state"
touch "$CACHE/apt/state/status"
stamp=$CACHE/apt/lists/.updated
if [ ! -f "$stamp" ] || [ $(($(date +%s) - $(stat -c %Y "$stamp"))) -ge 86400 ]; then
	say "refreshing the arm64 package index"
	if apt-get -qq "${APT[@]}" update >&2; then
		touch "$stamp"
	elif [ -f "$stamp" ]; then
		say "warning: refresh failed, using the cached arm64 index"
	else
		die "cannot fetch the arm64 package index"
	fi
fi

# The kernel image, unpacked with its module tree into the guest's root
# (/opt/kernel), once per version.
ROOTFS=$CACHE/root-$PKGVER
if [ ! -f "$ROOTFS/.done" ] || [ "$(cat "$ROOTFS/.done")" != "$ROOT_PKGS" ]; then
	say "preparing the arm64 root for $KVER ($PKGVER)"
	rm -rf "$ROOTFS" "$CACHE/debs"
	mkdir -p "$CACHE/debs" "$ROOTFS/opt/kernel" "$ROOTFS/usr/bin" "$ROOTFS/usr/sbin" "$ROOTFS/usr/lib"
	# Merged /usr, as an installed Debian 12 root is (the suites name
	# /usr/bin/udevadm, which udev ships as /bin/udevadm).
	ln -s usr/bin "$ROOTFS/bin"
	ln -s usr/sbin "$ROOTFS/sbin"
	ln -s usr/lib "$ROOTFS/lib"
	(cd "$CACHE/debs" && apt-get -qq "${APT[@]}" download \
		"linux-image-$KVER=$PKGVER" busybox-static >&2) ||
		die "download of the arm64 kernel $PKGVER failed"
	# shellcheck disable=SC2086 # ROOT_PKGS is a list of package names
	apt-get -y -qq "${APT[@]}" --no-install-recommends install -d $ROOT_PKGS >&2 ||
		die "download of the arm64 root packages failed"
	# shellcheck disable=SC2086 # the same list
	for pkg in $(apt-get -s -qq "${APT[@]}" --no-install-recommends install $ROOT_PKGS |
		awk '$1 == "Inst" { print $2 "_" $3 }' | tr -d '()'); do
		name=${pkg%%_*} ver=${pkg#*_}
		deb=$(find "$CACHE/apt/cache/archives" -maxdepth 1 -name "${name}_${ver//:/%3a}_*.deb" | head -n1)
		[ -n "$deb" ] || die "no .deb for $name $ver"
		dpkg-deb --fsys-tarfile "$deb" | tar -C "$ROOTFS" -xf - --keep-directory-symlink ||
			die "unpacking $deb failed"
	done
	dpkg-deb -x "$CACHE/debs/linux-image-${KVER}_${PKGVER//:/%3a}_arm64.deb" "$ROOTFS/opt/kernel"
	depmod -b "$ROOTFS/opt/kernel" "$KVER"
	# What the packages' maintainer scripts would have made.
	[ -e "$ROOTFS/bin/sh" ] || ln -s dash "$ROOTFS/bin/sh"
	[ -e "$ROOTFS/usr/bin/awk" ] || ln -s mawk "$ROOTFS/usr/bin/awk"
	for f in passwd group; do
		[ -e "$ROOTFS/etc/$f" ] || cp "$ROOTFS/usr/share/base-passwd/$f.master" "$ROOTFS/etc/$f"
	done
	mkdir -p "$ROOTFS"/{proc,sys,dev,tmp,run,root}
	echo "$ROOT_PKGS" >"$ROOTFS/.done"
fi
BUSYBOX_DEB=$(find "$CACHE/debs" -maxdepth 1 -name 'busybox-static_*_arm64.deb' | head -n1)
[ -n "$BUSYBOX_DEB" ] || die "no arm64 busybox-static in $CACHE/debs"
IMAGE=$ROOTFS/opt/kernel/boot/vmlinuz-$KVER
MODDIR=/opt/kernel/lib/modules/$KVER
flock -u 9
# --prepare: only the root and the kernel (make test fetches them early).
if [ "${1:-}" = --prepare ]; then
	say "root for $KVER ready in $ROOTFS"
	exit 0
fi

# The checkout's path must exist in the guest's root to be mounted there.
mkdir -p "$ROOTFS$ROOT"

# ---- modules, tools, initramfs -------------------------------------------------

OUT=$OUT_BASE/$KVER
mkdir -p "$OUT"
# scripts/cross.sh: the arm64 headers of the same ABI, W=1 clean builds, in
# MODS/driver and MODS/emulator (the layout the guest library expects of
# TILT_OUT), under the checkout so that the guest sees them.
say "building the driver and the emulator for $KVER (scripts/cross.sh)"
MODS=$(TILT_CROSS_OUT="$OUT_BASE/modules" bash "$ROOT/scripts/cross.sh" modules 6.1) ||
	die "scripts/cross.sh modules 6.1 failed"
for ko in "$MODS/driver/adxc1500.ko" "$MODS/emulator/adxc150x_emul.ko"; do
	vm=$(modinfo -F vermagic "$ko" 2>/dev/null)
	[ "${vm%% *}" = "$KVER" ] || die "$ko is built for '${vm%% *}', the guest runs $KVER"
done
# tiltd and tiltctl for 70-tiltd and 72-unprivileged: make test-kernel-arm64
# cross-builds them (make cross-userspace CROSS_TARGETS="tiltd tiltctl").
for b in tiltd tiltctl; do
	readelf -h "$ROOT/build-arm64/bin/$b" 2>/dev/null | grep -q 'Machine:.*AArch64' ||
		die "no arm64 $b in build-arm64/bin (make cross-userspace CROSS_TARGETS=\"tiltd tiltctl\")"
done
mkdir -p "$OUT/tools"
"${CROSS}gcc" -O2 -Wall -Wextra -Werror -o "$OUT/tools/capture-check" \
	"$ROOT/tests/kernel/guest/capture-check.c" -lm ||
	die "building tests/kernel/guest/capture-check.c for arm64 failed"

# The initramfs: arm64 busybox, the x86 harness's /init, the modules /init
# loads before the 9p root (and the fixed regulator the tree's vdd-supply
# names, a module on Debian's arm64 kernel).
ir=$OUT/initramfs
rm -rf "$ir"
mkdir -p "$ir/bin" "$ir/proc" "$ir/sys" "$ir/dev" "$ir/newroot" "$ir/modules"
bb=$(mktemp -d "$OUT/bb.XXXXXX")
dpkg-deb -x "$BUSYBOX_DEB" "$bb"
cp "$bb/bin/busybox" "$ir/bin/busybox"
rm -rf "$bb"
install -m 0755 "$ROOT/tests/kernel/vm/init.sh" "$ir/init"
: >"$ir/modules.order"
declare -A seen=()
# (drivers/regulator/fixed.ko: CONFIG_REGULATOR_FIXED_VOLTAGE=m)
for m in virtio_pci 9pnet_virtio 9p fixed; do
	while read -r line; do
		case $line in insmod\ *) ;; *) continue ;; esac
		f=${line#insmod }
		f=${f%% *}
		n=$(basename "$f")
		n=${n%.xz}
		[ -n "${seen[$n]:-}" ] && continue
		seen[$n]=1
		case $f in
		*.xz) xz -dc "$f" >"$ir/modules/$n" ;;
		*) cp "$f" "$ir/modules/$n" ;;
		esac
		echo "$n" >>"$ir/modules.order"
	done < <(modprobe -d "$ROOTFS/opt/kernel" -S "$KVER" --show-depends "$m")
done
[ -s "$ir/modules.order" ] || die "no initramfs modules found in $ROOTFS/opt/kernel"

# ---- device trees ------------------------------------------------------------

DT=$OUT/dt
mkdir -p "$DT"
qemu-system-aarch64 "${MACHINE[@]}" -machine "dumpdtb=$DT/virt.dtb" -nographic -nic none \
	>"$DT/dumpdtb.log" 2>&1 || die "qemu could not dump its virt tree: $(tail -n 2 "$DT/dumpdtb.log")"
dtc -@ -q -I dts -O dtb -o "$DT/adxc150x-emul.dtbo" "$HERE/adxc150x-emul.dtso" ||
	die "the overlay does not compile"
fdtoverlay -i "$DT/virt.dtb" -o "$DT/main.dtb" "$DT/adxc150x-emul.dtbo" ||
	die "fdtoverlay failed"
IMU=/adxc150x-emul/imu@0
cp "$DT/main.dtb" "$DT/alt.dtb"
fdtput -t s "$DT/alt.dtb" "$IMU" label "chassis-rear"
fdtput -t s "$DT/alt.dtb" -- "$IMU" mount-matrix 0 1 0 -1 0 0 0 0 1
fdtput -t i "$DT/alt.dtb" "$IMU" interrupts 0 2 # IRQ_TYPE_EDGE_FALLING
cp "$DT/main.dtb" "$DT/noirq.dtb"
fdtput -d "$DT/noirq.dtb" "$IMU" interrupts
fdtput -d "$DT/noirq.dtb" "$IMU" interrupt-parent

# ---- boots -------------------------------------------------------------------

prepare() { # prepare <variant>
	local v=$1 res=$OUT/results-$1 suites
	rm -rf "$res"
	mkdir -p "$res"
	suites=65-devicetree
	[ "$v" = main ] && suites=${TILT_GUEST_SUITES:-@([0-6]*|70-*|72-*)}
	{
		echo "TILT_ROOT='$ROOT'"
		echo "TILT_KVER='$KVER'"
		echo "TILT_MODDIR='$MODDIR'"
		echo "TILT_OUT='$MODS'"
		echo "TILT_TOOLS='$OUT/tools'"
		echo "TILT_RESULTS='$res'"
		echo "TILT_GUEST_SUITES='$suites'"
		echo "TILT_EXTRA_SUITES='$HERE/suites'"
		echo "TILT_SHARE_CHECKOUT=1"
		echo "TILT_BUILD='$ROOT/build-arm64'"
		# 60-lifecycle: 10 unbind/bind and reload cycles here (the 50-cycle
		# soak runs on both x86 kernels; this boot is about the tree).
		echo "TILT_LIFECYCLE_CYCLES='${TILT_LIFECYCLE_CYCLES:-10}'"
	} >"$ir/tilt.env"
	(cd "$ir" && find . -print0 | cpio --null -o -H newc --quiet | gzip -1) >"$OUT/initrd-$v.gz"
}

boot() { # boot <variant>
	local v=$1 res=$OUT/results-$1 t0
	t0=$(date +%s)
	# As the x86 harness (tests/kernel/vm/run.sh): warnings on the console,
	# a soft-lockup threshold a starved vCPU does not trip. tilt_dt names the
	# tree for 65-devicetree.sh.
	timeout --foreground -k 5 "$TIMEOUT" qemu-system-aarch64 "${MACHINE[@]}" \
		-nographic -no-reboot -nic none \
		-kernel "$IMAGE" -initrd "$OUT/initrd-$v.gz" -dtb "$DT/$v.dtb" \
		-append "console=ttyAMA0 quiet loglevel=5 panic=-1 watchdog_thresh=60 tilt_dt=$v" \
		-virtfs "local,path=$ROOTFS,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap" \
		-virtfs "local,path=$ROOT,mount_tag=checkout,security_model=none,readonly=on,multidevs=remap" \
		-virtfs "local,path=$res,mount_tag=results,security_model=none" \
		</dev/null >"$OUT/console-$v.log" 2>&1
	echo $? >"$OUT/qemu-$v.rc"
	echo $(($(date +%s) - t0)) >"$OUT/boot-$v.seconds"
}

# Kernel log lines that mean the kernel itself went wrong (as tests/kernel/vm/run.sh).
BAD_LOG='WARNING:|BUG:|Oops|possible circular locking|possible recursive locking|INFO: task|general protection fault|Call Trace|Kernel panic|UBSAN:|kernel BUG|refcount_t:|list_add corruption|list_del corruption|scheduling while atomic|sleeping function called from invalid context|Internal error:|Unable to handle kernel'

TOTAL_PASS=0
TOTAL_FAIL=0
SUMMARY=()
judge() { # judge <variant>
	local v=$1 res=$OUT/results-$1 reasons=() pass=0 nfail=0 rc bad
	rc=$(cat "$OUT/qemu-$v.rc")
	{ [ "$rc" = 124 ] || [ "$rc" = 137 ]; } && reasons+=("VM timed out after ${TIMEOUT} s")
	if [ ! -s "$res/result.txt" ]; then
		reasons+=("no result file from the guest")
		say "[$v] last console lines:"
		tail -n 40 "$OUT/console-$v.log" | sed "s/^/  [$v] /"
	else
		grep -E '^not ok' "$res/result.txt" | sed "s/^/  [$v] /"
		pass=$(grep -c '^ok ' "$res/result.txt")
		nfail=$(grep -c '^not ok' "$res/result.txt")
		grep -qE '^[0-9]+ passed, [0-9]+ failed$' "$res/result.txt" ||
			reasons+=("guest did not finish (no summary line)")
		[ "$nfail" -eq 0 ] || reasons+=("$nfail guest checks failed")
		[ "$pass" -gt 0 ] || reasons+=("no guest check passed")
	fi
	[ -s "$res/dmesg.txt" ] || reasons+=("no kernel log from the guest")
	bad=$(cat "$res/dmesg.txt" "$OUT/console-$v.log" 2>/dev/null | tr -d '\r' |
		grep -aE '^\[ *[0-9]+\.[0-9]+\]' | grep -aE "$BAD_LOG" | sort -u)
	if [ -n "$bad" ]; then
		reasons+=("kernel log reports problems")
		say "[$v] offending kernel log lines:"
		echo "$bad" | head -n 40 | sed "s/^/  [$v] /"
	fi
	if [ -s "$res/result.txt" ]; then
		grep -aE '^# (20-rates|30-capture)\[.*(IRQ latency|chip period)' "$res/result.txt" |
			sed "s/^# /  [$v] timing (not asserted): /"
	fi
	TOTAL_PASS=$((TOTAL_PASS + pass))
	TOTAL_FAIL=$((TOTAL_FAIL + nfail))
	local verdict=PASS why=""
	if [ ${#reasons[@]} -gt 0 ]; then
		verdict=FAIL
		[ "$nfail" -gt 0 ] || TOTAL_FAIL=$((TOTAL_FAIL + 1))
		why=" ($(IFS=';'; echo "${reasons[*]}" | sed 's/;/; /g'))"
	fi
	SUMMARY+=("$verdict $KVER [$v tree]: $pass passed, $nfail failed, boot $(cat "$OUT/boot-$v.seconds") s$why")
	[ "$verdict" = PASS ]
}

read -r LOAD0 _ </proc/loadavg
# One guest at a time: the main boot is the long one, and two vCPUs beside
# the main one would only share the same two cores.
for v in $VARIANTS; do
	[ -f "$DT/$v.dtb" ] || die "unknown variant '$v' (main alt noirq)"
	prepare "$v"
	say "booting $KVER with the $v tree"
	boot "$v" &
	bootpid=$!
	# Progress: each suite's start and end, every failed check.
	shown=0
	while kill -0 "$bootpid" 2>/dev/null; do
		sleep 5
		res=$OUT/results-$v/result.txt
		[ -f "$res" ] || continue
		n=0
		while IFS= read -r line; do
			n=$((n + 1))
			[ "$n" -gt "$shown" ] || continue
			case $line in
			"# "*": start" | "# "*": took "* | "not ok "*) say "[$v] ${line#\# }" ;;
			esac
		done <"$res"
		shown=$n
	done
	wait "$bootpid"
done

status=0
for v in $VARIANTS; do
	judge "$v" || status=1
done
for s in "${SUMMARY[@]}"; do
	say "$s"
done
say "logs in $OUT/{console-*.log,results-*/}"
read -r LOAD1 _ </proc/loadavg
say "host load average at start $LOAD0, at end $LOAD1 ($(nproc) cores)"
say "$TOTAL_PASS passed, $TOTAL_FAIL failed"
say "wall time $(($(date +%s) - START)) s"
exit $status

#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make test-kernel: build the driver and the chip emulator for Debian's 6.1 and
# 6.12 kernels, boot each kernel under QEMU with the host's root as the guest's
# (read-only, 9p), run tests/kernel/guest/run-guest.sh inside, and judge the
# guest's results and kernel log.
#
# Environment: TILT_KERNEL_OUT (output dir, default build/kernel; one run at a
# time per dir), TILT_KERNELS="61 612" (which to run), TILT_VM_TIMEOUT (s per
# boot, default 2400: a bound against a hung guest, not a speed target),
# TILT_VM_PARALLEL=0 (boot one after the other), TILT_GUEST_SUITES (glob of
# suite names to run, default all), TILT_SUITE_TIMEOUT (s per guest suite,
# default 1200), TILT_GUEST_SUITE_DIR (the guest runs the *.sh there instead of
# tests/kernel/guest/suites: make bench's tests/kernel/guest/bench).
#
# TILT_KERNELS=debug (make test-kernel-debug): the kernel of
# scripts/debug-kernel.sh instead, 6.1 with KASAN, lockdep, kmemleak and the
# object debugging (tests/kernel/debug/*.config), built once per machine; the
# judge also fails on the reports of those (BAD_LOG_DEBUG).
#
# The kernels boot in parallel by default. Nothing the guests assert depends on
# how much CPU they get (the capture checks judge the driver against the
# emulator's own record, not against the clock), so the only question is wall
# time: two single-vCPU guests on two cores finish together, and beside a
# CPU-bound process two guests get a larger share of the machine than one.
set -uo pipefail

START=$(date +%s)
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
VM_DIR=$ROOT/tests/kernel/vm
OUT_BASE=${TILT_KERNEL_OUT:-$ROOT/build/kernel}
TIMEOUT=${TILT_VM_TIMEOUT:-2400}
KERNELS=${TILT_KERNELS:-61 612}

say() { echo "test-kernel: $*"; }
die() {
	echo "test-kernel: error: $*" >&2
	echo "test-kernel: wall time $(($(date +%s) - START)) s" >&2
	exit 1
}

for tool in qemu-system-x86_64 cpio gzip xz gcc make modprobe depmod timeout; do
	command -v "$tool" >/dev/null || die "$tool is missing: run 'make deps'"
done
BUSYBOX=/bin/busybox
[ -x "$BUSYBOX" ] && "$BUSYBOX" --list | grep -x insmod >/dev/null ||
	die "static busybox missing at $BUSYBOX: run 'make deps' (busybox-static)"
dpkg-query -W -f='${db:Status-Status}' busybox-static 2>/dev/null | grep -qx installed ||
	die "$BUSYBOX is not the static busybox the initramfs needs: run 'make deps' (busybox-static)"

mkdir -p "$OUT_BASE"
# Absolute: the guest mounts its results share at this path under its root.
OUT_BASE=$(cd "$OUT_BASE" && pwd)
exec 8>"$OUT_BASE/.lock"
if ! flock -n 8; then
	say "waiting for the other test-kernel run using $OUT_BASE"
	flock 8
fi

if [ "$KERNELS" != debug ]; then
	KV=$(bash "$ROOT/scripts/kernels.sh" headers images) || die "scripts/kernels.sh failed"
	eval "$KV"
fi
case " $KERNELS " in
*" debug "*)
	KV=$(bash "$ROOT/scripts/debug-kernel.sh") || die "scripts/debug-kernel.sh failed"
	eval "$KV"
	;;
esac

# Sources are copied per kernel, so the two Kbuild runs never share objects.
# Output: make's log; returns make's status.
build_module() { # build_module <src> <dst> <kdir> <log>
	local src=$1 dst=$2 kdir=$3 log=$4
	rm -rf "$dst"
	mkdir -p "$dst"
	[ -f "$src/Makefile" ] || [ -f "$src/Kbuild" ] || {
		echo "no Makefile/Kbuild in $src" >"$log"
		return 1
	}
	cp -a "$src/." "$dst/"
	# Objects of a developer's in-tree build must not leak in (and their
	# Makefile's clean may touch more than this copy).
	find "$dst" \( -name '*.o' -o -name '*.ko' -o -name '*.mod' -o -name '*.mod.c' \
		-o -name '.*.cmd' -o -name Module.symvers -o -name modules.order \) -delete
	make -C "$dst" KDIR="$kdir" >"$log" 2>&1
}

# The modules /init loads before it can reach the host root, in dependency order,
# decompressed for busybox insmod.
initramfs_modules() { # initramfs_modules <imagebase> <kver> <dir>
	local base=$1 kver=$2 dir=$3 m line f n
	local -A seen=()
	mkdir -p "$dir/modules"
	: >"$dir/modules.order"
	for m in virtio_pci 9pnet_virtio 9p; do
		while read -r line; do
			case $line in
			insmod\ *) ;;
			*) continue ;; # "builtin X": nothing to load
			esac
			f=${line#insmod }
			f=${f%% *}
			n=$(basename "$f")
			n=${n%.xz}
			[ -n "${seen[$n]:-}" ] && continue
			seen[$n]=1
			case $f in
			*.xz) xz -dc "$f" >"$dir/modules/$n" ;;
			*) cp "$f" "$dir/modules/$n" ;;
			esac
			echo "$n" >>"$dir/modules.order"
		done < <(modprobe -d "$base" -S "$kver" --show-depends "$m")
	done
}

# Prepare everything one kernel's boot needs under $OUT_BASE/<kver>.
prepare() { # prepare <tag>
	local tag=$1
	local kver_var=KVER_$tag moddir_var=MODDIR_$tag kdir_var=KDIR_$tag
	local kver=${!kver_var} moddir=${!moddir_var}
	local out=$OUT_BASE/$kver kdir=${!kdir_var:-/lib/modules/$kver/build}
	local base=${moddir%/lib/modules/*}
	mkdir -p "$out"
	rm -rf "$out/results" "$out/initramfs"
	mkdir -p "$out/results" "$out/initramfs"

	local st=ok
	build_module "$ROOT/driver" "$out/driver" "$kdir" "$out/driver-build.log" || st=failed
	echo "$st" >"$out/driver-build.status"
	st=ok
	build_module "$ROOT/tests/kernel/emulator" "$out/emulator" "$kdir" "$out/emulator-build.log" || st=failed
	echo "$st" >"$out/emulator-build.status"

	local ir=$out/initramfs
	mkdir -p "$ir/bin" "$ir/proc" "$ir/sys" "$ir/dev" "$ir/newroot"
	cp "$BUSYBOX" "$ir/bin/busybox"
	install -m 0755 "$VM_DIR/init.sh" "$ir/init"
	initramfs_modules "$base" "$kver" "$ir"
	{
		echo "TILT_ROOT='$ROOT'"
		echo "TILT_KVER='$kver'"
		echo "TILT_MODDIR='$moddir'"
		echo "TILT_OUT='$out'"
		echo "TILT_TOOLS='$OUT_BASE/tools'"
		echo "TILT_RESULTS='$out/results'"
		echo "TILT_GUEST_SUITES='${TILT_GUEST_SUITES:-*}'"
		echo "TILT_BUILD='${TILT_BUILD:-$ROOT/build}'"
		# Only when set: the guest's per-suite bound (run-guest.sh, 1200 s).
		[ -z "${TILT_SUITE_TIMEOUT:-}" ] || echo "TILT_SUITE_TIMEOUT='$TILT_SUITE_TIMEOUT'"
		[ -z "${TILT_GUEST_SUITE_DIR:-}" ] || echo "TILT_GUEST_SUITE_DIR='$TILT_GUEST_SUITE_DIR'"
		[ -z "${TILT_LIFECYCLE_CYCLES:-}" ] || echo "TILT_LIFECYCLE_CYCLES='$TILT_LIFECYCLE_CYCLES'"
		# merge_console below reads results from the serial console
		echo "TILT_CONSOLE_RESULTS=1"
	} >"$ir/tilt.env"
	(cd "$ir" && find . -print0 | cpio --null -o -H newc --quiet | gzip -1) >"$out/initrd.gz"
}

boot() { # boot <tag>
	local tag=$1
	local kver_var=KVER_$tag vmlinuz_var=VMLINUZ_$tag
	local kver=${!kver_var} vmlinuz=${!vmlinuz_var}
	local out=$OUT_BASE/$kver
	local t0
	t0=$(date +%s)
	# loglevel=5 after quiet: warnings reach the serial log too, so a guest that
	# dies before saving dmesg still leaves its oops behind. watchdog_thresh=60:
	# software emulation on a busy host starves the guest for tens of seconds,
	# which the default 20 s soft-lockup detector reports as a lockup.
	# no_timer_check: the boot-time check that the IO-APIC timer ticks counts
	# ticks in a busy loop; a starved vCPU misses them and the kernel panics
	# ("IO-APIC + timer doesn't work!", seen at a host load of 16).
	timeout --foreground -k 5 "$TIMEOUT" qemu-system-x86_64 \
		-m 512 -smp 1 -nographic -no-reboot -nic none \
		-kernel "$vmlinuz" -initrd "$out/initrd.gz" \
		-append "console=ttyS0 quiet loglevel=5 panic=-1 watchdog_thresh=60 no_timer_check" \
		-virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
		-virtfs "local,path=$ROOT,mount_tag=checkout,security_model=none,readonly=on,multidevs=remap" \
		-virtfs "local,path=$out/results,mount_tag=results,security_model=none" \
		</dev/null >"$out/console.log" 2>&1
	echo $? >"$out/qemu.rc"
	echo $(($(date +%s) - t0)) >"$out/boot.seconds"
}

# A suite that cannot use the 9p shares any more (after a system suspend, see
# suites/90-suspend.sh) reports on the serial console, each line prefixed
# "TILT-CONSOLE: ", between "begin" and "end", with its kernel log between
# "dmesg-begin" and "dmesg-end"; the guest never writes its summary then.
# This adds those lines to the result file and the kernel log, and the summary.
merge_console() { # merge_console <tag>
	local kv=KVER_$1
	local out=$OUT_BASE/${!kv}
	local res=$out/results con
	con=$(tr -d '\r' <"$out/console.log" 2>/dev/null | sed -n 's/^TILT-CONSOLE: //p')
	[ -n "$con" ] || return 0
	grep -qE '^[0-9]+ passed, [0-9]+ failed$' "$res/result.txt" 2>/dev/null &&
		sed -i -E '/^[0-9]+ passed, [0-9]+ failed$/d' "$res/result.txt"
	awk '/^dmesg-begin$/ { d = 1; next } /^dmesg-end$/ { d = 0; next }
		!d && /^(ok |not ok |# )/' <<<"$con" >>"$res/result.txt"
	awk '/^dmesg-begin$/ { d = 1; next } /^dmesg-end$/ { d = 0; next } d' <<<"$con" >>"$res/dmesg.txt"
	grep -qx end <<<"$con" ||
		echo "not ok - console: the suite reporting on the console did not finish" >>"$res/result.txt"
	echo "$(grep -c '^ok ' "$res/result.txt") passed, $(grep -c '^not ok ' "$res/result.txt") failed" >>"$res/result.txt"
}

# Kernel log lines that mean the kernel itself went wrong.
BAD_LOG='WARNING:|BUG:|Oops|possible circular locking|possible recursive locking|INFO: task|general protection fault|Call Trace|Kernel panic|UBSAN:|kernel BUG|refcount_t:|list_add corruption|list_del corruption|scheduling while atomic|sleeping function called from invalid context'
# The debug kernel's own reports, beyond what BAD_LOG catches already (KASAN's
# "BUG: KASAN:", lockdep's "WARNING: ..." headers, DEBUG_OBJECTS' warnings):
# run-guest.sh copies a kmemleak report into the kernel log.
BAD_LOG_DEBUG='KASAN|inconsistent lock state|possible circular locking|lockdep is turned off|unreferenced object|ODEBUG:|suspicious RCU usage|bad unlock balance|held lock freed|lock held when returning'

TOTAL_PASS=0
TOTAL_FAIL=0
SUMMARY=()

judge() { # judge <tag>
	local tag=$1
	local kver_var=KVER_$tag
	local kver=${!kver_var}
	local out=$OUT_BASE/$kver
	local res=$out/results
	local fail=0 pass=0 nfail=0 reasons=() line

	for part in driver emulator; do
		if [ "$(cat "$out/$part-build.status")" != ok ]; then
			reasons+=("$part build failed")
			say "[$kver] $part build failed:"
			tail -n 30 "$out/$part-build.log" | sed "s/^/  [$kver] /"
		fi
	done
	local rc
	rc=$(cat "$out/qemu.rc")
	[ "$rc" = 124 ] || [ "$rc" = 137 ] && reasons+=("VM timed out after ${TIMEOUT} s")
	if [ ! -s "$res/result.txt" ]; then
		reasons+=("no result file from the guest")
		say "[$kver] last console lines:"
		tail -n 40 "$out/console.log" | sed "s/^/  [$kver] /"
	else
		grep -E '^not ok' "$res/result.txt" | sed "s/^/  [$kver] /"
		pass=$(grep -c '^ok ' "$res/result.txt")
		nfail=$(grep -c '^not ok' "$res/result.txt")
		grep -qE '^[0-9]+ passed, [0-9]+ failed$' "$res/result.txt" ||
			reasons+=("guest did not finish (no summary line)")
		[ "$nfail" -eq 0 ] || reasons+=("$nfail guest checks failed")
		[ "$pass" -gt 0 ] || reasons+=("no guest check passed")
	fi
	[ -s "$res/dmesg.txt" ] || reasons+=("no kernel log from the guest")
	local bad bad_log=$BAD_LOG
	[ "$tag" != debug ] || bad_log="$BAD_LOG|$BAD_LOG_DEBUG"
	# Only kernel lines: the console also carries the guest's own output.
	bad=$(cat "$res/dmesg.txt" "$out/console.log" 2>/dev/null | tr -d '\r' |
		grep -aE '^\[ *[0-9]+\.[0-9]+\]' | grep -aE "$bad_log" | sort -u)
	if [ -n "$bad" ]; then
		reasons+=("kernel log reports problems")
		say "[$kver] offending kernel log lines:"
		echo "$bad" | head -n 40 | sed "s/^/  [$kver] /"
	fi

	# The host's share of the timing: printed, never asserted.
	if [ -s "$res/result.txt" ]; then
		grep -aE '^# (20-rates|30-capture)\[.*(IRQ latency|chip period)' "$res/result.txt" |
			sed "s/^# /  [$kver] timing (not asserted): /"
	fi
	TOTAL_PASS=$((TOTAL_PASS + pass))
	TOTAL_FAIL=$((TOTAL_FAIL + nfail))
	local verdict=PASS
	if [ ${#reasons[@]} -gt 0 ]; then
		verdict=FAIL
		fail=1
		# A harness-level failure counts once even when the checks passed.
		[ "$nfail" -gt 0 ] || TOTAL_FAIL=$((TOTAL_FAIL + 1))
	fi
	local why=""
	[ ${#reasons[@]} -eq 0 ] || why=" ($(IFS=';'; echo "${reasons[*]}" | sed 's/;/; /g'))"
	SUMMARY+=("$verdict $kver: $pass passed, $nfail failed, boot $(cat "$out/boot.seconds") s$why")
	return $fail
}

mkdir -p "$OUT_BASE/tools"
gcc -O2 -Wall -Wextra -Werror -o "$OUT_BASE/tools/capture-check" \
	"$ROOT/tests/kernel/guest/capture-check.c" -lm ||
	die "building tests/kernel/guest/capture-check.c failed"
gcc -O2 -Wall -Wextra -Werror -o "$OUT_BASE/tools/notify-listen" \
	"$ROOT/tests/kernel/guest/notify-listen.c" ||
	die "building tests/kernel/guest/notify-listen.c failed"

read -r LOAD0 _ </proc/loadavg

for tag in $KERNELS; do
	kv=KVER_$tag
	[ -n "${!kv:-}" ] || die "unknown kernel tag '$tag' (61, 612, debug)"
	say "preparing ${!kv}"
	prepare "$tag"
done

# Progress while the guests run: each suite's start and end, and every failed
# check, as the guests write them into their result files.
progress() { # progress TAG... (runs until killed)
	local -A seen=()
	local tag kv res line n parent=$$
	# Ends with the run, however the run ends.
	while kill -0 "$parent" 2>/dev/null; do
		for tag in "$@"; do
			kv=KVER_$tag
			res=$OUT_BASE/${!kv}/results/result.txt
			[ -f "$res" ] || continue
			n=0
			while IFS= read -r line; do
				n=$((n + 1))
				[ "$n" -gt "${seen[$tag]:-0}" ] || continue
				case $line in
				"# "*": start" | "# "*": took "* | "not ok "*)
					echo "test-kernel: [${!kv}] ${line#\# }" ;;
				esac
			done <"$res"
			seen[$tag]=$n
		done
		sleep 5
	done
}

progress $KERNELS 8>&- &
PROGRESS_PID=$!
trap 'kill "$PROGRESS_PID" 2>/dev/null' EXIT
if [ "${TILT_VM_PARALLEL:-1}" = 1 ]; then
	for tag in $KERNELS; do
		kv=KVER_$tag
		say "booting ${!kv}"
		boot "$tag" &
	done
	wait $(jobs -p | grep -vx "$PROGRESS_PID")
else
	for tag in $KERNELS; do
		kv=KVER_$tag
		say "booting ${!kv}"
		boot "$tag"
	done
fi
sleep 6 # the last progress lines
kill "$PROGRESS_PID" 2>/dev/null
wait "$PROGRESS_PID" 2>/dev/null

status=0
for tag in $KERNELS; do
	merge_console "$tag"
	judge "$tag" || status=1
done
for s in "${SUMMARY[@]}"; do
	say "$s"
done
say "logs in $OUT_BASE/<kver>/{console.log,results/}"
read -r LOAD1 _ </proc/loadavg
say "host load average at start $LOAD0, at end $LOAD1 ($(nproc) cores)"
say "$TOTAL_PASS passed, $TOTAL_FAIL failed"
say "wall time $(($(date +%s) - START)) s"
exit $status

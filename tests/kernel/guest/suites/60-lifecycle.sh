#!/bin/bash
# SPDX-License-Identifier: MIT
# Unbind/bind and module unload/reload, 50 times each, with the buffer running:
# no oops or warning (the harness reads the kernel log), no growing slab or
# module reference counts, a working device afterwards.
. "$(dirname "$0")/../lib.sh"

CYCLES=${TILT_LIFECYCLE_CYCLES:-50}
load_driver >/dev/null 2>&1
load_emul >/dev/null 2>&1
emul_defaults
CTX=1501
attach 1501 || { not_ok "probe" "no adxc1501"; exit 0; }
dev=$(iio_dev adxc1501)
echo 250 >"$dev/sampling_frequency"
spi=$(spi_dev_of "$dev")
drv=/sys/bus/spi/drivers/adxc1500
check "bound to $drv" test -e "$drv/$spi"

meminfo() { local v; v=$(kv_get /proc/meminfo "$1:"); echo "${v% kB}"; }
# On the debug kernel (make test-kernel-debug: kmemleak, and KASAN, whose
# quarantine holds freed objects in their slabs until the cache is shrunk)
# every cache is shrunk first, so Slab counts live objects there too.
settle() {
	local f
	if [ -e /sys/kernel/debug/kmemleak ]; then
		for f in /sys/kernel/slab/*/shrink; do echo 1 >"$f"; done 2>/dev/null
	fi
	echo 3 >/proc/sys/vm/drop_caches
	nap 0.5
}
slab0=$(settle; meminfo Slab)
ref_iio0=$(mod_refcnt industrialio)
ref_drv0=$(mod_refcnt adxc1500)

gone() { ! kill -0 "$1" 2>/dev/null; }
buffer_running() { [ "$(rd_file "$(iio_dev adxc1501)/buffer/enable")" = 1 ]; }

# The buffer running without a reader: enabled through sysfs.
enable_buffer() {
	local d f
	d=$(iio_dev adxc1501) || return 1
	for f in "$d"/scan_elements/*_en; do echo 1 >"$f"; done
	echo 64 >"$d/buffer/length"
	echo 1 >"$d/buffer/enable"
}

# Unbind and bind with the buffer running: the first cycles with iio_readdev
# holding the character device open across the removal, the rest with the
# buffer enabled through sysfs (an iio_readdev start costs seconds under
# software emulation).
READERS=${TILT_LIFECYCLE_READERS:-5}
bad=0
for ((i = 0; i < CYCLES; i++)); do
	pid=""
	if ((i < READERS)); then
		iio_readdev -T 10000 adxc1501 >/dev/null 2>&1 &
		pid=$!
	else
		enable_buffer
	fi
	wait_for 20 buffer_running || { bad=$((bad + 1)); note "cycle $i: buffer did not start"; }
	echo "$spi" >"$drv/unbind"
	if [ -n "$pid" ]; then
		wait_for 20 gone "$pid" || { kill -9 "$pid"; bad=$((bad + 1)); note "cycle $i: iio_readdev hung after unbind"; }
		wait "$pid" 2>/dev/null
	fi
	echo "$spi" >"$drv/bind"
	wait_for 10 iio_dev adxc1501 || { bad=$((bad + 1)); note "cycle $i: no device after bind"; break; }
	echo 250 >"$(iio_dev adxc1501)/sampling_frequency"
	((i % 10 == 9)) && note "unbind/bind: $((i + 1)) cycles"
done
check_eq "$CYCLES unbind/bind cycles with the buffer running ($READERS with iio_readdev)" 0 "$bad"

# Module unload and reload with the buffer running. The IIO core pins the
# module while its own trigger feeds a buffer, so rmmod is refused then; the
# device goes away with the buffer running through unbind, then the module.
enable_buffer
if rmmod adxc1500 2>/dev/null; then
	not_ok "rmmod refused while the buffer runs on the own trigger" "rmmod succeeded"
	load_ko "$DRIVER_KO"
	wait_for 10 iio_dev adxc1501
else
	ok "rmmod refused while the buffer runs on the own trigger"
fi
bad=0
for ((i = 0; i < CYCLES; i++)); do
	enable_buffer || { bad=$((bad + 1)); note "cycle $i: buffer enable failed"; }
	echo "$spi" >"$drv/unbind"
	rmmod adxc1500 || { bad=$((bad + 1)); note "cycle $i: rmmod failed"; break; }
	# Its dependencies are loaded already: one exec per step.
	insmod "$DRIVER_KO" || { bad=$((bad + 1)); note "cycle $i: insmod failed"; break; }
	wait_for 10 iio_dev adxc1501 || { bad=$((bad + 1)); note "cycle $i: no device after insmod"; break; }
	((i % 10 == 9)) && note "rmmod/insmod: $((i + 1)) cycles"
done
check_eq "$CYCLES unbind+rmmod/insmod cycles with the buffer running" 0 "$bad"
d=$(iio_dev adxc1501) && [ "$(rd_file "$d/buffer/enable")" = 1 ] && echo 0 >"$d/buffer/enable"

check_eq "industrialio refcount back" "$ref_iio0" "$(mod_refcnt industrialio)"
check_eq "adxc1500 refcount back" "$ref_drv0" "$(mod_refcnt adxc1500)"
slab1=$(settle; meminfo Slab)
note "Slab before ${slab0} kB, after ${slab1} kB"
# Kernel objects leaked per cycle would add up over 100 cycles; allow noise.
check_le "slab growth ≤ 1024 kB over $((2 * CYCLES)) cycles" 1024 "$((slab1 - slab0))"

emul_defaults
dev=$(iio_dev adxc1501)
if [ -n "$dev" ]; then
	sweep_setup "$dev" 250
	f=/tmp/cap-after.bin
	if capture adxc1501 250 "$f"; then
		# shellcheck disable=SC2046
		cc_run $(cc_layout 1501) $SWEEP_ARGS -r 250 "$f"
		check_eq "capture after the cycles: count" 250 "${CC[samples]}"
		check_eq "capture after the cycles: values" 0 "${CC[wave_bad]}"
	else
		not_ok "capture after the cycles" "$(tail -n 2 "$f.err" | tr '\n' ' ')"
	fi
else
	not_ok "device after the cycles" "no adxc1501"
fi
emul_defaults
detach
check "driver unloads" rmmod adxc1500
check "emulator unloads" rmmod adxc150x_emul

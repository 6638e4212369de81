#!/bin/bash
# SPDX-License-Identifier: MIT
# The probe from a device tree (tests/kernel/arm64/run.sh): the emulator is
# the platform driver of its node, the part is the SPI core's device of the
# child node, and the driver takes its label, mount matrix, interrupt and
# trigger type, reset line and supply from the tree. The kernel command
# line's tilt_dt= names the tree the guest booted with, and so what the
# checks expect:
#   main   adxc150x-emul.dtso as it is: label tilt-emul, identity, rising edge
#   alt    label chassis-rear, mount-matrix 0 1 0 / -1 0 0 / 0 0 1, falling edge
#   noirq  no interrupts property: the probe fails and dmesg says why
. "$(dirname "$0")/../../guest/lib.sh"

variant=""
for w in $(</proc/cmdline); do
	case $w in tilt_dt=*) variant=${w#tilt_dt=} ;; esac
done
CTX=$variant
DTIMU=/sys/firmware/devicetree/base/adxc150x-emul/imu@0
EMUL_PDEV=/sys/bus/platform/devices/adxc150x-emul

# A string property of the tree, NULs as spaces.
dt_str() { tr '\0' ' ' <"$1" 2>/dev/null | sed 's/ $//'; }

check "the tree has the emulator and the part" test -d "$DTIMU"
load_driver >/dev/null 2>&1
mark="tilt-65-devicetree-$variant-$RANDOM"
echo "$mark" >/dev/kmsg
check "emulator module loads" load_emul

check_eq "the emulator's device is the tree's node" "tilt,adxc150x-emul" \
	"$(dt_str "$EMUL_PDEV/of_node/compatible")"
check_eq "the emulator's platform driver is bound" "adxc150x-emul" \
	"$(basename "$(readlink -f "$EMUL_PDEV/driver")")"

# The SPI core's device of the child node, whether a driver binds or not.
spidev=""
for d in "$EMUL_PDEV"/spi_master/spi*/spi*.*; do
	[ -e "$d/of_node" ] && spidev=$d
done
if [ -z "$spidev" ]; then
	not_ok "the SPI core instantiated the child node" "no spi device with an of_node under $EMUL_PDEV"
	exit 0
fi
ok "the SPI core instantiated the child node"
check_eq "its of_node is imu@0" "$(readlink -f "$DTIMU")" "$(readlink -f "$spidev/of_node")"
# The SPI core's uevent carries the node's compatible (OF_COMPATIBLE_0).
compat=$(grep -a '^OF_COMPATIBLE_0=' "$spidev/uevent")
check_eq "its uevent names the tree's compatible" "OF_COMPATIBLE_0=adi,adxc1501" "$compat"

if [ "$variant" = noirq ]; then
	wait_for 5 iio_dev adxc1501
	if iio_dev adxc1501 >/dev/null; then
		not_ok "no IIO device without interrupts" "adxc1501 registered"
	else
		ok "no IIO device without interrupts"
	fi
	check "the driver is not bound" test ! -e "$spidev/driver"
	log=$(dmesg | sed -n "/$mark/,\$p")
	if grep -q "adxc1500 ${spidev##*/}: error -EINVAL: no DRDY interrupt (the interrupts property)" <<<"$log" ||
		grep -q "adxc1500 ${spidev##*/}: error -22: no DRDY interrupt (the interrupts property)" <<<"$log"; then
		ok "dmesg says the interrupt is missing"
	else
		not_ok "dmesg says the interrupt is missing" "$(grep -i adxc <<<"$log" | tail -n 3 | tr '\n' ' ')"
	fi
	check_eq "the part was never talked to" 0 "$(emul_stat frames)"
	check "emulator unloads" rmmod adxc150x_emul
	check "driver unloads" rmmod adxc1500
	exit 0
fi

if ! wait_for 10 iio_dev adxc1501; then
	not_ok "probe from the tree" "no adxc1501; dmesg: $(dmesg | tail -n 3 | tr '\n' ' ')"
	exit 0
fi
ok "probe from the tree"
dev=$(iio_dev adxc1501)
check_eq "the IIO device is the tree's part" "$(readlink -f "$spidev")" "$(readlink -f "$dev/..")"
check_eq "bound through the driver" "adxc1500" "$(basename "$(readlink -f "$spidev/driver")")"

case $variant in
main)
	want_label=tilt-emul
	want_matrix="1, 0, 0; 0, 1, 0; 0, 0, 1"
	want_type=1 # IRQ_TYPE_EDGE_RISING
	want_pol=1  # CONFIG bit 0: DRDY active high
	;;
alt)
	want_label=chassis-rear
	want_matrix="0, 1, 0; -1, 0, 0; 0, 0, 1"
	want_type=2 # IRQ_TYPE_EDGE_FALLING
	want_pol=0  # active low
	;;
*)
	not_ok "tree variant" "tilt_dt='$variant' on the kernel command line is none of main, alt, noirq"
	exit 0
	;;
esac
check_eq "label from the tree" "$want_label" "$(rd_file "$dev/label")"
check_eq "mount matrix from the tree" "$want_matrix" "$(rd_file "$dev/in_accel_mount_matrix")"
check_eq "the tree's trigger type reached the emulator's irq chip" "$want_type" "$(emul_stat drdy_irq_type)"
config=$(emul_reg CONFIG)
check_eq "DRDY polarity from the trigger type (CONFIG bit 0)" "$want_pol" "$(( ${config:-0} & 1 ))"
if grep -qE "adxc150x-emul +0 +Edge +adxc1501" /proc/interrupts; then
	ok "DRDY is hwirq 0 of the emulator's domain, requested by the driver"
else
	not_ok "DRDY is hwirq 0 of the emulator's domain, requested by the driver" \
		"$(grep adxc /proc/interrupts | tr -s ' ' | tr '\n' ';')"
fi

# reset-gpios: the probe pulsed the emulator's RST line, once per probe.
check_eq "RST released after the probe" 1 "$(emul_stat reset_line)"
p0=$(emul_stat reset_pulses)
check_ge "the probe pulsed RST" 1 "$p0"
if grep -qE "tilt-reset +\|reset +\) out hi ACTIVE LOW" /sys/kernel/debug/gpio; then
	ok "RST is the driver's active-low reset line"
else
	not_ok "RST is the driver's active-low reset line" "$(grep tilt-reset /sys/kernel/debug/gpio)"
fi
spi=${spidev##*/}
echo "$spi" >/sys/bus/spi/drivers/adxc1500/unbind
echo "$spi" >/sys/bus/spi/drivers/adxc1500/bind
wait_for 10 iio_dev adxc1501
check_eq "a new probe pulses RST once more" "$((p0 + 1))" "$(emul_stat reset_pulses)"

# vdd-supply: the fixed regulator of the tree has the part as its consumer.
reg=""
for r in /sys/class/regulator/regulator.*; do
	[ "$(rd_file "$r/name")" = vdd-imu ] && reg=$r
done
if [ -z "$reg" ]; then
	not_ok "vdd-supply is the tree's regulator" "no regulator vdd-imu"
else
	check "vdd-supply is the tree's regulator" test -e "$reg/$spi-vdd"
fi

# The interrupt the tree gave drives the driver's own trigger: a capture.
dev=$(iio_dev adxc1501)
sweep_setup "$dev" 250
f=/tmp/dt-$variant.bin
record_start
if capture adxc1501 200 "$f"; then
	record_stop /tmp/dt-$variant
	# shellcheck disable=SC2046
	cc_run $(cc_layout 1501) $SWEEP_ARGS $(cc_record_args /tmp/dt-$variant) -m drdy "$f"
	check_eq "capture on the tree's DRDY: count" 200 "${CC[samples]}"
	check_eq "capture on the tree's DRDY: values" 0 "${CC[wave_bad]}"
	check_eq "capture on the tree's DRDY: each timestamp in [its DRDY, the next DRDY)" 0 \
		"${CC[rec_ts_bad]}"
else
	record_stop /tmp/dt-$variant
	not_ok "capture on the tree's DRDY" "$(tail -n 2 "$f.err" | tr '\n' ' ')"
fi

emul_defaults
detach
check "emulator unloads" rmmod adxc150x_emul
check "driver unloads" rmmod adxc1500

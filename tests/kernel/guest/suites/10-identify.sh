#!/bin/bash
# SPDX-License-Identifier: MIT
# Identification and channel set per part: name, label, the serial number and
# the identity files against the emulator's registers, channels, scales and
# offsets of docs/chip.md §4, raw reads against the emulator's
# static outputs, calibbias against the emulator's BIAS registers.
. "$(dirname "$0")/../lib.sh"

load_driver >/dev/null 2>&1
load_emul >/dev/null 2>&1

s16() { local v=$(($1)); [ $v -gt 32767 ] && v=$((v - 65536)); echo $v; }
rd() { rd_file "$dev/$1"; }
dbg() { rd_file "/sys/kernel/debug/iio/${dev##*/}/$1"; }

# The identity the driver shows against the one the emulated part holds:
# serialnumber is the IIO ABI's hex string, two digits a byte (driver/README.md);
# the debugfs files read the part (SERIAL_NUM 0x…, PROD_ID decimal, FW_REV BCD).
check_identity() {
	local serial prod fw
	serial=$(emul_reg SERIAL_NUM)
	prod=$(emul_reg PROD_ID)
	fw=$(emul_reg FW_REV)
	if [ -z "$serial" ] || [ -z "$prod" ] || [ -z "$fw" ]; then
		not_ok "identity registers" "the emulator's regs lack SERIAL_NUM, PROD_ID or FW_REV"
		return
	fi
	check_eq "serialnumber is SERIAL_NUM" "$(printf %04x "$serial")" "$(rd serialnumber)"
	check_eq "debugfs serial_number" "$(printf 0x%04x "$serial")" "$(dbg serial_number)"
	check_eq "debugfs product_id" "$((prod))" "$(dbg product_id)"
	check_eq "debugfs firmware_revision" "$(printf %x.%02x $((fw >> 8)) $((fw & 0xFF)))" \
		"$(dbg firmware_revision)"
}

# An emulator that can set the serial shows that serialnumber is read at probe
# (a new SERIAL_NUM under a bound driver waits for the next probe) while the
# debugfs file reads the part. Leaves the part re-attached with its own serial.
check_serial_follows_part() { # check_serial_follows_part PART
	local before new=0xa5c3
	if [ ! -e "$EMUL/serial_num" ]; then
		skip "serialnumber read at probe" "the emulator has no serial_num control"
		return
	fi
	before=$(rd serialnumber)
	emul_set serial_num $new
	check_eq "debugfs serial_number reads the part" "$new" "$(dbg serial_number)"
	check_eq "serialnumber kept until the next probe" "$before" "$(rd serialnumber)"
	if attach "$1"; then
		dev=$(iio_dev "adxc$1")
		check_eq "serialnumber after a new probe" "a5c3" "$(rd serialnumber)"
	else
		not_ok "serialnumber after a new probe" "no IIO device adxc$1 after re-attach"
	fi
	emul_set serial_num 0
	attach "$1" && dev=$(iio_dev "adxc$1")
}

# Values no default produces, so that a read from the wrong register shows.
declare -A STATIC=([accel_x]=1234 [accel_y]=-2345 [accel_z]=15000 [gyro_z]=-800 [temp]=500)
declare -A BIASREG=([accel_x]=ACCEL_X_BIAS [accel_y]=ACCEL_Y_BIAS [accel_z]=ACCEL_Z_BIAS
	[gyro_z]=GYRO_Z_BIAS)
declare -A ATTR=([accel_x]=in_accel_x [accel_y]=in_accel_y [accel_z]=in_accel_z
	[gyro_z]=in_anglvel_z [temp]=in_temp)

for part in 1501 1500; do
	CTX=$part
	emul_defaults
	[ -e "$EMUL/serial_num" ] && emul_set serial_num 0
	for k in "${!STATIC[@]}"; do emul_set "$k" "${STATIC[$k]}"; done
	if ! attach "$part"; then
		not_ok "probe" "no IIO device adxc$part after attach; dmesg: $(dmesg | tail -n 3 | tr '\n' ' ')"
		continue
	fi
	dev=$(iio_dev "adxc$part")
	ok "probe"
	check_eq "name" "adxc$part" "$(rd name)"
	check_eq "label" "tilt-emul" "$(rd label)"
	check_identity

	axes="accel_x accel_y"
	[ "$part" = 1501 ] && axes="$axes accel_z"
	want=""
	for a in $axes gyro_z temp; do want="$want ${ATTR[$a]}_raw"; done
	have=$(cd "$dev" && ls -d in_*_raw 2>/dev/null | sort | tr '\n' ' ')
	check_eq "raw channels" "$(echo $want | tr ' ' '\n' | sort | tr '\n' ' ')" "$have"
	if [ "$part" = 1500 ]; then
		if [ -e "$dev/in_accel_z_raw" ] || [ -e "$dev/scan_elements/in_accel_z_en" ]; then
			not_ok "no accel_z" "in_accel_z present on the 2-axis part"
		else
			ok "no accel_z"
		fi
	fi
	check_eq "scan elements" "$(( $(echo $axes | wc -w) + 2 ))" "$(scan_data_channels "$dev")"
	check_eq "in_accel_scale" "0.000598550" "$(rd in_accel_scale)"
	check_eq "in_anglvel_scale" "0.000218166" "$(rd in_anglvel_scale)"
	check_eq "in_temp_scale" "4" "$(rd in_temp_scale)"
	check_eq "in_temp_offset" "6250" "$(rd in_temp_offset)"
	check_eq "in_accel_mount_matrix" "1, 0, 0; 0, 1, 0; 0, 0, 1" "$(rd in_accel_mount_matrix)"
	check_eq "scan type accel" "be:s16/16>>0" "$(rd scan_elements/in_accel_x_type)"
	check_eq "scan type timestamp" "le:s64/64>>0" "$(rd scan_elements/in_timestamp_type)"
	check_eq "scan index anglvel_z" "3" "$(rd scan_elements/in_anglvel_z_index)"
	check_eq "scan index temp" "4" "$(rd scan_elements/in_temp_index)"
	check_eq "scan index timestamp" "5" "$(rd scan_elements/in_timestamp_index)"

	for a in $axes gyro_z temp; do
		check_eq "${ATTR[$a]}_raw = static output" "${STATIC[$a]}" "$(rd "${ATTR[$a]}_raw")"
	done
	# The part's outputs hold its last latched sample: once it latched one
	# after the change, the next read shows it (no stale cache in the driver).
	emul_set accel_x 4321
	wait_latched 1
	check_eq "in_accel_x_raw follows the emulator" "4321" "$(rd in_accel_x_raw)"
	emul_set accel_x "${STATIC[accel_x]}"

	for a in $axes gyro_z; do
		b=-$((17 + ${#a}))
		[ "$a" = accel_y ] && b=123
		if ! echo "$b" >"$dev/${ATTR[$a]}_calibbias" 2>/dev/null; then
			not_ok "${ATTR[$a]}_calibbias write" "write of $b refused"
			continue
		fi
		check_eq "${ATTR[$a]}_calibbias reads back" "$b" "$(rd "${ATTR[$a]}_calibbias")"
		reg=$(emul_reg "${BIASREG[$a]}")
		check_eq "${ATTR[$a]}_calibbias reaches ${BIASREG[$a]}" "$b" "$( [ -n "$reg" ] && s16 "$reg")"
		check_eq "${ATTR[$a]}_raw shifted by calibbias" "$((STATIC[$a] + b))" "$(rd "${ATTR[$a]}_raw")"
		echo 0 >"$dev/${ATTR[$a]}_calibbias"
		check_eq "${ATTR[$a]}_raw back without calibbias" "${STATIC[$a]}" "$(rd "${ATTR[$a]}_raw")"
	done
	if echo 40000 >"$dev/in_accel_x_calibbias" 2>/dev/null; then
		not_ok "calibbias out of s16 refused" "40000 accepted, reads $(rd in_accel_x_calibbias)"
	else
		ok "calibbias out of s16 refused"
	fi
	check_eq "iio_attr reads anglvel_z raw" "${STATIC[gyro_z]}" "$(iio_attr -c "adxc$part" anglvel_z raw 2>&1)"
	check_eq "iio_attr reads sampling_frequency" "$(rd sampling_frequency)" \
		"$(iio_attr -d "adxc$part" sampling_frequency 2>&1)"
	check "iio_info shows the device" sh -c "iio_info 2>/dev/null | grep -q 'adxc$part'"
	check_serial_follows_part "$part"
done
CTX=""
detach
emul_defaults

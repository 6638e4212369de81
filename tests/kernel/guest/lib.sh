# SPDX-License-Identifier: MIT
# shellcheck shell=bash
# The guest test library: checks that print "ok - name" / "not ok - name: reason"
# into the shared result file (run-guest.sh counts them), plus helpers for the
# emulator's debugfs control, the driver's IIO device and the modules.
# Sourced by every suite; a failing check never stops the suite.

: "${TILT_RESULTS:?}" "${TILT_OUT:?}" "${TILT_MODDIR:?}" "${TILT_TOOLS:?}"
RESULT=$TILT_RESULTS/result.txt
TILT_IMGBASE=${TILT_MODDIR%/lib/modules/*}
EMUL=/sys/kernel/debug/adxc150x_emul
DRIVER_KO=$TILT_OUT/driver/adxc1500.ko
EMUL_KO=$TILT_OUT/emulator/adxc150x_emul.ko
CAPTURE_CHECK=$TILT_TOOLS/capture-check
SUITE=${SUITE:-$(basename "${BASH_SOURCE[1]:-$0}" .sh)}
CTX=""

_name() { echo "$SUITE${CTX:+[$CTX]}: $1"; }
ok() { echo "ok - $(_name "$1")" | tee -a "$RESULT"; }
not_ok() { echo "not ok - $(_name "$1"): $2" | tee -a "$RESULT"; }
skip() { echo "ok - $(_name "$1") # SKIP $2" | tee -a "$RESULT"; }
note() { echo "# $SUITE${CTX:+[$CTX]}: $*" | tee -a "$RESULT"; }

# check NAME CMD...: passes when CMD succeeds; the reason is CMD's last output line.
check() {
	local name=$1 out rc
	shift
	out=$("$@" 2>&1)
	rc=$?
	if [ $rc -eq 0 ]; then
		ok "$name"
	else
		not_ok "$name" "$(echo "$out" | tail -n 3 | tr '\n' ' ' | cut -c1-300)(rc $rc)"
	fi
}

check_eq() { # check_eq NAME EXPECTED ACTUAL
	if [ "$2" = "$3" ]; then ok "$1"; else not_ok "$1" "expected '$2', got '$3'"; fi
}

# Numbers as text: compared numerically, within an absolute tolerance.
check_near() { # check_near NAME EXPECTED ACTUAL TOL
	if awk -v e="$2" -v a="$3" -v t="$4" 'BEGIN { if (a == "" || a !~ /^-?[0-9.eE+-]+$/) exit 1;
			d = e - a; if (d < 0) d = -d; exit !(d <= t) }'; then
		ok "$1"
	else
		not_ok "$1" "expected $2 ± $4, got '$3'"
	fi
}

check_ge() { # check_ge NAME MIN ACTUAL
	if awk -v m="$2" -v a="$3" 'BEGIN { exit !(a != "" && a + 0 >= m + 0) }'; then
		ok "$1"
	else
		not_ok "$1" "expected ≥ $2, got '$3'"
	fi
}

check_le() { # check_le NAME MAX ACTUAL
	if awk -v m="$2" -v a="$3" 'BEGIN { exit !(a != "" && a + 0 <= m + 0) }'; then
		ok "$1"
	else
		not_ok "$1" "expected ≤ $2, got '$3'"
	fi
}

# wait_for SECONDS CMD...: poll until CMD succeeds.
wait_for() {
	local t=$1 i
	shift
	for ((i = 0; i < t * 20; i++)); do
		"$@" >/dev/null 2>&1 && return 0
		sleep 0.05
	done
	"$@" >/dev/null 2>&1
}

# --- modules ------------------------------------------------------------------

# The kernel's own modules come from the unpacked image, not from the host.
kmod() { modprobe -d "$TILT_IMGBASE" "$@"; }

# insmod a module of ours after the kernel modules it depends on.
load_ko() { # load_ko FILE [PARAMS...]
	local ko=$1 d
	shift
	[ -f "$ko" ] || { echo "$ko not built"; return 1; }
	for d in $(modinfo -F depends "$ko" | tr ',' ' '); do
		kmod "$d" || return 1
	done
	insmod "$ko" "$@"
}

mod_loaded() { [ -d "/sys/module/$1" ]; }
mod_refcnt() { cat "/sys/module/$1/refcnt" 2>/dev/null || echo absent; }

load_driver() { mod_loaded adxc1500 || load_ko "$DRIVER_KO"; }
load_emul() { mod_loaded adxc150x_emul || load_ko "$EMUL_KO" "$@"; }

# --- emulator -----------------------------------------------------------------

emul_set() { echo "$2" >"$EMUL/$1"; }
emul_get() { cat "$EMUL/$1"; }
emul_stat() { awk -v k="$1" '$1 == k { print $2 }' "$EMUL/stats"; }
# A register's value from the emulator's dump (lines "0xAA 0xVVVV name").
emul_reg() { awk -v n="$1" '$3 == n { print $2 }' "$EMUL/regs"; }

# Static outputs known to the test, all biases zero, sweep off, faults off.
emul_defaults() {
	emul_set waveform static
	emul_set fault_crc 0
	emul_set fault_sv_nok 0
	emul_set fault_spi_error 0
	emul_set fault_selftest 0
	emul_set fault_drop_drdy 0
	emul_set prod_id 0
}

# --- the driver's IIO device ---------------------------------------------------

# The sysfs directory of the IIO device called NAME (first match).
iio_dev() {
	local d
	for d in /sys/bus/iio/devices/iio:device*; do
		[ "$(cat "$d/name" 2>/dev/null)" = "$1" ] && { echo "$d"; return 0; }
	done
	return 1
}

# attach PART: (re)create the emulated part and wait for the driver to bind it.
attach() {
	local part=$1
	[ "$(emul_get attach)" = 0 ] || emul_set attach 0
	emul_set part "$part"
	emul_set attach 1
	wait_for 5 iio_dev "adxc$part"
}

detach() { [ "$(emul_get attach 2>/dev/null)" = 0 ] || emul_set attach 0; }

dev_counter() { # dev_counter DEVDIR NAME
	awk -v k="$2" '$1 == k { print $2 }' \
		"/sys/kernel/debug/iio/$(basename "$1")/error_counters" 2>/dev/null
}

# The scan element count: capture-check needs the number of s16 channels.
scan_data_channels() { # scan_data_channels DEVDIR
	local n=0 f
	for f in "$1"/scan_elements/*_en; do
		case $f in *timestamp_en) continue ;; esac
		n=$((n + 1))
	done
	echo $n
}

# The spi device the driver is bound to (for unbind/bind).
spi_dev_of() { basename "$(readlink -f "$1/..")"; }

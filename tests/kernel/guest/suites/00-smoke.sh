#!/bin/bash
# SPDX-License-Identifier: MIT
# The VM itself works: the IIO core is in, libiio's tools run, and the driver
# and the emulator load and bind.
. "$(dirname "$0")/../lib.sh"

check "industrialio loaded" mod_loaded industrialio
check "iio_info runs" iio_info
check "driver module loads" load_driver
check "emulator module loads" load_emul
if [ -d "$EMUL" ]; then
	ok "emulator debugfs present"
else
	not_ok "emulator debugfs present" "$EMUL missing"
fi
check "part 1501 binds" attach 1501
check "iio_info lists adxc1501" sh -c 'iio_info | grep -q adxc1501'

# How slow this guest is today: the suites' timeouts and rates depend on it.
t0=$EPOCHREALTIME
for i in 1 2 3 4 5 6 7 8 9 10; do /bin/true; done
note "10 execs of /bin/true: $(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.0f ms", (b - a) * 1000 }')"

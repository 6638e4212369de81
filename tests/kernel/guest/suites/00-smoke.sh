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

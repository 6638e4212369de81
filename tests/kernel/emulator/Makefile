# SPDX-License-Identifier: GPL-2.0
# Out-of-tree build of the ADXC1500/ADXC1501 emulator (test only).
#
#   make [KDIR=/lib/modules/VER/build]   adxc150x_emul.ko (default: the 6.1 headers)
#   make W=1 C=1                         extra warnings and sparse
#   make lint                            checkpatch --strict (CHECKPATCH=path)
#   make spidev-test                     the userspace link test, user/adxc150x_spidev_test
#   make clean

KDIR ?= $(firstword $(wildcard /lib/modules/6.1.*-amd64/build))
CHECKPATCH ?= $(firstword $(wildcard /var/tmp/*/scripts/checkpatch.pl \
		/var/tmp/*/*/scripts/checkpatch.pl))
SRC := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
CFLAGS_USER ?= -O2 -g -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror -std=c11

.PHONY: all modules clean lint spidev-test

all: modules

modules:
	@test -n "$(KDIR)" || { echo "no kernel headers: set KDIR"; exit 1; }
	$(MAKE) -C $(KDIR) M=$(SRC) modules

spidev-test: user/adxc150x_spidev_test

user/adxc150x_spidev_test: user/adxc150x_spidev_test.c
	$(CC) $(CFLAGS_USER) -o $@ $< -lm

lint:
	@test -n "$(CHECKPATCH)" || { echo "set CHECKPATCH=.../scripts/checkpatch.pl"; exit 1; }
	$(CHECKPATCH) --strict --no-tree -f $(SRC)*.c $(SRC)*.h $(SRC)user/*.c

clean:
	@if [ -n "$(KDIR)" ]; then $(MAKE) -C $(KDIR) M=$(SRC) clean; fi
	rm -f user/adxc150x_spidev_test

# SPDX-License-Identifier: GPL-2.0
# Out-of-tree build of the ADXC1500/ADXC1501 emulator (test only).
#
#   make [KDIR=/lib/modules/VER/build]   adxc150x_emul.ko (default: the 6.1 headers)
#   make W=1 C=1                         extra warnings and sparse
#   make lint                            checkpatch --strict of the module's sources
#                                        (CHECKPATCH=.../scripts/checkpatch.pl)
#   make spidev-test                     the userspace link test, user/adxc150x_spidev_test
#   make clean

KDIR ?= $(firstword $(wildcard /lib/modules/6.1.*-amd64/build))
CHECKPATCH ?= $(firstword $(wildcard /var/tmp/*/scripts/checkpatch.pl \
		/var/tmp/*/*/scripts/checkpatch.pl))
SRC := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
# the kernel sources (not the generated *.mod.c, not the userspace test)
KSRCS := $(addprefix $(SRC),main.c model.c spi_host.c drdy.c gpio.c control.c record.c emul_of.c \
	   power.c emul.h compat.h)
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
	$(CHECKPATCH) --strict --no-tree -f $(KSRCS)

clean:
	@if [ -n "$(KDIR)" ]; then $(MAKE) -C $(KDIR) M=$(SRC) clean; fi
	rm -f user/adxc150x_spidev_test

# SPDX-License-Identifier: GPL-2.0-only
# Out-of-tree build, lint and device-tree checks of the ADXC1500 driver.
#
#   make [KDIR=...] [MO=dir]   build adxc1500.ko (here, or in dir)
#   make lint                  checkpatch --strict, then W=1 and sparse
#                              builds against 6.1 and 6.12: any warning fails
#   make dt-check              binding against the meta-schema, overlay
#                              against the binding
#   make clean                 Kbuild objects here (and MO)
#   make lint-clean            lint and dt-check outputs ($(WORK))
#
# Kbuild of 6.1 and 6.12 has no separate output directory for external
# modules, so MO= copies the sources there and builds in the copy.

SHELL := /bin/bash

KDIR ?= $(lastword $(sort $(wildcard /lib/modules/6.1.*-amd64/build)))
MO ?=

SRC_DIR := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
SRCS := adxc1500.c adxc1500_compat.h Kbuild
KBUILD_VARS := CONFIG_ADXC1500=m

# Both kernels lint must pass on. 6.12's headers come from scripts/kernels.sh.
KDIR_61 ?= $(KDIR)
KDIR_612 ?= $(or $(lastword $(sort $(wildcard /lib/modules/6.12.*/build))),$(call kernels_sh_612))
kernels_sh_612 = $(if $(wildcard $(SRC_DIR)/../scripts/kernels.sh),$(addsuffix /build,$(addprefix /lib/modules/,$(shell bash $(SRC_DIR)/../scripts/kernels.sh headers 2>/dev/null))))
LINT_KDIRS ?= $(KDIR_61) $(KDIR_612)

WORK ?= /var/tmp/tilt-driver
LINUX_TAR ?= /usr/src/linux-source-6.1.tar.xz
CHECKPATCH_DIR ?= /var/tmp/tilt-checkpatch
DT_BINDINGS_DIR ?= /var/tmp/tilt-dt-bindings
CHECKPATCH := $(CHECKPATCH_DIR)/scripts/checkpatch.pl

.PHONY: all modules lint checkpatch lint-build dt-check clean lint-clean

all: modules

modules:
	@test -d "$(KDIR)" || { echo "KDIR=$(KDIR): no kernel build tree"; exit 1; }
ifeq ($(MO),)
	$(MAKE) -C $(KDIR) M=$(SRC_DIR) $(KBUILD_VARS) modules
else
	mkdir -p $(MO)
	cp -u $(addprefix $(SRC_DIR)/,$(SRCS)) $(MO)/
	$(MAKE) -C $(KDIR) M=$(abspath $(MO)) $(KBUILD_VARS) modules
endif

# ---- lint ----

$(CHECKPATCH):
	mkdir -p $(CHECKPATCH_DIR)
	tar -xJf $(LINUX_TAR) -C $(CHECKPATCH_DIR) --strip-components=1 \
		linux-source-6.1/scripts/checkpatch.pl \
		linux-source-6.1/scripts/spelling.txt \
		linux-source-6.1/scripts/const_structs.checkpatch
	touch $@

checkpatch: $(CHECKPATCH)
	perl $(CHECKPATCH) --strict --no-tree --terse --show-types \
		-f $(addprefix $(SRC_DIR)/,adxc1500.c adxc1500_compat.h Kconfig Kbuild)

# Fresh copy per kernel so that every file is compiled and checked again.
lint-build:
	@set -o pipefail; rc=0; \
	for k in $(LINT_KDIRS) $(if $(KDIR_612),,MISSING-6.12); do \
		if [ ! -d "$$k" ]; then echo "lint: no kernel build tree '$$k' (6.12: scripts/kernels.sh)"; rc=1; continue; fi; \
		v=$$(basename $$(dirname $$k)); \
		out=$(WORK)/lint-$$v; rm -rf $$out; mkdir -p $$out; \
		cp $(addprefix $(SRC_DIR)/,$(SRCS)) $$out/; \
		echo "lint: $$v: W=1 C=2 build"; \
		$(MAKE) -s -C $$k M=$$out $(KBUILD_VARS) W=1 C=2 modules > $$out/build.log 2>&1 || { cat $$out/build.log; echo "lint: $$v: build failed"; rc=1; continue; }; \
		if grep -Ei 'warning|error' $$out/build.log; then echo "lint: $$v: warnings"; rc=1; else echo "lint: $$v: clean"; fi; \
	done; exit $$rc

lint: checkpatch lint-build

# ---- device tree ----

$(DT_BINDINGS_DIR)/.stamp:
	mkdir -p $(DT_BINDINGS_DIR)
	tar -xJf $(LINUX_TAR) -C $(DT_BINDINGS_DIR) --strip-components=4 \
		linux-source-6.1/Documentation/devicetree/bindings/spi
	mkdir -p $(DT_BINDINGS_DIR)/include
	tar -xJf $(LINUX_TAR) -C $(DT_BINDINGS_DIR)/include --strip-components=2 \
		linux-source-6.1/include/dt-bindings/gpio/gpio.h \
		linux-source-6.1/include/dt-bindings/interrupt-controller/irq.h
	touch $@

DT_OUT := $(WORK)/dt
DT_TREE := $(DT_OUT)/bindings
DT_YAML := $(DT_TREE)/iio/imu/adi,adxc1500.yaml

# The binding's $$id is its in-tree path, iio/imu/: check it in a copy of that
# layout, next to the kernel's SPI schemas it references.
dt-check: $(DT_BINDINGS_DIR)/.stamp
	rm -rf $(DT_OUT)
	mkdir -p $(dir $(DT_YAML))
	ln -s $(DT_BINDINGS_DIR)/spi $(DT_TREE)/spi
	cp $(SRC_DIR)/bindings/adi,adxc1500.yaml $(DT_YAML)
	dt-doc-validate -u $(DT_TREE) $(DT_YAML)
	dt-mk-schema -j -o $(DT_OUT)/processed-schema.json $(DT_TREE)
	dt-extract-example $(DT_YAML) > $(DT_OUT)/example.dts
	cpp -nostdinc -undef -P -x assembler-with-cpp -I $(DT_BINDINGS_DIR)/include \
		-o $(DT_OUT)/example.pp.dts $(DT_OUT)/example.dts
	dtc -@ -q -I dts -O dtb -o $(DT_OUT)/example.dtb $(DT_OUT)/example.pp.dts
	dtc -@ -I dts -O dtb -o $(DT_OUT)/adxc1500-rpi.dtbo $(SRC_DIR)/overlays/adxc1500-rpi.dts
	dtc -@ -I dts -O dtb -o $(DT_OUT)/base.dtb $(SRC_DIR)/overlays/rpi-base-stub.dts
	fdtoverlay -i $(DT_OUT)/base.dtb -o $(DT_OUT)/merged.dtb $(DT_OUT)/adxc1500-rpi.dtbo
	@# dt-validate skips __overlay__ nodes, so check the applied overlay,
	@# and the binding's example, against this binding only (the stub is no
	@# whole board); the sensor node must have been matched at all, and as
	@# dt-validate exits 0 on schema errors, any other line is a failure.
	@for t in example merged; do \
		dt-validate -M -l adi,adxc1500 -s $(DT_OUT)/processed-schema.json \
			$(DT_OUT)/$$t.dtb > $(DT_OUT)/$$t.log 2>&1 || { cat $(DT_OUT)/$$t.log; exit 1; }; \
		cat $(DT_OUT)/$$t.log; \
		grep -A1 'imu@0: matched' $(DT_OUT)/$$t.log | grep -q 'adi,adxc1500.yaml' || \
			{ echo "dt-check: $$t: the sensor node matched no binding"; exit 1; }; \
		! grep -v 'matched on schema\|^\s' $(DT_OUT)/$$t.log | grep -q . || \
			{ echo "dt-check: $$t: does not validate"; exit 1; }; \
	done
	@echo "dt-check: clean"

# Kbuild objects of this directory (and of MO) only: the harness runs this in
# its copies, which must not remove a lint run's or another copy's files.
clean:
	$(if $(wildcard $(KDIR)),$(MAKE) -C $(KDIR) M=$(SRC_DIR) clean)
	$(if $(MO),rm -rf $(MO))

lint-clean:
	rm -rf $(WORK)

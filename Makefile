# SPDX-License-Identifier: MIT
# tilt — the root Makefile drives CMake (userspace, C++20) and Kbuild (driver).
#
#   make deps         install every Debian package any target needs (idempotent)
#   make              build userspace into build/bin/ (and the driver, where kernel headers are installed)
#   make test         unit, D-Bus, sanitizers, reliability, tilt-mqtt, report, fuzz (bounded),
#                     driver lint, driver in QEMU (6.1, 6.12), the packages; beside them the
#                     arm64 cross build, its unit tests and the arm64 VM (scripts/test.sh)
#   make lint-driver  checkpatch --strict, W=1, sparse on 6.1 and 6.12; dt-schema checks
#   make test-unit    GoogleTest suites and the CLI cases through CTest
#   make test-dbus    tiltd on a private bus, real clients, the system integration files
#   make test-mqtt    tilt-mqtt through a real mosquitto (plain, TLS), tiltd on a private bus
#   make test-kernel  the driver's tests inside real kernels under QEMU
#   make test-kernel-arm64 the driver on arm64 (6.1) under QEMU, probed from a device tree,
#                     tiltd end to end there (root and unprivileged)
#   make test-kernel-debug the guest suites on a 6.1 built with KASAN, lockdep, kmemleak,
#                     DEBUG_OBJECTS (built once per machine, cached); make test runs
#                     DEBUG_SUITES on it where it is cached (test-kernel-debug-cached)
#   make fuzz         libFuzzer harnesses (clang, ASan+UBSan), FUZZ_SECONDS each (60); make test: TEST_FUZZ_SECONDS
#   make test-sanitize unit + D-Bus tests under ASan+UBSan (build-asan/); tiltd under valgrind
#   make test-reliability kill -9 inside every atomic write (1000x), full and read-only state dirs
#   make test-report  tiltctl report rendered in headless Chromium, its plots checked
#   make demo         the main job, on the simulated sensor
#   make bench        accuracy Monte Carlo and performance figures (printed, never asserted)
#   make cross        ARCH=arm64 (the default, the only one): userspace in build-arm64/,
#                     the driver and the emulator for arm64 6.1 and 6.12, W=1
#   make test-cross   the arm64 unit tests under qemu-user
#   make install      DESTDIR=... PREFIX=/usr
#   make deb          the Debian packages in build-deb/ (ARCH=arm64: cross-built, build-deb-arm64/)
#   make test-deb     the packages installed: DKMS on this machine, the rest in an mmdebstrap root
#                     (ARCH=arm64: lintian, the contents, and an arm64 root run through qemu-user)
#
# Each target installs only the package sets it uses (scripts/deps.sh): make,
# make demo and make test-unit need only the userspace set.

BUILD   ?= build
PREFIX  ?= /usr
DESTDIR ?=
JOBS    ?= $(shell nproc)
CMAKE_FLAGS ?=
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 60
# Fuzzing time per harness in make test (6 harnesses: 120 s, plus the clang build).
TEST_FUZZ_SECONDS ?= 20
ASAN_BUILD   ?= build-asan
ARCH ?= $(shell dpkg --print-architecture 2>/dev/null)
DEB_OUT ?= build-deb$(if $(filter-out $(shell dpkg --print-architecture 2>/dev/null),$(ARCH)),-$(ARCH))

.PHONY: all deps configure userspace driver test test-unit test-dbus test-kernel test-kernel-arm64 test-kernel-debug test-kernel-debug-cached test-fetch \
        lint-driver demo bench install clean fuzz test-sanitize test-mqtt test-reliability test-report deb test-deb

# The driver is built too when this machine already has kernel headers;
# `make driver` installs them (the kernel package set) and builds it.
all: userspace
	@if [ -d /lib/modules/$$(uname -r)/build ]; then $(MAKE) --no-print-directory -C driver; \
	else echo "make: driver not built: no kernel headers for $$(uname -r) (make driver installs them)"; fi

deps:
	@bash scripts/deps.sh all

$(BUILD)/CMakeCache.txt:
	@bash scripts/deps.sh userspace
	cmake -S . -B $(BUILD) -DCMAKE_INSTALL_PREFIX=$(PREFIX) $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

userspace: configure
	@bash scripts/deps.sh userspace
	cmake --build $(BUILD) -j $(JOBS)

driver:
	@bash scripts/deps.sh kernel
	bash scripts/kernels.sh headers >/dev/null
	$(MAKE) -C driver

# The package sets of make test's stages, in one apt run (not `all`: no
# bench, no debug-kernel build tools).
TEST_SETS = userspace dbus sanitize mqtt report fuzz kernel cross arm64vm deb

# scripts/test.sh: the stages in three lanes side by side (host, arm64, and the
# downloads of the later stages), a table of their wall times at the end.
test:
	@bash scripts/deps.sh $(TEST_SETS)
	@TEST_FUZZ_SECONDS=$(TEST_FUZZ_SECONDS) bash scripts/test.sh

# The downloads of make test's later stages, made early: the x86 kernel images
# (test-kernel) and the arm64 VM's root and kernel (test-kernel-arm64).
test-fetch:
	@bash scripts/deps.sh kernel arm64vm
	bash scripts/kernels.sh images >/dev/null
	bash tests/kernel/arm64/run.sh --prepare

test-unit: userspace
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-dbus: userspace
	@bash scripts/deps.sh dbus
	bash tests/dbus/run.sh $(BUILD)
	bash tests/dbus/examples.sh $(BUILD)

# tilt-mqtt is built only where libmosquitto is (TILT_MQTT=AUTO): here it must be.
test-mqtt: userspace
	@bash scripts/deps.sh dbus mqtt
	@start=$$(date +%s); \
	cmake -S . -B $(BUILD) -DTILT_MQTT=ON >/dev/null && \
	cmake --build $(BUILD) -j $(JOBS) --target tilt-mqtt test_mqtt tiltd tiltctl man && \
	(cd $(BUILD) && ctest --output-on-failure -R '^(Mqtt|man_pages)') && \
	bash tests/mqtt/run.sh $(BUILD); rc=$$?; \
	echo "make test-mqtt: wall time $$(( $$(date +%s) - start )) s"; exit $$rc

fuzz:
	@bash scripts/deps.sh userspace fuzz
	bash scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

test-sanitize: userspace
	@bash scripts/deps.sh dbus sanitize
	bash scripts/sanitize.sh $(ASAN_BUILD) $(BUILD)

# Power loss (kill -9 at random moments inside tiltd's Commit, tiltctl calibrate
# and export) and a full or read-only state directory (tests/reliability/).
test-reliability: userspace
	@bash scripts/deps.sh dbus
	bash tests/reliability/run.sh $(BUILD)

# A report of a calibrated simulated part in headless Chromium: every plot drawn
# (tests/report/browser.sh). The report's CLI cases run in test-unit.
test-report: userspace
	@bash scripts/deps.sh report
	bash tests/report/browser.sh $(BUILD)

test-kernel: userspace
	@bash scripts/deps.sh kernel
	bash tests/kernel/vm/run.sh

# The driver on Debian's arm64 6.1 under qemu-system-aarch64, probed from a
# device tree (tests/kernel/arm64/), with the cross-built tiltd and tiltctl
# end to end.
test-kernel-arm64:
	@bash scripts/deps.sh kernel arm64vm
	$(MAKE) --no-print-directory cross-userspace CROSS_TARGETS="tiltd tiltctl"
	bash tests/kernel/arm64/run.sh

# Every guest suite on Debian's 6.1 source built with KASAN, lockdep, kmemleak
# and DEBUG_OBJECTS (scripts/debug-kernel.sh, tests/kernel/debug/*.config),
# built once per machine; any report of those fails. Slow: the bounds are wider.
DEBUG_VM = TILT_KERNELS=debug TILT_VM_TIMEOUT=$${TILT_VM_TIMEOUT:-14400} \
	TILT_SUITE_TIMEOUT=$${TILT_SUITE_TIMEOUT:-3600} bash tests/kernel/vm/run.sh
test-kernel-debug: userspace
	@bash scripts/deps.sh kernel debugkernel
	$(DEBUG_VM)

# make test's debug-kernel stage (its own output directory, so it runs beside
# test-kernel). The first build of the debug kernel takes 9 minutes on 2 idle
# cores (27 beside other builds) and all its suites more than an hour, so make test runs it only
# where the kernel is already built (never building it), and then only
# DEBUG_SUITES (a bash pattern on suite names: probe and remove, the rates, the
# buffer, faults, unbind/bind and rmmod/insmod with the buffer running
# DEBUG_CYCLES times each, suspend and resume).
# Elsewhere, a fresh CI machine among them, it says so and passes. These suites
# need no userspace build (70- and 80- do), so it starts beside the first build.
DEBUG_SUITES ?= @(00|10|20|30|50|60|90)-*
DEBUG_CYCLES ?= 10
test-kernel-debug-cached:
	@bash scripts/deps.sh kernel
	@if bash scripts/debug-kernel.sh cached >/dev/null; then \
		TILT_KERNEL_OUT=$${TILT_KERNEL_OUT:-$(BUILD)/kernel-debug} TILT_GUEST_SUITES='$(DEBUG_SUITES)' \
			TILT_LIFECYCLE_CYCLES=$${TILT_LIFECYCLE_CYCLES:-$(DEBUG_CYCLES)} $(DEBUG_VM); \
	else \
		echo "not run here: the debug kernel is not built on this machine" \
			"(make test-kernel-debug builds it once: 9 minutes on 2 idle cores)"; \
	fi

# checkpatch --strict, W=1 and sparse against 6.1 and 6.12; the DT binding and overlay.
lint-driver:
	@bash scripts/deps.sh kernel
	bash scripts/kernels.sh headers >/dev/null
	$(MAKE) -C driver lint dt-check
	$(MAKE) -C tests/kernel/emulator lint CHECKPATCH=/var/tmp/tilt-checkpatch/scripts/checkpatch.pl

demo: userspace
	@bash scripts/demo.sh $(BUILD)

bench: userspace
	@bash scripts/deps.sh bench
	@bash scripts/bench.sh $(BUILD)

deb:
	@bash scripts/deps.sh userspace deb
	JOBS=$(JOBS) bash scripts/deb.sh $(ARCH) $(DEB_OUT)

# The packages of the last make deb (built first when there are none).
test-deb:
	@ls $(DEB_OUT)/*.changes >/dev/null 2>&1 || $(MAKE) --no-print-directory deb
	@bash scripts/deps.sh deb
	bash tests/packaging/run.sh $(DEB_OUT)

# arm64 (cmake/toolchain-arm64.cmake, scripts/cross.sh): the userspace against an
# unpacked arm64 sysroot in $(CROSS_BUILD), the modules in $(CROSS_BUILD)/modules/KVER/.
# armhf is not built.
CROSS_BUILD ?= build-arm64
# What cross-userspace builds (empty: everything, the tests included).
CROSS_TARGETS ?=
CROSS_ARCH := $(if $(filter command line,$(origin ARCH)),$(ARCH),arm64)

.PHONY: cross cross-userspace test-cross

cross-userspace:
	@[ "$(CROSS_ARCH)" = arm64 ] || { echo "make cross: ARCH=$(CROSS_ARCH): only arm64 is cross-built"; exit 2; }
	@bash scripts/deps.sh userspace cross
	@sysroot=$$(bash scripts/cross.sh sysroot) || exit 1; \
	[ -f $(CROSS_BUILD)/CMakeCache.txt ] || \
		cmake -S . -B $(CROSS_BUILD) -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-arm64.cmake \
			-DTILT_SYSROOT=$$sysroot $(CMAKE_FLAGS)
	cmake --build $(CROSS_BUILD) -j $(JOBS) $(if $(CROSS_TARGETS),--target $(CROSS_TARGETS))

cross:
	@start=$$(date +%s); \
	$(MAKE) --no-print-directory cross-userspace && \
	bash scripts/deps.sh kernel && \
	bash scripts/cross.sh modules 6.1 && bash scripts/cross.sh modules 6.12; rc=$$?; \
	echo "make cross: wall time $$(( $$(date +%s) - start )) s"; exit $$rc

# Every test binary runs through qemu-aarch64-static (CMAKE_CROSSCOMPILING_EMULATOR).
test-cross: cross-userspace
	@start=$$(date +%s); \
	(cd $(CROSS_BUILD) && ctest --output-on-failure -j $(JOBS)); rc=$$?; \
	echo "make test-cross: wall time $$(( $$(date +%s) - start )) s"; exit $$rc

install: userspace
	DESTDIR=$(DESTDIR) cmake --install $(BUILD) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD)
	-$(MAKE) -C driver clean

/* SPDX-License-Identifier: GPL-2.0 */
/*
 * The few kernel APIs that differ between 6.1 and 6.12 (and later), kept
 * here so the emulator's code reads the same on every kernel. The
 * ADXC_HAVE_* flags come from the feature tests in Kbuild.
 */
#ifndef ADXC150X_EMUL_COMPAT_H
#define ADXC150X_EMUL_COMPAT_H

#include <linux/hrtimer.h>
#include <linux/spi/spi.h>

/* spi_alloc_host() arrived in 6.2 (and in some 6.1 stable kernels) */
static inline struct spi_controller *adxc_spi_alloc_host(struct device *dev)
{
#ifdef ADXC_HAVE_SPI_ALLOC_HOST
	return spi_alloc_host(dev, 0);
#else
	return spi_alloc_master(dev, 0);
#endif
}

/* hrtimer_setup() (6.13) replaced hrtimer_init() plus the assignment */
static inline void adxc_hrtimer_setup(struct hrtimer *timer,
				      enum hrtimer_restart (*fn)(struct hrtimer *),
				      clockid_t clock, enum hrtimer_mode mode)
{
#ifdef ADXC_HAVE_HRTIMER_SETUP
	hrtimer_setup(timer, fn, clock, mode);
#else
	hrtimer_init(timer, clock, mode);
	timer->function = fn;
#endif
}

#endif /* ADXC150X_EMUL_COMPAT_H */

/* SPDX-License-Identifier: GPL-2.0-only */
/*
 * Kernel API differences the ADXC1500 driver meets between the kernels it is
 * built for (Debian's 6.1, 6.12 and newer), kept here so that the driver
 * itself reads like mainline code. Kbuild probes the kernel's headers and
 * defines ADXC1500_COMPAT_* for each older API; with none defined this is
 * current mainline. Probing, not LINUX_VERSION_CODE, because distribution
 * kernels (Debian's 6.1) carry many backports.
 */
#ifndef _ADXC1500_COMPAT_H
#define _ADXC1500_COMPAT_H

#include <linux/iio/buffer.h>
#include <linux/iio/iio.h>

/*
 * 6.15 turned iio_device_claim_direct_mode(), which returns an errno, into
 * iio_device_claim_direct(), which returns true on success.
 */
#ifdef ADXC1500_COMPAT_CLAIM_DIRECT_MODE
static inline bool adxc1500_claim_direct(struct iio_dev *indio_dev)
{
	return iio_device_claim_direct_mode(indio_dev) == 0;
}

static inline void adxc1500_release_direct(struct iio_dev *indio_dev)
{
	iio_device_release_direct_mode(indio_dev);
}
#else
#define adxc1500_claim_direct(indio_dev) iio_device_claim_direct(indio_dev)
#define adxc1500_release_direct(indio_dev) iio_device_release_direct(indio_dev)
#endif

/*
 * 6.16 added iio_push_to_buffers_with_ts(), which also checks the size of
 * the scan buffer, and deprecated iio_push_to_buffers_with_timestamp().
 */
#ifdef ADXC1500_COMPAT_PUSH_WITH_TIMESTAMP
#define adxc1500_push_to_buffers_with_ts(indio_dev, data, len, ts) \
	iio_push_to_buffers_with_timestamp(indio_dev, data, ts)
#else
#define adxc1500_push_to_buffers_with_ts(indio_dev, data, len, ts) \
	iio_push_to_buffers_with_ts(indio_dev, data, len, ts)
#endif

#endif /* _ADXC1500_COMPAT_H */

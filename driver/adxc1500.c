// SPDX-License-Identifier: GPL-2.0-only
/*
 * ADXC1500/ADXC1501 yaw gyroscope, accelerometer and temperature sensor
 *
 * The SPI link layer (32-bit frames, CRC-4, state vector, transaction
 * counter, pipelined answers) is the public one ADI shares with the
 * ADIS16550. The register map, scales, IDs and timings are this project's
 * working values: they all live in the register block and in
 * adxc1500_chip_info[] below, so that the datasheet's values drop in there.
 *
 * The driver has a single bus; adxc1500_core_probe() is the seam where a
 * second bus would plug in, as in adxl355_core.c.
 */

#include <linux/atomic.h>
#include <linux/bitfield.h>
#include <linux/bits.h>
#include <linux/crc-itu-t.h>
#include <linux/debugfs.h>
#include <linux/delay.h>
#include <linux/device.h>
#include <linux/gpio/consumer.h>
#include <linux/interrupt.h>
#include <linux/irq.h>
#include <linux/kernel.h>
#include <linux/math64.h>
#include <linux/mod_devicetable.h>
#include <linux/module.h>
#include <linux/mutex.h>
#include <linux/pm.h>
#include <linux/property.h>
#include <linux/regulator/consumer.h>
#include <linux/seq_file.h>
#include <linux/spi/spi.h>
#include <linux/sysfs.h>
#include <linux/units.h>

#include <linux/iio/buffer.h>
#include <linux/iio/iio.h>
#include <linux/iio/sysfs.h>
#include <linux/iio/trigger.h>
#include <linux/iio/trigger_consumer.h>
#include <linux/iio/triggered_buffer.h>

#include "adxc1500_compat.h"

/* Registers (working map, see driver/README.md) */
#define ADXC1500_NOP_REG			0x00
#define ADXC1500_BURST_CMD_REG			0x0A
#define ADXC1500_STATUS_REG			0x0E
#define   ADXC1500_STATUS_SPI_ERR_MSK		BIT(0)
#define   ADXC1500_STATUS_ACCEL_OVR_MSK		BIT(1)
#define   ADXC1500_STATUS_GYRO_OVR_MSK		BIT(2)
#define   ADXC1500_STATUS_TEMP_OVR_MSK		BIT(3)
#define   ADXC1500_STATUS_OVERRUN_MSK		BIT(4)
#define   ADXC1500_STATUS_SELF_TEST_MSK		BIT(5)
#define   ADXC1500_STATUS_SENSOR_MSK		BIT(6)
#define   ADXC1500_STATUS_SUPPLY_MSK		BIT(7)
#define   ADXC1500_STATUS_FLASH_MSK		BIT(8)
#define   ADXC1500_STATUS_BOOT_MSK		BIT(15)
/*
 * The bits that make a sample untrustworthy. SPI_ERR concerns an earlier
 * frame, OVERRUN a sample that was lost (the counter catches that) and BOOT
 * the reset: none of them spoils the sample they come with.
 */
#define   ADXC1500_STATUS_FAULT_MSK		(ADXC1500_STATUS_ACCEL_OVR_MSK | \
						 ADXC1500_STATUS_GYRO_OVR_MSK | \
						 ADXC1500_STATUS_TEMP_OVR_MSK | \
						 ADXC1500_STATUS_SELF_TEST_MSK | \
						 ADXC1500_STATUS_SENSOR_MSK | \
						 ADXC1500_STATUS_SUPPLY_MSK | \
						 ADXC1500_STATUS_FLASH_MSK)
#define ADXC1500_TEMP_OUT_REG			0x10
#define ADXC1500_GYRO_Z_OUT_REG			0x12
#define ADXC1500_ACCEL_X_OUT_REG		0x18
#define ADXC1500_ACCEL_Y_OUT_REG		0x1A
#define ADXC1500_ACCEL_Z_OUT_REG		0x1C
#define ADXC1500_DATA_CNTR_REG			0x20
#define ADXC1500_GYRO_Z_BIAS_REG		0x40
#define ADXC1500_ACCEL_X_BIAS_REG		0x48
#define ADXC1500_ACCEL_Y_BIAS_REG		0x4A
#define ADXC1500_ACCEL_Z_BIAS_REG		0x4C
#define ADXC1500_COMMAND_REG			0x50
#define   ADXC1500_COMMAND_RESET_MSK		BIT(15)
#define   ADXC1500_COMMAND_SELF_TEST_MSK	BIT(1)
#define ADXC1500_CONFIG_REG			0x52
#define   ADXC1500_CONFIG_DRDY_POL_MSK		BIT(0)
#define   ADXC1500_CONFIG_DRDY_EN_MSK		BIT(8)
#define ADXC1500_DEC_RATE_REG			0x54
#define ADXC1500_FILT_CTRL_REG			0x56
#define ADXC1500_FW_REV_REG			0x7A
#define ADXC1500_SERIAL_NUM_REG			0x7C
#define ADXC1500_PROD_ID_REG			0x7E
#define ADXC1500_MAX_REG			0x7E

/* SPI frames: host to device and device to host */
#define ADXC1500_SPI_DATA_MSK			GENMASK(31, 16)
#define ADXC1500_SPI_ADDR_MSK			GENMASK(15, 8)
#define ADXC1500_SPI_WRITE_MSK			BIT(7)
#define ADXC1500_SPI_SV_MSK			GENMASK(7, 6)
#define ADXC1500_SPI_TC_MSK			GENMASK(5, 4)
#define ADXC1500_SPI_CRC_MSK			GENMASK(3, 0)
#define ADXC1500_SPI_CRC_INIT			0xA
/* Chip select high between frames, and after the burst command */
#define ADXC1500_SPI_CS_HIGH_US			5
#define ADXC1500_BURST_CS_HIGH_US		8

enum adxc1500_variant {
	ADXC1500,
	ADXC1501,
};

enum adxc1500_sv {
	ADXC1500_SV_INIT,
	ADXC1500_SV_OK,
	ADXC1500_SV_NOK,
	ADXC1500_SV_SPI_ERROR,
};

/* The eight big-endian words of a burst */
enum adxc1500_burst_word {
	ADXC1500_BURST_STATUS,
	ADXC1500_BURST_TEMP,
	ADXC1500_BURST_GYRO_Z,
	ADXC1500_BURST_ACCEL_X,
	ADXC1500_BURST_ACCEL_Y,
	ADXC1500_BURST_ACCEL_Z,
	ADXC1500_BURST_DATA_CNTR,
	ADXC1500_BURST_CRC,
	ADXC1500_BURST_WORDS,
};

/* The CRC16 covers every burst word before it */
#define ADXC1500_BURST_CRC_LEN		(ADXC1500_BURST_CRC * sizeof(__be16))

enum adxc1500_scan {
	ADXC1500_SCAN_ACCEL_X,
	ADXC1500_SCAN_ACCEL_Y,
	ADXC1500_SCAN_ACCEL_Z,
	ADXC1500_SCAN_GYRO_Z,
	ADXC1500_SCAN_TEMP,
	ADXC1500_SCAN_TIMESTAMP,
};

#define ADXC1500_NUM_BIAS		ADXC1500_SCAN_TEMP

static const u8 adxc1500_burst_word_of_scan[] = {
	[ADXC1500_SCAN_ACCEL_X] = ADXC1500_BURST_ACCEL_X,
	[ADXC1500_SCAN_ACCEL_Y] = ADXC1500_BURST_ACCEL_Y,
	[ADXC1500_SCAN_ACCEL_Z] = ADXC1500_BURST_ACCEL_Z,
	[ADXC1500_SCAN_GYRO_Z] = ADXC1500_BURST_GYRO_Z,
	[ADXC1500_SCAN_TEMP] = ADXC1500_BURST_TEMP,
};

static const u8 adxc1500_bias_reg[ADXC1500_NUM_BIAS] = {
	[ADXC1500_SCAN_ACCEL_X] = ADXC1500_ACCEL_X_BIAS_REG,
	[ADXC1500_SCAN_ACCEL_Y] = ADXC1500_ACCEL_Y_BIAS_REG,
	[ADXC1500_SCAN_ACCEL_Z] = ADXC1500_ACCEL_Z_BIAS_REG,
	[ADXC1500_SCAN_GYRO_Z] = ADXC1500_GYRO_Z_BIAS_REG,
};

enum adxc1500_counter {
	ADXC1500_CNT_CRC,
	ADXC1500_CNT_SV,
	ADXC1500_CNT_SPI,
	ADXC1500_CNT_STATUS,
	ADXC1500_CNT_GAPS,
	ADXC1500_CNT_SAMPLES,
	ADXC1500_CNT_OVERFLOWS,
	ADXC1500_CNT_NUM,
};

/* The names are an ABI: tests/kernel/emulator/README.md */
static const char * const adxc1500_counter_names[ADXC1500_CNT_NUM] = {
	[ADXC1500_CNT_CRC] = "crc_errors",
	[ADXC1500_CNT_SV] = "sv_errors",
	[ADXC1500_CNT_SPI] = "spi_errors",
	[ADXC1500_CNT_STATUS] = "status_errors",
	[ADXC1500_CNT_GAPS] = "counter_gaps",
	[ADXC1500_CNT_SAMPLES] = "samples",
	[ADXC1500_CNT_OVERFLOWS] = "buffer_overflows",
};

/**
 * struct adxc1500_chip_info - everything that differs between the parts
 * @name:		IIO device name
 * @prod_id:		PROD_ID register value
 * @channels:		IIO channels, scan order of driver/README.md
 * @num_channels:	number of @channels
 * @scan_masks:		the one scan mask the burst fills (demuxed by the core)
 * @num_accel_axes:	2 or 3
 * @accel_scale:	m/s^2 per LSB as {integer, nano}
 * @anglvel_scale:	rad/s per LSB as {integer, nano}
 * @temp_scale:		milli degree Celsius per LSB
 * @temp_offset:	LSB to add to the raw value so that 0 is 0 degree C
 * @int_clk_hz:		internal sample clock that DEC_RATE divides
 * @max_dec_rate:	largest DEC_RATE value
 * @odr_avail:		output data rates offered in sampling_frequency_available
 * @num_odr_avail:	number of @odr_avail
 * @lpf_hz:		3 dB frequency of each FILT_CTRL value, 0 meaning off
 * @num_lpf:		number of @lpf_hz
 * @boot_ms:		time from reset to SV=OK
 * @self_test_ms:	duration of the self-test
 * @default_spi_hz:	SPI clock when the firmware gives none
 * @max_spi_hz:		fastest SPI clock
 */
struct adxc1500_chip_info {
	const char *name;
	u16 prod_id;
	const struct iio_chan_spec *channels;
	unsigned int num_channels;
	const unsigned long *scan_masks;
	unsigned int num_accel_axes;
	int accel_scale[2];
	int anglvel_scale[2];
	int temp_scale;
	int temp_offset;
	unsigned int int_clk_hz;
	unsigned int max_dec_rate;
	const int *odr_avail;
	unsigned int num_odr_avail;
	const int *lpf_hz;
	unsigned int num_lpf;
	unsigned int boot_ms;
	unsigned int self_test_ms;
	u32 default_spi_hz;
	u32 max_spi_hz;
};

/* DRDY timestamps kept for the trigger handler, see adxc1500_sample_time() */
#define ADXC1500_DRDY_RING			16
/* bursts the DATA_CNTR-to-DRDY offset is judged over, see adxc1500_cntr_offset() */
#define ADXC1500_CNTR_WINDOW			8
/* DATA_CNTR reads that narrow a lone burst's interval, see adxc1500_cntr_narrow() */
#define ADXC1500_CNTR_NARROW_TRIES		3

/**
 * struct adxc1500_state - driver state, in iio_priv()
 * @spi:		the device
 * @info:		the detected part
 * @trig:		own data-ready trigger, NULL without an interrupt
 * @orientation:	mount matrix from the firmware
 * @serial:		SERIAL_NUM, read once at probe: it names the part
 * @lock:		serialises register access: protects @reg_tx, @reg_rx,
 *			@reg_xfer and the cached configuration below, which
 *			always holds what the part was last verified to hold
 * @config:		cached CONFIG
 * @dec_rate:		cached DEC_RATE
 * @filt_ctrl:		cached FILT_CTRL
 * @bias:		cached bias trims, by scan index
 * @last_cntr:		DATA_CNTR of the last good burst; the trigger handler
 *			is its only user and never runs concurrently with itself
 * @cntr_valid:		@last_cntr holds a value of this buffer session
 * @drdy_seq:		DRDY interrupts seen, written by the hard handler only
 * @drdy_ts:		their timestamps, by @drdy_seq modulo the ring size
 * @cntr_seq_lo:	lowest DATA_CNTR minus @drdy_seq (mod 2^16) each of
 *			the last bursts allows; trigger handler only
 * @cntr_seq_hi:	highest such offset each of them allows
 * @cntr_seq_n:		bursts of this buffer session, for the two above
 * @counters:		error and sample counters, read through debugfs
 * @reg_xfer:		register access: command frame, then two NOP frames
 * @burst_xfer:		burst: command frame, then the 16-byte answer
 * @burst_msg:		the preallocated burst message
 * @scan:		one sample, timestamp slot included
 * @reg_tx:		register frames out, DMA-safe
 * @reg_rx:		register frames in
 * @burst_rx:		burst answer, DMA-safe and apart from @reg_rx as the
 *			trigger handler runs without @lock
 * @burst_tx:		burst command frame
 * @burst_frame_rx:	answer that comes with @burst_tx
 */
struct adxc1500_state {
	struct spi_device *spi;
	const struct adxc1500_chip_info *info;
	struct iio_trigger *trig;
	struct iio_mount_matrix orientation;
	u16 serial;
	/* Register access and the configuration cache, see above */
	struct mutex lock;
	u16 config;
	u16 dec_rate;
	u16 filt_ctrl;
	s16 bias[ADXC1500_NUM_BIAS];
	u16 last_cntr;
	bool cntr_valid;
	atomic_t drdy_seq;
	s64 drdy_ts[ADXC1500_DRDY_RING];
	u16 cntr_seq_lo[ADXC1500_CNTR_WINDOW];
	u16 cntr_seq_hi[ADXC1500_CNTR_WINDOW];
	unsigned int cntr_seq_n;
	atomic_long_t counters[ADXC1500_CNT_NUM];
	struct spi_transfer reg_xfer[3];
	struct spi_transfer burst_xfer[2];
	struct spi_message burst_msg;
	/* Five 16-bit channels, padding, then the s64 timestamp: 24 bytes */
	__be16 scan[12] __aligned(8);
	__be32 reg_tx[3] __aligned(IIO_DMA_MINALIGN);
	__be32 reg_rx[3];
	__be16 burst_rx[ADXC1500_BURST_WORDS] __aligned(IIO_DMA_MINALIGN);
	__be32 burst_tx;
	__be32 burst_frame_rx;
};

static void adxc1500_count(struct adxc1500_state *st, enum adxc1500_counter c)
{
	atomic_long_inc(&st->counters[c]);
}

/* ---- channels and parts ---- */

static const struct iio_mount_matrix *
adxc1500_get_mount_matrix(const struct iio_dev *indio_dev,
			  const struct iio_chan_spec *chan)
{
	struct adxc1500_state *st = iio_priv(indio_dev);

	return &st->orientation;
}

static const struct iio_chan_spec_ext_info adxc1500_accel_ext_info[] = {
	IIO_MOUNT_MATRIX(IIO_SHARED_BY_TYPE, adxc1500_get_mount_matrix),
	{ }
};

#define ADXC1500_SHARED_BY_ALL					\
	.info_mask_shared_by_all =				\
		BIT(IIO_CHAN_INFO_SAMP_FREQ) |			\
		BIT(IIO_CHAN_INFO_LOW_PASS_FILTER_3DB_FREQUENCY),	\
	.info_mask_shared_by_all_available =			\
		BIT(IIO_CHAN_INFO_SAMP_FREQ) |			\
		BIT(IIO_CHAN_INFO_LOW_PASS_FILTER_3DB_FREQUENCY)

#define ADXC1500_SCAN_TYPE {					\
	.sign = 's',						\
	.realbits = 16,						\
	.storagebits = 16,					\
	.endianness = IIO_BE,					\
}

#define ADXC1500_ACCEL_CHAN(_axis, _reg, _idx) {		\
	.type = IIO_ACCEL,					\
	.modified = 1,						\
	.channel2 = IIO_MOD_##_axis,				\
	.address = (_reg),					\
	.info_mask_separate = BIT(IIO_CHAN_INFO_RAW) |		\
			      BIT(IIO_CHAN_INFO_CALIBBIAS),	\
	.info_mask_shared_by_type = BIT(IIO_CHAN_INFO_SCALE),	\
	ADXC1500_SHARED_BY_ALL,					\
	.scan_index = (_idx),					\
	.scan_type = ADXC1500_SCAN_TYPE,			\
	.ext_info = adxc1500_accel_ext_info,			\
}

#define ADXC1500_GYRO_CHAN {					\
	.type = IIO_ANGL_VEL,					\
	.modified = 1,						\
	.channel2 = IIO_MOD_Z,					\
	.address = ADXC1500_GYRO_Z_OUT_REG,			\
	.info_mask_separate = BIT(IIO_CHAN_INFO_RAW) |		\
			      BIT(IIO_CHAN_INFO_CALIBBIAS),	\
	.info_mask_shared_by_type = BIT(IIO_CHAN_INFO_SCALE),	\
	ADXC1500_SHARED_BY_ALL,					\
	.scan_index = ADXC1500_SCAN_GYRO_Z,			\
	.scan_type = ADXC1500_SCAN_TYPE,			\
}

#define ADXC1500_TEMP_CHAN {					\
	.type = IIO_TEMP,					\
	.address = ADXC1500_TEMP_OUT_REG,			\
	.info_mask_separate = BIT(IIO_CHAN_INFO_RAW) |		\
			      BIT(IIO_CHAN_INFO_SCALE) |	\
			      BIT(IIO_CHAN_INFO_OFFSET),	\
	ADXC1500_SHARED_BY_ALL,					\
	.scan_index = ADXC1500_SCAN_TEMP,			\
	.scan_type = ADXC1500_SCAN_TYPE,			\
}

static const struct iio_chan_spec adxc1500_channels[] = {
	ADXC1500_ACCEL_CHAN(X, ADXC1500_ACCEL_X_OUT_REG, ADXC1500_SCAN_ACCEL_X),
	ADXC1500_ACCEL_CHAN(Y, ADXC1500_ACCEL_Y_OUT_REG, ADXC1500_SCAN_ACCEL_Y),
	ADXC1500_GYRO_CHAN,
	ADXC1500_TEMP_CHAN,
	IIO_CHAN_SOFT_TIMESTAMP(ADXC1500_SCAN_TIMESTAMP),
};

static const struct iio_chan_spec adxc1501_channels[] = {
	ADXC1500_ACCEL_CHAN(X, ADXC1500_ACCEL_X_OUT_REG, ADXC1500_SCAN_ACCEL_X),
	ADXC1500_ACCEL_CHAN(Y, ADXC1500_ACCEL_Y_OUT_REG, ADXC1500_SCAN_ACCEL_Y),
	ADXC1500_ACCEL_CHAN(Z, ADXC1500_ACCEL_Z_OUT_REG, ADXC1500_SCAN_ACCEL_Z),
	ADXC1500_GYRO_CHAN,
	ADXC1500_TEMP_CHAN,
	IIO_CHAN_SOFT_TIMESTAMP(ADXC1500_SCAN_TIMESTAMP),
};

static const unsigned long adxc1500_scan_masks[] = {
	BIT(ADXC1500_SCAN_ACCEL_X) | BIT(ADXC1500_SCAN_ACCEL_Y) |
	BIT(ADXC1500_SCAN_GYRO_Z) | BIT(ADXC1500_SCAN_TEMP),
	0
};

static const unsigned long adxc1501_scan_masks[] = {
	BIT(ADXC1500_SCAN_ACCEL_X) | BIT(ADXC1500_SCAN_ACCEL_Y) |
	BIT(ADXC1500_SCAN_ACCEL_Z) | BIT(ADXC1500_SCAN_GYRO_Z) |
	BIT(ADXC1500_SCAN_TEMP),
	0
};

/* int_clk_hz / (DEC_RATE + 1) for the DEC_RATE values that divide exactly */
static const int adxc1500_odr_avail[] = {
	4000, 2000, 1000, 500, 250, 200, 100, 50, 25, 20, 10, 5, 2, 1,
};

/* By FILT_CTRL value */
static const int adxc1500_lpf_hz[] = { 0, 200, 100, 50, 25 };

/*
 * accel: 16384 LSB/g, so 9.80665 / 16384 = 0.000598550 m/s^2 per LSB
 * gyro:  80 LSB/(deg/s), so (pi / 180) / 80 = 0.000218166 rad/s per LSB
 * temp:  0.004 degree C per LSB and 0 LSB = 25 degree C, so 4 milli degree C
 *        per LSB and an offset of 25 / 0.004 = 6250 LSB
 */
static const struct adxc1500_chip_info adxc1500_chip_info[] = {
	[ADXC1500] = {
		.name = "adxc1500",
		.prod_id = 1500,
		.channels = adxc1500_channels,
		.num_channels = ARRAY_SIZE(adxc1500_channels),
		.scan_masks = adxc1500_scan_masks,
		.num_accel_axes = 2,
		.accel_scale = { 0, 598550 },
		.anglvel_scale = { 0, 218166 },
		.temp_scale = 4,
		.temp_offset = 6250,
		.int_clk_hz = 4000,
		.max_dec_rate = 3999,
		.odr_avail = adxc1500_odr_avail,
		.num_odr_avail = ARRAY_SIZE(adxc1500_odr_avail),
		.lpf_hz = adxc1500_lpf_hz,
		.num_lpf = ARRAY_SIZE(adxc1500_lpf_hz),
		.boot_ms = 50,
		.self_test_ms = 20,
		.default_spi_hz = 4 * HZ_PER_MHZ,
		.max_spi_hz = 8 * HZ_PER_MHZ,
	},
	[ADXC1501] = {
		.name = "adxc1501",
		.prod_id = 1501,
		.channels = adxc1501_channels,
		.num_channels = ARRAY_SIZE(adxc1501_channels),
		.scan_masks = adxc1501_scan_masks,
		.num_accel_axes = 3,
		.accel_scale = { 0, 598550 },
		.anglvel_scale = { 0, 218166 },
		.temp_scale = 4,
		.temp_offset = 6250,
		.int_clk_hz = 4000,
		.max_dec_rate = 3999,
		.odr_avail = adxc1500_odr_avail,
		.num_odr_avail = ARRAY_SIZE(adxc1500_odr_avail),
		.lpf_hz = adxc1500_lpf_hz,
		.num_lpf = ARRAY_SIZE(adxc1500_lpf_hz),
		.boot_ms = 50,
		.self_test_ms = 20,
		.default_spi_hz = 4 * HZ_PER_MHZ,
		.max_spi_hz = 8 * HZ_PER_MHZ,
	},
};

/* ---- link layer ---- */

/* 0xA XOR the seven nibbles of bits 31..4 (polynomial x^4 + 1) */
static u8 adxc1500_crc4(u32 frame)
{
	u8 crc = ADXC1500_SPI_CRC_INIT;
	unsigned int shift;

	for (shift = 4; shift < 32; shift += 4)
		crc ^= (frame >> shift) & 0xF;

	return crc;
}

static __be32 adxc1500_frame_finish(u32 frame)
{
	frame |= FIELD_PREP(ADXC1500_SPI_CRC_MSK, adxc1500_crc4(frame));

	return cpu_to_be32(frame);
}

static __be32 adxc1500_read_frame(u8 addr)
{
	return adxc1500_frame_finish(FIELD_PREP(ADXC1500_SPI_ADDR_MSK, addr));
}

static __be32 adxc1500_write_frame(u8 addr, u16 val)
{
	return adxc1500_frame_finish(FIELD_PREP(ADXC1500_SPI_ADDR_MSK, addr) |
				     ADXC1500_SPI_WRITE_MSK |
				     FIELD_PREP(ADXC1500_SPI_DATA_MSK, val));
}

static bool adxc1500_crc4_ok(u32 frame)
{
	return FIELD_GET(ADXC1500_SPI_CRC_MSK, frame) == adxc1500_crc4(frame);
}

/* Flags of one register access */
#define ADXC1500_XFER_WRITE		BIT(0)	/* a write of @val, else a read */
#define ADXC1500_XFER_IN_FAULT		BIT(1)	/* accept SV=NOK answers too */

/*
 * One access: the command frame, then two NOP frames. The first NOP brings
 * the answer to the command, the second the answer to the first NOP, whose
 * transaction counter must be one more: that proves no frame was lost
 * without depending on what came before this message.
 *
 * Returns -ECOMM when the controller fails, -EAGAIN while the part boots
 * (SV=INIT), -EREMOTEIO on a device fault (SV=NOK) unless the flags have
 * ADXC1500_XFER_IN_FAULT, -EIO when the part refused the frame (SV=SPI
 * error) and -EBADMSG when the answer is corrupt or a frame was lost.
 */
static int adxc1500_xfer_once(struct adxc1500_state *st, u8 addr, u16 val,
			      u16 *out, unsigned int flags)
{
	struct device *dev = &st->spi->dev;
	u32 ans, next;
	int ret;

	lockdep_assert_held(&st->lock);

	if (flags & ADXC1500_XFER_WRITE)
		st->reg_tx[0] = adxc1500_write_frame(addr, val);
	else
		st->reg_tx[0] = adxc1500_read_frame(addr);
	st->reg_tx[1] = adxc1500_read_frame(ADXC1500_NOP_REG);
	st->reg_tx[2] = st->reg_tx[1];

	ret = spi_sync_transfer(st->spi, st->reg_xfer, ARRAY_SIZE(st->reg_xfer));
	if (ret) {
		adxc1500_count(st, ADXC1500_CNT_SPI);
		dev_warn_ratelimited(dev, "SPI transfer failed: %d\n", ret);
		return -ECOMM;
	}

	ans = be32_to_cpu(st->reg_rx[1]);
	next = be32_to_cpu(st->reg_rx[2]);
	if (!adxc1500_crc4_ok(ans) || !adxc1500_crc4_ok(next)) {
		adxc1500_count(st, ADXC1500_CNT_CRC);
		dev_warn_ratelimited(dev, "CRC-4 error in answer to 0x%02x: 0x%08x 0x%08x\n",
				     addr, ans, next);
		return -EBADMSG;
	}

	switch (FIELD_GET(ADXC1500_SPI_SV_MSK, ans)) {
	case ADXC1500_SV_INIT:
		return -EAGAIN;
	case ADXC1500_SV_SPI_ERROR:
		/* Our frame was refused: bad CRC on the wire or a bad address */
		adxc1500_count(st, ADXC1500_CNT_SV);
		dev_warn_ratelimited(dev, "SPI error state for 0x%02x\n", addr);
		return -EIO;
	case ADXC1500_SV_NOK:
		if (flags & ADXC1500_XFER_IN_FAULT)
			break;
		adxc1500_count(st, ADXC1500_CNT_SV);
		dev_warn_ratelimited(dev, "device fault state (read STATUS)\n");
		return -EREMOTEIO;
	default:
		break;
	}

	if (FIELD_GET(ADXC1500_SPI_ADDR_MSK, ans) != addr ||
	    FIELD_GET(ADXC1500_SPI_TC_MSK, next) !=
	    ((FIELD_GET(ADXC1500_SPI_TC_MSK, ans) + 1) & 3)) {
		adxc1500_count(st, ADXC1500_CNT_SPI);
		dev_warn_ratelimited(dev, "lost frame for 0x%02x: 0x%08x 0x%08x\n",
				     addr, ans, next);
		return -EBADMSG;
	}

	*out = FIELD_GET(ADXC1500_SPI_DATA_MSK, ans);

	return 0;
}

/*
 * One retry when the link garbled a frame (the part's SPI error state, a
 * CRC, counter or echo mismatch): the part ignored or we lost just that
 * frame. A failing controller or a faulty part is not helped by a retry.
 */
static int adxc1500_xfer(struct adxc1500_state *st, u8 addr, u16 val,
			 u16 *out, unsigned int flags)
{
	int ret;

	ret = adxc1500_xfer_once(st, addr, val, out, flags);
	if (ret == -EIO || ret == -EBADMSG || ret == -EAGAIN)
		ret = adxc1500_xfer_once(st, addr, val, out, flags);

	return ret ? -EIO : 0;
}

/*
 * The register accessors below all need st->lock held: it guards the frame
 * buffers, and the answers are pipelined across frames.
 */
static int adxc1500_read_reg(struct adxc1500_state *st, u8 reg, u16 *val)
{
	return adxc1500_xfer(st, reg, 0, val, 0);
}

/* Clear on read; allowed in the fault state, which is when it matters */
static int adxc1500_read_status(struct adxc1500_state *st, u16 *status)
{
	return adxc1500_xfer(st, ADXC1500_STATUS_REG, 0, status,
			     ADXC1500_XFER_IN_FAULT);
}

/* The answer to a write is what the register now holds */
static int adxc1500_write_verified(struct adxc1500_state *st, u8 reg, u16 val,
				   unsigned int flags)
{
	u16 readback;
	int ret;

	ret = adxc1500_xfer(st, reg, val, &readback,
			    flags | ADXC1500_XFER_WRITE);
	if (ret)
		return ret;

	if (readback != val) {
		dev_err(&st->spi->dev,
			"write of 0x%04x to 0x%02x not taken: reads 0x%04x\n",
			val, reg, readback);
		return -EIO;
	}

	return 0;
}

static int adxc1500_write_reg(struct adxc1500_state *st, u8 reg, u16 val)
{
	return adxc1500_write_verified(st, reg, val, 0);
}

/* For what must work in the part's fault state most of all: stopping DRDY */
static int adxc1500_write_reg_in_fault(struct adxc1500_state *st, u8 reg,
				       u16 val)
{
	return adxc1500_write_verified(st, reg, val, ADXC1500_XFER_IN_FAULT);
}

/* COMMAND is write-only: its echo is 0 and no readback */
static int adxc1500_command(struct adxc1500_state *st, u16 cmd)
{
	u16 echo;

	return adxc1500_xfer(st, ADXC1500_COMMAND_REG, cmd, &echo,
			     ADXC1500_XFER_WRITE);
}

/* ---- part bring-up ---- */

/*
 * The part answers SV=INIT for boot_ms after a reset. Poll with NOP reads,
 * which change nothing, until it is up or three boot times have passed.
 */
static int adxc1500_wait_ready(struct adxc1500_state *st)
{
	unsigned int boot_ms = st->info->boot_ms;
	unsigned long timeout = jiffies + msecs_to_jiffies(3 * boot_ms);
	u16 nop;
	int ret;

	for (;;) {
		ret = adxc1500_xfer_once(st, ADXC1500_NOP_REG, 0, &nop,
					 ADXC1500_XFER_IN_FAULT);
		if (ret != -EAGAIN && ret != -EBADMSG)
			return ret;
		if (time_after(jiffies, timeout))
			return -ETIMEDOUT;
		fsleep(boot_ms * USEC_PER_MSEC / 10);
	}
}

static int adxc1500_reset(struct adxc1500_state *st)
{
	struct device *dev = &st->spi->dev;
	u16 status;
	int ret;

	guard(mutex)(&st->lock);

	/*
	 * The part resets on this frame: the answer that would carry its echo
	 * comes from a booting part, so send it alone and do not check it.
	 */
	st->reg_tx[0] = adxc1500_write_frame(ADXC1500_COMMAND_REG,
					     ADXC1500_COMMAND_RESET_MSK);
	ret = spi_write(st->spi, &st->reg_tx[0], sizeof(st->reg_tx[0]));
	if (ret)
		return dev_err_probe(dev, ret, "failed to send reset\n");

	msleep(st->info->boot_ms);

	ret = adxc1500_wait_ready(st);
	if (ret)
		return dev_err_probe(dev, ret, "part did not boot after reset\n");

	ret = adxc1500_read_status(st, &status);
	if (ret)
		return dev_err_probe(dev, ret, "failed to read STATUS after reset\n");

	if (!(status & ADXC1500_STATUS_BOOT_MSK))
		dev_warn(dev, "STATUS 0x%04x: no BOOT flag after reset\n", status);

	return 0;
}

static int adxc1500_identify(struct adxc1500_state *st)
{
	struct device *dev = &st->spi->dev;
	unsigned int i;
	u16 prod_id;
	int ret;

	scoped_guard(mutex, &st->lock)
		ret = adxc1500_read_reg(st, ADXC1500_PROD_ID_REG, &prod_id);
	if (ret)
		return dev_err_probe(dev, ret, "failed to read PROD_ID\n");

	for (i = 0; i < ARRAY_SIZE(adxc1500_chip_info); i++)
		if (adxc1500_chip_info[i].prod_id == prod_id)
			break;

	if (i == ARRAY_SIZE(adxc1500_chip_info))
		return dev_err_probe(dev, -ENODEV, "unknown PROD_ID %u (0x%04x)\n",
				     prod_id, prod_id);

	if (&adxc1500_chip_info[i] != st->info)
		dev_warn(dev, "firmware says %s, PROD_ID says %s: using %s\n",
			 st->info->name, adxc1500_chip_info[i].name,
			 adxc1500_chip_info[i].name);

	st->info = &adxc1500_chip_info[i];

	return 0;
}

/*
 * A calibration belongs to one part: userspace matches it against this
 * serial. The firmware revision only goes to the log.
 */
static int adxc1500_read_serial(struct adxc1500_state *st)
{
	struct device *dev = &st->spi->dev;
	u16 fw_rev;
	int ret;

	guard(mutex)(&st->lock);

	ret = adxc1500_read_reg(st, ADXC1500_SERIAL_NUM_REG, &st->serial);
	if (ret)
		return dev_err_probe(dev, ret, "failed to read SERIAL_NUM\n");

	ret = adxc1500_read_reg(st, ADXC1500_FW_REV_REG, &fw_rev);
	if (ret)
		return dev_err_probe(dev, ret, "failed to read FW_REV\n");

	dev_dbg(dev, "%s serial %04x, firmware %x.%02x\n", st->info->name,
		st->serial, fw_rev >> 8, fw_rev & 0xFF);

	return 0;
}

static int adxc1500_self_test(struct adxc1500_state *st)
{
	struct device *dev = &st->spi->dev;
	u16 status;
	int ret;

	guard(mutex)(&st->lock);

	ret = adxc1500_command(st, ADXC1500_COMMAND_SELF_TEST_MSK);
	if (ret)
		return dev_err_probe(dev, ret, "failed to start self-test\n");

	msleep(st->info->self_test_ms);

	/* Reading STATUS also clears what the reset and the test left there */
	ret = adxc1500_read_status(st, &status);
	if (ret)
		return dev_err_probe(dev, ret, "failed to read self-test result\n");

	if (status & ADXC1500_STATUS_SELF_TEST_MSK)
		return dev_err_probe(dev, -EIO, "self-test failed, STATUS 0x%04x\n",
				     status);

	return 0;
}

/*
 * Fill the cache from the part and set the DRDY polarity to the interrupt's,
 * so that resume can put back exactly this.
 */
static int adxc1500_init_config(struct adxc1500_state *st, int irq)
{
	struct device *dev = &st->spi->dev;
	unsigned int i;
	u16 val, config;
	int ret;

	guard(mutex)(&st->lock);

	ret = adxc1500_read_reg(st, ADXC1500_DEC_RATE_REG, &st->dec_rate);
	if (ret)
		return dev_err_probe(dev, ret, "failed to read DEC_RATE\n");

	ret = adxc1500_read_reg(st, ADXC1500_FILT_CTRL_REG, &st->filt_ctrl);
	if (ret)
		return dev_err_probe(dev, ret, "failed to read FILT_CTRL\n");

	for (i = 0; i < ADXC1500_NUM_BIAS; i++) {
		if (i == ADXC1500_SCAN_ACCEL_Z && st->info->num_accel_axes < 3)
			continue;
		ret = adxc1500_read_reg(st, adxc1500_bias_reg[i], &val);
		if (ret)
			return dev_err_probe(dev, ret, "failed to read bias 0x%02x\n",
					     adxc1500_bias_reg[i]);
		st->bias[i] = (s16)val;
	}

	config = 0;
	if (irq > 0) {
		u32 type = irq_get_trigger_type(irq);

		if (type != IRQ_TYPE_EDGE_FALLING && type != IRQ_TYPE_LEVEL_LOW)
			config |= ADXC1500_CONFIG_DRDY_POL_MSK;
	} else {
		config |= ADXC1500_CONFIG_DRDY_POL_MSK;
	}

	ret = adxc1500_write_reg(st, ADXC1500_CONFIG_REG, config);
	if (ret)
		return dev_err_probe(dev, ret, "failed to write CONFIG\n");
	st->config = config;

	return 0;
}

/* ---- IIO interface ---- */

static int adxc1500_read_out(struct iio_dev *indio_dev,
			     const struct iio_chan_spec *chan, int *val)
{
	struct adxc1500_state *st = iio_priv(indio_dev);
	u16 raw;
	int ret;

	if (!adxc1500_claim_direct(indio_dev))
		return -EBUSY;

	scoped_guard(mutex, &st->lock)
		ret = adxc1500_read_reg(st, chan->address, &raw);

	adxc1500_release_direct(indio_dev);
	if (ret)
		return ret;

	*val = sign_extend32(raw, 15);

	return IIO_VAL_INT;
}

static int adxc1500_read_raw(struct iio_dev *indio_dev,
			     const struct iio_chan_spec *chan,
			     int *val, int *val2, long mask)
{
	struct adxc1500_state *st = iio_priv(indio_dev);
	const struct adxc1500_chip_info *info = st->info;
	u64 odr_uhz;
	u32 rem;

	switch (mask) {
	case IIO_CHAN_INFO_RAW:
		return adxc1500_read_out(indio_dev, chan, val);
	case IIO_CHAN_INFO_SCALE:
		switch (chan->type) {
		case IIO_ACCEL:
			*val = info->accel_scale[0];
			*val2 = info->accel_scale[1];
			return IIO_VAL_INT_PLUS_NANO;
		case IIO_ANGL_VEL:
			*val = info->anglvel_scale[0];
			*val2 = info->anglvel_scale[1];
			return IIO_VAL_INT_PLUS_NANO;
		case IIO_TEMP:
			*val = info->temp_scale;
			return IIO_VAL_INT;
		default:
			return -EINVAL;
		}
	case IIO_CHAN_INFO_OFFSET:
		*val = info->temp_offset;
		return IIO_VAL_INT;
	case IIO_CHAN_INFO_CALIBBIAS: {
		guard(mutex)(&st->lock);
		*val = st->bias[chan->scan_index];
		return IIO_VAL_INT;
	}
	case IIO_CHAN_INFO_SAMP_FREQ: {
		guard(mutex)(&st->lock);
		odr_uhz = div_u64((u64)info->int_clk_hz * MICROHZ_PER_HZ,
				  st->dec_rate + 1U);
		*val = div_u64_rem(odr_uhz, MICROHZ_PER_HZ, &rem);
		*val2 = rem;
		return IIO_VAL_INT_PLUS_MICRO;
	}
	case IIO_CHAN_INFO_LOW_PASS_FILTER_3DB_FREQUENCY: {
		guard(mutex)(&st->lock);
		if (st->filt_ctrl >= info->num_lpf)
			return -EINVAL;
		*val = info->lpf_hz[st->filt_ctrl];
		return IIO_VAL_INT;
	}
	default:
		return -EINVAL;
	}
}

static int adxc1500_set_odr(struct adxc1500_state *st, int val, int val2)
{
	const struct adxc1500_chip_info *info = st->info;
	u64 odr_uhz = (u64)val * MICROHZ_PER_HZ + (u64)val2;
	u64 div;
	u16 dec;
	int ret;

	if (val < 0 || val2 < 0 || !odr_uhz)
		return -EINVAL;

	div = DIV_ROUND_CLOSEST_ULL((u64)info->int_clk_hz * MICROHZ_PER_HZ, odr_uhz);
	dec = (u16)clamp_t(u64, div, 1, info->max_dec_rate + 1U) - 1;

	guard(mutex)(&st->lock);
	ret = adxc1500_write_reg(st, ADXC1500_DEC_RATE_REG, dec);
	if (ret)
		return ret;
	st->dec_rate = dec;

	return 0;
}

static int adxc1500_set_lpf(struct adxc1500_state *st, int hz)
{
	const struct adxc1500_chip_info *info = st->info;
	unsigned int i;
	int ret;

	for (i = 0; i < info->num_lpf; i++)
		if (info->lpf_hz[i] == hz)
			break;
	if (i == info->num_lpf)
		return -EINVAL;

	guard(mutex)(&st->lock);
	ret = adxc1500_write_reg(st, ADXC1500_FILT_CTRL_REG, i);
	if (ret)
		return ret;
	st->filt_ctrl = i;

	return 0;
}

static int adxc1500_set_bias(struct adxc1500_state *st,
			     const struct iio_chan_spec *chan, int val)
{
	int ret;

	if (val < S16_MIN || val > S16_MAX)
		return -EINVAL;

	guard(mutex)(&st->lock);
	ret = adxc1500_write_reg(st, adxc1500_bias_reg[chan->scan_index],
				 (u16)val);
	if (ret)
		return ret;
	st->bias[chan->scan_index] = (s16)val;

	return 0;
}

static int adxc1500_write_raw(struct iio_dev *indio_dev,
			      const struct iio_chan_spec *chan,
			      int val, int val2, long mask)
{
	struct adxc1500_state *st = iio_priv(indio_dev);

	switch (mask) {
	case IIO_CHAN_INFO_CALIBBIAS:
		return adxc1500_set_bias(st, chan, val);
	case IIO_CHAN_INFO_SAMP_FREQ:
		return adxc1500_set_odr(st, val, val2);
	case IIO_CHAN_INFO_LOW_PASS_FILTER_3DB_FREQUENCY:
		if (val2)
			return -EINVAL;
		return adxc1500_set_lpf(st, val);
	default:
		return -EINVAL;
	}
}

static int adxc1500_write_raw_get_fmt(struct iio_dev *indio_dev,
				      struct iio_chan_spec const *chan,
				      long mask)
{
	switch (mask) {
	case IIO_CHAN_INFO_SAMP_FREQ:
		return IIO_VAL_INT_PLUS_MICRO;
	default:
		return IIO_VAL_INT;
	}
}

static int adxc1500_read_avail(struct iio_dev *indio_dev,
			       struct iio_chan_spec const *chan,
			       const int **vals, int *type, int *length,
			       long mask)
{
	struct adxc1500_state *st = iio_priv(indio_dev);

	switch (mask) {
	case IIO_CHAN_INFO_SAMP_FREQ:
		*vals = st->info->odr_avail;
		*length = st->info->num_odr_avail;
		*type = IIO_VAL_INT;
		return IIO_AVAIL_LIST;
	case IIO_CHAN_INFO_LOW_PASS_FILTER_3DB_FREQUENCY:
		*vals = st->info->lpf_hz;
		*length = st->info->num_lpf;
		*type = IIO_VAL_INT;
		return IIO_AVAIL_LIST;
	default:
		return -EINVAL;
	}
}

static int adxc1500_reg_access(struct iio_dev *indio_dev, unsigned int reg,
			       unsigned int writeval, unsigned int *readval)
{
	struct adxc1500_state *st = iio_priv(indio_dev);
	u16 val;
	int ret;

	if (reg > ADXC1500_MAX_REG || writeval > U16_MAX)
		return -EINVAL;

	guard(mutex)(&st->lock);

	if (!readval) {
		if (reg == ADXC1500_COMMAND_REG)
			return adxc1500_command(st, writeval);
		return adxc1500_write_reg(st, reg, writeval);
	}

	if (reg == ADXC1500_STATUS_REG)
		ret = adxc1500_read_status(st, &val);
	else
		ret = adxc1500_read_reg(st, reg, &val);
	if (ret)
		return ret;
	*readval = val;

	return 0;
}

/* Documentation/ABI/testing/sysfs-bus-iio: a hex string, two digits a byte */
static ssize_t serialnumber_show(struct device *dev,
				 struct device_attribute *attr, char *buf)
{
	struct adxc1500_state *st = iio_priv(dev_to_iio_dev(dev));

	return sysfs_emit(buf, "%04x\n", st->serial);
}
static IIO_DEVICE_ATTR_RO(serialnumber, 0);

static struct attribute *adxc1500_attrs[] = {
	&iio_dev_attr_serialnumber.dev_attr.attr,
	NULL
};

static const struct attribute_group adxc1500_attr_group = {
	.attrs = adxc1500_attrs,
};

static const struct iio_info adxc1500_iio_info = {
	.attrs = &adxc1500_attr_group,
	.read_raw = adxc1500_read_raw,
	.write_raw = adxc1500_write_raw,
	.write_raw_get_fmt = adxc1500_write_raw_get_fmt,
	.read_avail = adxc1500_read_avail,
	.debugfs_reg_access = adxc1500_reg_access,
};

/* ---- buffer and trigger ---- */

static void adxc1500_burst_fault(struct adxc1500_state *st, u16 status)
{
	u16 latched;

	adxc1500_count(st, ADXC1500_CNT_STATUS);
	dev_warn_ratelimited(&st->spi->dev, "sample dropped, STATUS 0x%04x\n",
			     status);

	/* A burst leaves STATUS alone; clear it so a passing fault passes */
	guard(mutex)(&st->lock);
	adxc1500_read_status(st, &latched);
}

/*
 * DRDY, hard interrupt context: stamp it, then start the trigger. IIO skips
 * the trigger while the previous sample is still being read, so the stamp is
 * kept here for every DRDY, not only for those that start the handler.
 */
static irqreturn_t adxc1500_drdy_irq(int irq, void *data)
{
	struct iio_dev *indio_dev = data;
	struct adxc1500_state *st = iio_priv(indio_dev);
	unsigned int seq = atomic_read(&st->drdy_seq) + 1;

	WRITE_ONCE(st->drdy_ts[seq % ADXC1500_DRDY_RING],
		   iio_get_time_ns(indio_dev));
	atomic_set_release(&st->drdy_seq, seq);
	iio_trigger_poll(st->trig);

	return IRQ_HANDLED;
}

/*
 * The time of the sample a burst brought is the DRDY of that sample, which
 * is not the one that started the handler (pf->timestamp) when the handler
 * ran late. DATA_CNTR names the sample, @drdy_seq counts DRDYs, and the two
 * differ by a constant offset for as long as no DRDY is missed. A burst read
 * between DRDY counts @seq_before and @seq_after brought the sample of one
 * of DRDYs @seq_before ... @seq_after + 1 (the last: latched, its interrupt
 * not handled yet), so it bounds the offset to an interval. The usual burst,
 * no DRDY during it, brings the last counted DRDY's sample and the interval's
 * top is the offset; over the last few bursts the offset is then the lowest
 * top, as long as no burst's bottom lies above it. When one does the offset
 * moved (a missed DRDY, a reset) and the bursts before are forgotten.
 */
static u16 adxc1500_cntr_offset(struct adxc1500_state *st, u16 cntr,
				unsigned int seq_before, unsigned int seq_after)
{
	unsigned int i = st->cntr_seq_n % ADXC1500_CNTR_WINDOW;
	unsigned int n;
	s16 top = 0, bottom = S16_MIN;
	u16 lo, hi;

	lo = cntr - (u16)seq_after - 1;
	hi = cntr - (u16)seq_before;
	st->cntr_seq_lo[i] = lo;
	st->cntr_seq_hi[i] = hi;
	st->cntr_seq_n++;

	n = min_t(unsigned int, st->cntr_seq_n, ADXC1500_CNTR_WINDOW);
	for (i = 0; i < n; i++) {
		top = min_t(s16, top, (s16)(st->cntr_seq_hi[i] - hi));
		bottom = max_t(s16, bottom, (s16)(st->cntr_seq_lo[i] - hi));
	}
	if (top >= bottom)
		return hi + top;

	st->cntr_seq_lo[0] = lo;
	st->cntr_seq_hi[0] = hi;
	st->cntr_seq_n = 1;
	return hi;
}

/*
 * A burst alone in its session's window (the first, or the first after the
 * offset moved) has no other to narrow its interval, and when a DRDY came
 * during it the interval's top may name the DRDY before its sample's. A
 * DATA_CNTR read with no DRDY during it names the last counted DRDY's
 * sample, like the usual burst: add it to the window. A few tries, then the
 * burst stands alone; a failed read only costs the narrowing.
 */
static u16 adxc1500_cntr_narrow(struct adxc1500_state *st, u16 off)
{
	unsigned int before, after, tries;
	u16 cntr;
	int ret;

	for (tries = 0; tries < ADXC1500_CNTR_NARROW_TRIES; tries++) {
		before = atomic_read_acquire(&st->drdy_seq);
		scoped_guard(mutex, &st->lock)
			ret = adxc1500_read_reg(st, ADXC1500_DATA_CNTR_REG, &cntr);
		after = atomic_read_acquire(&st->drdy_seq);
		if (ret)
			break;
		if (before == after)
			return adxc1500_cntr_offset(st, cntr, before, after);
	}

	return off;
}

/* The nominal sample period, for a DRDY that is no longer in the ring */
static s64 adxc1500_period_ns(struct adxc1500_state *st)
{
	return div_u64((u64)(READ_ONCE(st->dec_rate) + 1U) * NSEC_PER_SEC,
		       st->info->int_clk_hz);
}

static s64 adxc1500_sample_time(struct adxc1500_state *st,
				unsigned int seq_before, unsigned int seq_after,
				u16 cntr, s64 read_end_ts)
{
	u16 off = adxc1500_cntr_offset(st, cntr, seq_before, seq_after);
	unsigned int seq, newest;
	s16 back;
	s64 ts;

	if (st->cntr_seq_n == 1 && seq_after != seq_before)
		off = adxc1500_cntr_narrow(st, off);
	back = (s16)((u16)seq_after - (u16)(cntr - off));

	/* latched before the burst, its interrupt not handled yet */
	if (back < 0)
		return read_end_ts;

	seq = seq_after - back;
	ts = READ_ONCE(st->drdy_ts[seq % ADXC1500_DRDY_RING]);
	/* the slot is good unless the ring came round to it meanwhile */
	newest = atomic_read_acquire(&st->drdy_seq);
	if (newest - seq < ADXC1500_DRDY_RING)
		return ts;

	ts = READ_ONCE(st->drdy_ts[newest % ADXC1500_DRDY_RING]);
	return ts - (s64)(newest - seq) * adxc1500_period_ns(st);
}

static irqreturn_t adxc1500_trigger_handler(int irq, void *p)
{
	struct iio_poll_func *pf = p;
	struct iio_dev *indio_dev = pf->indio_dev;
	struct adxc1500_state *st = iio_priv(indio_dev);
	bool own = iio_trigger_using_own(indio_dev);
	const struct iio_chan_spec *chan;
	unsigned int seq_before, seq_after;
	u16 crc, status, cntr;
	unsigned int i, n = 0;
	s64 ts, read_end_ts;
	u32 frame;
	int ret;

	seq_before = atomic_read_acquire(&st->drdy_seq);
	ret = spi_sync(st->spi, &st->burst_msg);
	read_end_ts = iio_get_time_ns(indio_dev);
	seq_after = atomic_read_acquire(&st->drdy_seq);
	if (ret) {
		adxc1500_count(st, ADXC1500_CNT_SPI);
		dev_warn_ratelimited(&st->spi->dev, "burst failed: %d\n", ret);
		goto out;
	}

	crc = crc_itu_t(0xFFFF, (const u8 *)st->burst_rx, ADXC1500_BURST_CRC_LEN);
	if (crc != be16_to_cpu(st->burst_rx[ADXC1500_BURST_CRC])) {
		adxc1500_count(st, ADXC1500_CNT_CRC);
		dev_warn_ratelimited(&st->spi->dev,
				     "burst CRC16 0x%04x, expected 0x%04x\n",
				     be16_to_cpu(st->burst_rx[ADXC1500_BURST_CRC]),
				     crc);
		goto out;
	}

	/* The counter is good even if the sample is not: keep it for gaps */
	cntr = be16_to_cpu(st->burst_rx[ADXC1500_BURST_DATA_CNTR]);
	if (st->cntr_valid && cntr != st->last_cntr &&
	    cntr != (u16)(st->last_cntr + 1))
		adxc1500_count(st, ADXC1500_CNT_GAPS);
	st->last_cntr = cntr;
	st->cntr_valid = true;
	ts = own ? adxc1500_sample_time(st, seq_before, seq_after, cntr,
					read_end_ts) : pf->timestamp;

	/*
	 * The command frame brought the answer to the frame before it: its
	 * state vector says whether the part is in its fault state. A corrupt
	 * answer says nothing about this sample, the CRC16 vouches for that.
	 */
	frame = be32_to_cpu(st->burst_frame_rx);
	if (adxc1500_crc4_ok(frame) &&
	    FIELD_GET(ADXC1500_SPI_SV_MSK, frame) == ADXC1500_SV_NOK) {
		adxc1500_count(st, ADXC1500_CNT_SV);
		dev_warn_ratelimited(&st->spi->dev,
				     "sample dropped, device fault state\n");
		goto out;
	}

	status = be16_to_cpu(st->burst_rx[ADXC1500_BURST_STATUS]);
	if (status & ADXC1500_STATUS_FAULT_MSK) {
		adxc1500_burst_fault(st, status);
		goto out;
	}

	for (i = 0; i < indio_dev->num_channels; i++) {
		chan = &indio_dev->channels[i];
		if (chan->scan_index == ADXC1500_SCAN_TIMESTAMP)
			continue;
		st->scan[n++] = st->burst_rx[adxc1500_burst_word_of_scan[chan->scan_index]];
	}

	/* A full buffer (a reader that fell behind) loses the sample: count it */
	if (adxc1500_push_to_buffers_with_ts(indio_dev, st->scan,
					     sizeof(st->scan), ts))
		adxc1500_count(st, ADXC1500_CNT_OVERFLOWS);
	else
		adxc1500_count(st, ADXC1500_CNT_SAMPLES);
out:
	iio_trigger_notify_done(indio_dev->trig);

	return IRQ_HANDLED;
}

/*
 * A new session has no previous sample to be continuous with. STATUS is not
 * cleared here: a fault latched since the last read is reported with the
 * first sample (and cleared then), and enabling needs no extra access.
 */
static int adxc1500_buffer_preenable(struct iio_dev *indio_dev)
{
	struct adxc1500_state *st = iio_priv(indio_dev);

	st->cntr_valid = false;
	st->cntr_seq_n = 0;

	return 0;
}

static const struct iio_buffer_setup_ops adxc1500_buffer_ops = {
	.preenable = adxc1500_buffer_preenable,
};

/*
 * DRDY pulses only while our own trigger is in use. A part in its fault
 * state (SV=NOK) still takes the write: stopping must work then most of all.
 */
static int adxc1500_set_trigger_state(struct iio_trigger *trig, bool enable)
{
	struct adxc1500_state *st = iio_trigger_get_drvdata(trig);
	u16 config;
	int ret;

	guard(mutex)(&st->lock);

	config = st->config & ~ADXC1500_CONFIG_DRDY_EN_MSK;
	if (enable)
		config |= ADXC1500_CONFIG_DRDY_EN_MSK;

	ret = adxc1500_write_reg_in_fault(st, ADXC1500_CONFIG_REG, config);
	if (ret && enable)
		return ret;

	/*
	 * The IIO core keeps a consumer attached to a trigger that fails to
	 * stop, so never fail that: DRDY pulses without a consumer do no harm.
	 */
	if (ret)
		dev_warn(&st->spi->dev, "failed to stop DRDY: %d\n", ret);
	st->config = config;

	return 0;
}

static const struct iio_trigger_ops adxc1500_trigger_ops = {
	.set_trigger_state = adxc1500_set_trigger_state,
	.validate_device = iio_trigger_validate_own_device,
};

static int adxc1500_trigger_setup(struct iio_dev *indio_dev, int irq)
{
	struct adxc1500_state *st = iio_priv(indio_dev);
	struct device *dev = &st->spi->dev;
	int ret;

	st->trig = devm_iio_trigger_alloc(dev, "%s-dev%d", indio_dev->name,
					  iio_device_id(indio_dev));
	if (!st->trig)
		return -ENOMEM;

	st->trig->ops = &adxc1500_trigger_ops;
	iio_trigger_set_drvdata(st->trig, st);

	/* The flags come from the firmware's interrupt description */
	ret = devm_request_irq(dev, irq, adxc1500_drdy_irq, 0,
			       indio_dev->name, indio_dev);
	if (ret)
		return dev_err_probe(dev, ret, "failed to request DRDY irq %d\n",
				     irq);

	ret = devm_iio_trigger_register(dev, st->trig);
	if (ret)
		return dev_err_probe(dev, ret, "failed to register trigger\n");

	/* Default only: other triggers (hrtimer, sysfs) stay allowed */
	indio_dev->trig = iio_trigger_get(st->trig);

	return 0;
}

static void adxc1500_prepare_xfers(struct adxc1500_state *st)
{
	const struct spi_delay cs_high = {
		.value = ADXC1500_SPI_CS_HIGH_US,
		.unit = SPI_DELAY_UNIT_USECS,
	};
	unsigned int i;

	for (i = 0; i < ARRAY_SIZE(st->reg_xfer); i++) {
		st->reg_xfer[i].tx_buf = &st->reg_tx[i];
		st->reg_xfer[i].rx_buf = &st->reg_rx[i];
		st->reg_xfer[i].len = sizeof(st->reg_tx[i]);
		st->reg_xfer[i].bits_per_word = 8;
		st->reg_xfer[i].cs_change = i + 1 < ARRAY_SIZE(st->reg_xfer);
		st->reg_xfer[i].cs_change_delay = cs_high;
	}

	/* The command never changes: build it once */
	st->burst_tx = adxc1500_read_frame(ADXC1500_BURST_CMD_REG);
	st->burst_xfer[0].tx_buf = &st->burst_tx;
	st->burst_xfer[0].rx_buf = &st->burst_frame_rx;
	st->burst_xfer[0].len = sizeof(st->burst_tx);
	st->burst_xfer[0].cs_change = 1;
	st->burst_xfer[0].cs_change_delay.value = ADXC1500_BURST_CS_HIGH_US;
	st->burst_xfer[0].cs_change_delay.unit = SPI_DELAY_UNIT_USECS;
	st->burst_xfer[1].rx_buf = st->burst_rx;
	st->burst_xfer[1].len = sizeof(st->burst_rx);
	spi_message_init_with_transfers(&st->burst_msg, st->burst_xfer,
					ARRAY_SIZE(st->burst_xfer));
}

/* ---- debugfs: identity, read from the part, and error counters ---- */

static int adxc1500_debugfs_read_reg(struct adxc1500_state *st, u8 reg,
				     u16 *val)
{
	guard(mutex)(&st->lock);

	return adxc1500_read_reg(st, reg, val);
}

static int adxc1500_show_serial_number(void *arg, u64 *val)
{
	u16 serial;
	int ret;

	ret = adxc1500_debugfs_read_reg(arg, ADXC1500_SERIAL_NUM_REG, &serial);
	if (ret)
		return ret;
	*val = serial;

	return 0;
}
DEFINE_DEBUGFS_ATTRIBUTE(adxc1500_serial_number_fops,
			 adxc1500_show_serial_number, NULL, "0x%.4llx\n");

static int adxc1500_show_product_id(void *arg, u64 *val)
{
	u16 prod_id;
	int ret;

	ret = adxc1500_debugfs_read_reg(arg, ADXC1500_PROD_ID_REG, &prod_id);
	if (ret)
		return ret;
	*val = prod_id;

	return 0;
}
DEFINE_DEBUGFS_ATTRIBUTE(adxc1500_product_id_fops,
			 adxc1500_show_product_id, NULL, "%llu\n");

/* FW_REV is BCD: 0x0102 is 1.02 */
static int adxc1500_firmware_revision_show(struct seq_file *s, void *unused)
{
	u16 rev;
	int ret;

	ret = adxc1500_debugfs_read_reg(s->private, ADXC1500_FW_REV_REG, &rev);
	if (ret)
		return ret;
	seq_printf(s, "%x.%02x\n", rev >> 8, rev & 0xFF);

	return 0;
}
DEFINE_SHOW_ATTRIBUTE(adxc1500_firmware_revision);

static int adxc1500_counters_show(struct seq_file *s, void *unused)
{
	struct adxc1500_state *st = s->private;
	unsigned int i;

	for (i = 0; i < ADXC1500_CNT_NUM; i++)
		seq_printf(s, "%s %ld\n", adxc1500_counter_names[i],
			   atomic_long_read(&st->counters[i]));

	return 0;
}
DEFINE_SHOW_ATTRIBUTE(adxc1500_counters);

static void adxc1500_debugfs_init(struct iio_dev *indio_dev)
{
	struct adxc1500_state *st = iio_priv(indio_dev);
	struct dentry *d = iio_get_debugfs_dentry(indio_dev);

	/* The IIO core removes its directory, and these files, on unregister */
	if (!IS_ENABLED(CONFIG_DEBUG_FS) || !d)
		return;

	debugfs_create_file_unsafe("serial_number", 0400, d, st,
				   &adxc1500_serial_number_fops);
	debugfs_create_file_unsafe("product_id", 0400, d, st,
				   &adxc1500_product_id_fops);
	debugfs_create_file("firmware_revision", 0400, d, st,
			    &adxc1500_firmware_revision_fops);
	debugfs_create_file("error_counters", 0444, d, st,
			    &adxc1500_counters_fops);
}

/* ---- probe ---- */

static int adxc1500_power_up(struct adxc1500_state *st)
{
	struct device *dev = &st->spi->dev;
	struct gpio_desc *reset;
	int ret;

	ret = devm_regulator_get_enable(dev, "vdd");
	if (ret)
		return dev_err_probe(dev, ret, "failed to enable vdd\n");

	/* Held in reset from here: the pulse is asserted, then released */
	reset = devm_gpiod_get_optional(dev, "reset", GPIOD_OUT_HIGH);
	if (IS_ERR(reset))
		return dev_err_probe(dev, PTR_ERR(reset), "failed to get reset gpio\n");

	if (reset) {
		fsleep(10);
		gpiod_set_value_cansleep(reset, 0);
	}

	return 0;
}

static int adxc1500_spi_setup(struct adxc1500_state *st)
{
	struct spi_device *spi = st->spi;
	int ret;

	if (!spi->max_speed_hz)
		spi->max_speed_hz = st->info->default_spi_hz;
	spi->max_speed_hz = min(spi->max_speed_hz, st->info->max_spi_hz);

	ret = spi_setup(spi);
	if (ret)
		return dev_err_probe(&spi->dev, ret, "SPI setup failed\n");

	adxc1500_prepare_xfers(st);

	return 0;
}

static int adxc1500_core_probe(struct iio_dev *indio_dev, int irq)
{
	struct adxc1500_state *st = iio_priv(indio_dev);
	struct device *dev = &st->spi->dev;
	int ret;

	ret = adxc1500_power_up(st);
	if (ret)
		return ret;

	ret = adxc1500_reset(st);
	if (ret)
		return ret;

	ret = adxc1500_identify(st);
	if (ret)
		return ret;

	ret = adxc1500_read_serial(st);
	if (ret)
		return ret;

	ret = adxc1500_self_test(st);
	if (ret)
		return ret;

	ret = adxc1500_init_config(st, irq);
	if (ret)
		return ret;

	ret = iio_read_mount_matrix(dev, &st->orientation);
	if (ret)
		return dev_err_probe(dev, ret, "invalid mount-matrix\n");

	/* The core sets indio_dev->label from the firmware's "label" */
	indio_dev->name = st->info->name;
	indio_dev->info = &adxc1500_iio_info;
	indio_dev->modes = INDIO_DIRECT_MODE;
	indio_dev->channels = st->info->channels;
	indio_dev->num_channels = st->info->num_channels;
	indio_dev->available_scan_masks = st->info->scan_masks;

	if (irq > 0) {
		ret = adxc1500_trigger_setup(indio_dev, irq);
		if (ret)
			return ret;
	}

	ret = devm_iio_triggered_buffer_setup(dev, indio_dev,
					      iio_pollfunc_store_time,
					      adxc1500_trigger_handler,
					      &adxc1500_buffer_ops);
	if (ret)
		return dev_err_probe(dev, ret, "failed to set up buffer\n");

	ret = devm_iio_device_register(dev, indio_dev);
	if (ret)
		return dev_err_probe(dev, ret, "failed to register IIO device\n");

	adxc1500_debugfs_init(indio_dev);

	return 0;
}

static int adxc1500_spi_probe(struct spi_device *spi)
{
	const struct adxc1500_chip_info *info;
	struct iio_dev *indio_dev;
	struct adxc1500_state *st;
	int ret;

	info = spi_get_device_match_data(spi);
	if (!info)
		return dev_err_probe(&spi->dev, -ENODEV, "no chip data\n");

	/* DRDY paces and timestamps the samples: a part without it is miswired */
	if (spi->irq <= 0)
		return dev_err_probe(&spi->dev, -EINVAL,
				     "no DRDY interrupt (the interrupts property)\n");

	indio_dev = devm_iio_device_alloc(&spi->dev, sizeof(*st));
	if (!indio_dev)
		return -ENOMEM;

	st = iio_priv(indio_dev);
	st->spi = spi;
	st->info = info;
	mutex_init(&st->lock);
	spi_set_drvdata(spi, indio_dev);

	ret = adxc1500_spi_setup(st);
	if (ret)
		return ret;

	return adxc1500_core_probe(indio_dev, spi->irq);
}

/* ---- power management ---- */

static int adxc1500_suspend(struct device *dev)
{
	struct adxc1500_state *st = iio_priv(dev_get_drvdata(dev));

	guard(mutex)(&st->lock);

	/* Quiet DRDY; st->config keeps the value resume puts back */
	return adxc1500_write_reg_in_fault(st, ADXC1500_CONFIG_REG,
					   st->config & ~ADXC1500_CONFIG_DRDY_EN_MSK);
}

/* The part may have lost power: wait for it, then put everything back */
static int adxc1500_resume(struct device *dev)
{
	struct adxc1500_state *st = iio_priv(dev_get_drvdata(dev));
	unsigned int i;
	int ret;

	guard(mutex)(&st->lock);

	ret = adxc1500_wait_ready(st);
	if (ret)
		return ret;

	ret = adxc1500_write_reg(st, ADXC1500_DEC_RATE_REG, st->dec_rate);
	if (ret)
		return ret;

	ret = adxc1500_write_reg(st, ADXC1500_FILT_CTRL_REG, st->filt_ctrl);
	if (ret)
		return ret;

	for (i = 0; i < ADXC1500_NUM_BIAS; i++) {
		if (i == ADXC1500_SCAN_ACCEL_Z && st->info->num_accel_axes < 3)
			continue;
		ret = adxc1500_write_reg(st, adxc1500_bias_reg[i], (u16)st->bias[i]);
		if (ret)
			return ret;
	}

	/*
	 * DATA_CNTR restarted if the part lost power, and the samples of the
	 * sleep were never read: what follows is a new session. DRDY is quiet
	 * until the write below, so the trigger handler is not running.
	 */
	st->cntr_valid = false;
	st->cntr_seq_n = 0;

	/* Last, so that DRDY restarts on a fully configured part */
	return adxc1500_write_reg(st, ADXC1500_CONFIG_REG, st->config);
}

static DEFINE_SIMPLE_DEV_PM_OPS(adxc1500_pm_ops, adxc1500_suspend,
				adxc1500_resume);

static const struct of_device_id adxc1500_of_match[] = {
	{ .compatible = "adi,adxc1500", .data = &adxc1500_chip_info[ADXC1500] },
	{ .compatible = "adi,adxc1501", .data = &adxc1500_chip_info[ADXC1501] },
	{ }
};
MODULE_DEVICE_TABLE(of, adxc1500_of_match);

static const struct spi_device_id adxc1500_id[] = {
	{ "adxc1500", (kernel_ulong_t)&adxc1500_chip_info[ADXC1500] },
	{ "adxc1501", (kernel_ulong_t)&adxc1500_chip_info[ADXC1501] },
	{ }
};
MODULE_DEVICE_TABLE(spi, adxc1500_id);

static struct spi_driver adxc1500_driver = {
	.driver = {
		.name = "adxc1500",
		.of_match_table = adxc1500_of_match,
		.pm = pm_sleep_ptr(&adxc1500_pm_ops),
	},
	.probe = adxc1500_spi_probe,
	.id_table = adxc1500_id,
};
module_spi_driver(adxc1500_driver);

MODULE_AUTHOR("tilt project");
MODULE_DESCRIPTION("Analog Devices ADXC1500/ADXC1501 gyroscope and accelerometer driver");
MODULE_LICENSE("GPL");

/* SPDX-License-Identifier: GPL-2.0 */
/*
 * ADXC1500/ADXC1501 emulator (test only): shared state of the chip model,
 * the software SPI controller, the DRDY interrupt and the GPIO chip.
 *
 * Everything that models the chip lives in struct adxc_emul_model and is
 * protected by adxc_emul.lock, a raw spinlock because the DRDY hrtimer
 * latches samples in hard interrupt context (also on PREEMPT_RT).
 */
#ifndef ADXC150X_EMUL_H
#define ADXC150X_EMUL_H

#include <linux/bits.h>
#include <linux/hrtimer.h>
#include <linux/ktime.h>
#include <linux/mutex.h>
#include <linux/spinlock.h>
#include <linux/types.h>
#include <linux/gpio/driver.h>

struct dentry;
struct irq_domain;
struct fwnode_handle;
struct platform_device;
struct spi_controller;
struct spi_device;

/* Register map: docs/chip.md, "Register map" */
#define ADXC_REG_NOP		0x00
#define ADXC_REG_BURST_CMD	0x0A
#define ADXC_REG_STATUS		0x0E
#define ADXC_REG_TEMP_OUT	0x10
#define ADXC_REG_GYRO_Z_OUT	0x12
#define ADXC_REG_ACCEL_X_OUT	0x18
#define ADXC_REG_ACCEL_Y_OUT	0x1A
#define ADXC_REG_ACCEL_Z_OUT	0x1C
#define ADXC_REG_DATA_CNTR	0x20
#define ADXC_REG_GYRO_Z_BIAS	0x40
#define ADXC_REG_ACCEL_X_BIAS	0x48
#define ADXC_REG_ACCEL_Y_BIAS	0x4A
#define ADXC_REG_ACCEL_Z_BIAS	0x4C
#define ADXC_REG_COMMAND	0x50
#define ADXC_REG_CONFIG		0x52
#define ADXC_REG_DEC_RATE	0x54
#define ADXC_REG_FILT_CTRL	0x56
#define ADXC_REG_FW_REV		0x7A
#define ADXC_REG_SERIAL_NUM	0x7C
#define ADXC_REG_PROD_ID	0x7E

#define ADXC_STATUS_SPI_ERR	BIT(0)
#define ADXC_STATUS_ACCEL_OR	BIT(1)
#define ADXC_STATUS_GYRO_OR	BIT(2)
#define ADXC_STATUS_TEMP_OR	BIT(3)
#define ADXC_STATUS_OVERRUN	BIT(4)
#define ADXC_STATUS_SELFTEST	BIT(5)
#define ADXC_STATUS_SENSOR	BIT(6)
#define ADXC_STATUS_BOOT	BIT(15)

#define ADXC_CMD_RESET		BIT(15)
#define ADXC_CMD_SELFTEST	BIT(1)

#define ADXC_CONFIG_DRDY_POL	BIT(0)
#define ADXC_CONFIG_DRDY_EN	BIT(8)
#define ADXC_CONFIG_MASK	(ADXC_CONFIG_DRDY_POL | ADXC_CONFIG_DRDY_EN)
#define ADXC_CONFIG_DEFAULT	ADXC_CONFIG_DRDY_POL

#define ADXC_DEC_RATE_MAX	3999
#define ADXC_DEC_RATE_DEFAULT	3
#define ADXC_FILT_CTRL_MAX	4
#define ADXC_ODR_BASE_HZ	4000

#define ADXC_FW_REV		0x0102
#define ADXC_PROD_ID_1500	0x05DC
#define ADXC_PROD_ID_1501	0x05DD

#define ADXC_BOOT_MS		50
#define ADXC_SELFTEST_MS	20

/* SPI link: docs/chip.md, "Link layer" */
#define ADXC_FRAME_DATA		GENMASK(31, 16)
#define ADXC_FRAME_ADDR		GENMASK(15, 8)
#define ADXC_FRAME_WRITE	BIT(7)
#define ADXC_FRAME_SV		GENMASK(7, 6)
#define ADXC_FRAME_TC		GENMASK(5, 4)
#define ADXC_FRAME_CRC		GENMASK(3, 0)

#define ADXC_SV_INIT		0
#define ADXC_SV_OK		1
#define ADXC_SV_NOK		2
#define ADXC_SV_SPI_ERR		3

#define ADXC_FRAME_LEN		4
#define ADXC_BURST_LEN		16
#define ADXC_BURST_WORDS	(ADXC_BURST_LEN / 2)

/* Output channels, in the order of the burst after STATUS */
enum adxc_chan {
	ADXC_CH_TEMP,
	ADXC_CH_GYRO_Z,
	ADXC_CH_ACCEL_X,
	ADXC_CH_ACCEL_Y,
	ADXC_CH_ACCEL_Z,
	ADXC_CH_NUM
};

/* Bias trims, indexed like the outputs they trim (TEMP has none) */
#define ADXC_BIAS_NONE		ADXC_CH_TEMP

enum adxc_waveform {
	ADXC_WAVE_STATIC,
	ADXC_WAVE_SWEEP,
};

enum adxc_gpio_line {
	ADXC_GPIO_ALARM,
	ADXC_GPIO_BUTTON,
	ADXC_GPIO_RESET,	/* the part's RST input, active low */
	ADXC_GPIO_NUM
};

/* hwirqs of the emulator's interrupt domain */
enum adxc_hwirq {
	ADXC_HWIRQ_DRDY,
	ADXC_HWIRQ_BUTTON,
	ADXC_HWIRQ_NUM
};

struct adxc_emul_stats {
	u64 frames;
	u64 bursts;
	u64 bad_crc_rx;
	u64 framing_errors;
	u64 bad_access;
	u64 spi_errors_injected;
	u64 drdy;
	u64 drdy_dropped;
	u64 samples;
	u64 resets;
	u64 reset_pulses;		/* RST released after being held low */
};

/*
 * The record of record.c: one entry per latched sample (latch_log) and per
 * burst read (burst_log), in rings of ADXC_LOG_LEN entries.
 */
#define ADXC_LOG_LEN		32768
#define ADXC_LOG_DRDY		BIT(0)	/* latch: DRDY raised */
#define ADXC_LOG_DRDY_DROPPED	BIT(1)	/* latch: DRDY dropped by fault_drop_drdy */
#define ADXC_LOG_BAD_CRC	BIT(2)	/* burst: CRC16 corrupted by fault_crc */
#define ADXC_LOG_SV_NOK		BIT(3)	/* burst: sent in the fault state */

struct adxc_log_entry {
	s64 t_ns;			/* ktime_get() when it happened */
	u16 cntr;			/* DATA_CNTR latched or sent */
	u16 status;			/* burst: the STATUS word sent */
	u16 flags;			/* ADXC_LOG_* */
};

struct adxc_emul;

struct adxc_log {
	struct adxc_emul *emul;
	struct adxc_log_entry *ring;
	u64 head;			/* entries written since the last reset */
	bool on;			/* debugfs "record": off by default */
};

/* Everything the chip itself holds */
struct adxc_emul_model {
	unsigned int part;		/* 1500 or 1501 */
	ktime_t boot_until;		/* SV=INIT before this */
	ktime_t selftest_until;
	bool selftest_running;

	/* registers */
	u16 status;
	s16 bias[ADXC_CH_NUM];
	u16 config;
	u16 dec_rate;
	u16 filt_ctrl;
	u16 data_cntr;

	/* the latched (double-buffered) sample, before the BIAS trims */
	s16 sample[ADXC_CH_NUM];
	bool sample_read;
	/* first-order low-pass state, Q16 LSB */
	s64 filt_state[ADXC_CH_NUM];
	bool filt_primed;

	/* the link */
	u32 pending;			/* answer shifted out in the next frame */
	bool pending_idle;		/* it answers a NOP or BURST_CMD read */
	u8 tc;
	bool burst_armed;		/* last CS period was a valid read of 0x0A */
	bool burst_sv_nok;		/* ... and its answer carried SV=NOK */
};

/* What the debugfs controls set: the world around the chip, and faults */
struct adxc_emul_env {
	unsigned int next_part;
	s16 value[ADXC_CH_NUM];		/* static outputs, raw LSB */
	enum adxc_waveform waveform;
	s32 sweep_amplitude_mdeg;
	u32 sweep_period;
	u32 fault_crc;
	bool fault_sv_nok;
	u32 fault_spi_error;
	bool fault_selftest;
	u32 fault_drop_drdy;
	u32 latch_in_burst;		/* bursts that latch a sample first */
	u16 prod_id;
	u16 serial_num;			/* 0: the part's own */
	bool button;
	bool alarm;
	bool reset_line;		/* RST level: false holds the part in reset */
};

struct adxc_emul {
	struct platform_device *pdev;
	/* The device tree describes the emulator (emul_of.c owns pdev) */
	bool from_tree;
	struct spi_controller *ctlr;
	struct spi_device *spi;		/* the attached part, NULL if none */
	struct spi_device *tree_spi;	/* the part the tree describes */
	struct dentry *debugfs;

	struct fwnode_handle *irq_fwnode;
	struct irq_domain *irq_domain;
	unsigned int irq_type[ADXC_HWIRQ_NUM];
	struct gpio_chip gc;
	bool gc_added;

	struct hrtimer timer;

	/* Serialises attach/detach and the part selection (process context) */
	struct mutex ctl_lock;

	/* Protects model, env, stats and timer_running */
	raw_spinlock_t lock;
	struct adxc_emul_model model;
	struct adxc_emul_env env;
	struct adxc_emul_stats stats;
	bool timer_running;
	struct adxc_log latch_log;
	struct adxc_log burst_log;

	/* power.c: the part loses its registers in a system sleep cycle */
	bool power_loss;
	u64 power_losses;
};

/* model.c — all called with emul->lock held */
void adxc_model_power_up(struct adxc_emul *emul, unsigned int part, ktime_t now);
u32 adxc_model_frame(struct adxc_emul *emul, u32 mosi, ktime_t now, bool *rearm);
void adxc_model_burst(struct adxc_emul *emul, u8 *miso, ktime_t now);
void adxc_model_no_frame(struct adxc_emul *emul);
bool adxc_model_latch(struct adxc_emul *emul, ktime_t now);
ktime_t adxc_model_period(const struct adxc_emul *emul);
bool adxc_model_booting(const struct adxc_emul *emul, ktime_t now);
bool adxc_model_reg_peek(struct adxc_emul *emul, u8 addr, u16 *val, ktime_t now);
const char *adxc_model_reg_name(u8 addr);
u8 adxc_crc4(u32 frame);
u16 adxc_crc16(const u8 *buf, size_t len);

/* spi_host.c */
int adxc_spi_register(struct adxc_emul *emul);
void adxc_spi_unregister(struct adxc_emul *emul);
int adxc_spi_attach(struct adxc_emul *emul);
void adxc_spi_detach(struct adxc_emul *emul);

/* drdy.c */
int adxc_irq_init(struct adxc_emul *emul);
void adxc_irq_exit(struct adxc_emul *emul);
unsigned int adxc_irq_virq(struct adxc_emul *emul, enum adxc_hwirq hwirq);
void adxc_irq_fire_safe(struct adxc_emul *emul, enum adxc_hwirq hwirq);
void adxc_drdy_start(struct adxc_emul *emul);
void adxc_drdy_stop(struct adxc_emul *emul);
void adxc_drdy_rearm_locked(struct adxc_emul *emul);

/* gpio.c */
int adxc_gpio_init(struct adxc_emul *emul);
void adxc_gpio_exit(struct adxc_emul *emul);
void adxc_gpio_set_button(struct adxc_emul *emul, bool value);

/* record.c */
int adxc_record_init(struct adxc_emul *emul);
void adxc_record_exit(struct adxc_emul *emul);
void adxc_record_locked(struct adxc_log *log, ktime_t now, u16 cntr, u16 status,
			u16 flags);
void adxc_record_debugfs(struct adxc_emul *emul);

/* main.c: everything after the platform device exists, and its undoing */
int adxc_emul_start(struct adxc_emul *emul);
void adxc_emul_stop(struct adxc_emul *emul);

/* emul_of.c: -ENODEV when no device-tree node describes the emulator */
int adxc_of_init(struct adxc_emul *emul);
void adxc_of_exit(struct adxc_emul *emul);

/* control.c */
void adxc_power_init(struct adxc_emul *emul);

void adxc_control_init(struct adxc_emul *emul);
void adxc_control_exit(struct adxc_emul *emul);

#endif /* ADXC150X_EMUL_H */

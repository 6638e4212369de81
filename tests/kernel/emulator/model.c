// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: the chip model of docs/chip.md.
 *
 * Every function here runs with emul->lock held, in any context (the SPI
 * message pump, the DRDY hrtimer in hard irq, debugfs), so nothing sleeps
 * and all arithmetic is integer.
 */
#include <linux/bitfield.h>
#include <linux/kernel.h>
#include <linux/math64.h>
#include <linux/minmax.h>
#include <linux/string.h>

#include "emul.h"

#define ADXC_ACC_R	BIT(0)
#define ADXC_ACC_W	BIT(1)
#define ADXC_ACC_1501	BIT(2)	/* an invalid address on the ADXC1500 */

struct adxc_reg_desc {
	u8 addr;
	u8 access;
	const char *name;
};

static const struct adxc_reg_desc adxc_regs[] = {
	{ ADXC_REG_NOP,		ADXC_ACC_R, "NOP" },
	{ ADXC_REG_BURST_CMD,	ADXC_ACC_R, "BURST_CMD" },
	{ ADXC_REG_STATUS,	ADXC_ACC_R, "STATUS" },
	{ ADXC_REG_TEMP_OUT,	ADXC_ACC_R, "TEMP_OUT" },
	{ ADXC_REG_GYRO_Z_OUT,	ADXC_ACC_R, "GYRO_Z_OUT" },
	{ ADXC_REG_ACCEL_X_OUT,	ADXC_ACC_R, "ACCEL_X_OUT" },
	{ ADXC_REG_ACCEL_Y_OUT,	ADXC_ACC_R, "ACCEL_Y_OUT" },
	{ ADXC_REG_ACCEL_Z_OUT,	ADXC_ACC_R | ADXC_ACC_1501, "ACCEL_Z_OUT" },
	{ ADXC_REG_DATA_CNTR,	ADXC_ACC_R, "DATA_CNTR" },
	{ ADXC_REG_GYRO_Z_BIAS,	ADXC_ACC_R | ADXC_ACC_W, "GYRO_Z_BIAS" },
	{ ADXC_REG_ACCEL_X_BIAS, ADXC_ACC_R | ADXC_ACC_W, "ACCEL_X_BIAS" },
	{ ADXC_REG_ACCEL_Y_BIAS, ADXC_ACC_R | ADXC_ACC_W, "ACCEL_Y_BIAS" },
	{ ADXC_REG_ACCEL_Z_BIAS, ADXC_ACC_R | ADXC_ACC_W | ADXC_ACC_1501,
	  "ACCEL_Z_BIAS" },
	{ ADXC_REG_COMMAND,	ADXC_ACC_W, "COMMAND" },
	{ ADXC_REG_CONFIG,	ADXC_ACC_R | ADXC_ACC_W, "CONFIG" },
	{ ADXC_REG_DEC_RATE,	ADXC_ACC_R | ADXC_ACC_W, "DEC_RATE" },
	{ ADXC_REG_FILT_CTRL,	ADXC_ACC_R | ADXC_ACC_W, "FILT_CTRL" },
	{ ADXC_REG_FW_REV,	ADXC_ACC_R, "FW_REV" },
	{ ADXC_REG_SERIAL_NUM,	ADXC_ACC_R, "SERIAL_NUM" },
	{ ADXC_REG_PROD_ID,	ADXC_ACC_R, "PROD_ID" },
};

/* Per-part serial numbers: fixed, so tests can compare against them */
#define ADXC_SERIAL_1500	0x1500
#define ADXC_SERIAL_1501	0x1501

/* Range limits behind STATUS bits 1..3 */
#define ADXC_GYRO_RANGE_LSB	24000	/* ±300 °/s at 80 LSB/(°/s) */
#define ADXC_TEMP_MIN_LSB	(-16250)	/* -40 °C at 0.004 °C/LSB */
#define ADXC_TEMP_MAX_LSB	25000	/* +125 °C */

#define ADXC_ONE_G_LSB		16384

static const struct adxc_reg_desc *adxc_reg_find(u8 addr)
{
	unsigned int i;

	for (i = 0; i < ARRAY_SIZE(adxc_regs); i++)
		if (adxc_regs[i].addr == addr)
			return &adxc_regs[i];
	return NULL;
}

const char *adxc_model_reg_name(u8 addr)
{
	const struct adxc_reg_desc *desc = adxc_reg_find(addr);

	return desc ? desc->name : NULL;
}

/* 0xA XOR the seven nibbles of bits 31..4 (docs/chip.md, link layer) */
u8 adxc_crc4(u32 frame)
{
	u8 crc = 0xA;
	int shift;

	for (shift = 28; shift >= 4; shift -= 4)
		crc ^= (frame >> shift) & 0xF;
	return crc;
}

/*
 * CRC-16/CCITT-FALSE written out bit by bit rather than through
 * crc_itu_t(): the driver uses the library, and an independent
 * implementation here is what makes the burst test meaningful.
 */
u16 adxc_crc16(const u8 *buf, size_t len)
{
	u16 crc = 0xFFFF;
	size_t i;
	int bit;

	for (i = 0; i < len; i++) {
		crc ^= (u16)buf[i] << 8;
		for (bit = 0; bit < 8; bit++)
			crc = crc & 0x8000 ? (crc << 1) ^ 0x1021 : crc << 1;
	}
	return crc;
}

static u32 adxc_answer(u8 addr, u16 data, u8 sv, u8 tc)
{
	u32 v = FIELD_PREP(ADXC_FRAME_DATA, data) |
		FIELD_PREP(ADXC_FRAME_ADDR, addr) |
		FIELD_PREP(ADXC_FRAME_SV, sv) |
		FIELD_PREP(ADXC_FRAME_TC, tc);

	return v | adxc_crc4(v);
}

/* Fixed-point sine and cosine, Q30 */
#define ADXC_Q30		((s64)BIT_ULL(30))
#define ADXC_HALF_PI_Q30	1686629713ULL	/* π/2 · 2^30 */

/*
 * @turn: angle in units of 2^-32 of a full turn. Taylor series to x^13 and
 * x^14 on one quadrant: the error stays below 1e-7, far under the half LSB
 * of 1/16384 g that rounding the sweep to the register needs.
 */
static void adxc_sincos(u32 turn, s64 *sinv, s64 *cosv)
{
	u64 r = turn & (BIT(30) - 1);
	s64 x = (s64)((r * ADXC_HALF_PI_Q30) >> 30);
	s64 x2 = (x * x) >> 30;
	s64 sp = ADXC_Q30, cp = ADXC_Q30, s, c;
	int k;

	for (k = 12; k >= 2; k -= 2)
		sp = ADXC_Q30 - div_s64((x2 * sp) >> 30, k * (k + 1));
	for (k = 13; k >= 1; k -= 2)
		cp = ADXC_Q30 - div_s64((x2 * cp) >> 30, k * (k + 1));
	s = (x * sp) >> 30;
	c = cp;

	switch (turn >> 30) {
	case 0:
		*sinv = s;
		*cosv = c;
		break;
	case 1:
		*sinv = c;
		*cosv = -s;
		break;
	case 2:
		*sinv = -s;
		*cosv = -c;
		break;
	default:
		*sinv = -c;
		*cosv = s;
		break;
	}
}

/* round(scale · v / 2^30), halves away from zero like C's round() */
static s32 adxc_round_q30(s64 v, s32 scale)
{
	s64 p = v * scale;

	if (p >= 0)
		return (s32)((p + (ADXC_Q30 / 2)) >> 30);
	return -(s32)((-p + (ADXC_Q30 / 2)) >> 30);
}

static s16 adxc_sat16(s32 v)
{
	return (s16)clamp_t(s32, v, S16_MIN, S16_MAX);
}

/* The waveform's input for sample n, before filter and trims */
static void adxc_model_input(struct adxc_emul *emul, u16 n, s32 *in)
{
	const struct adxc_emul_env *env = &emul->env;
	s64 s1, c1, st, ct;
	u32 phase, theta;
	int ch;

	for (ch = 0; ch < ADXC_CH_NUM; ch++)
		in[ch] = env->value[ch];
	if (env->waveform != ADXC_WAVE_SWEEP)
		return;

	/* θ(n) = A · sin(2π n / P), then the tilt of gravity about y by θ */
	phase = (u32)div_u64((u64)(n % env->sweep_period) << 32,
			     env->sweep_period);
	adxc_sincos(phase, &s1, &c1);
	/* A[m°] · s1 / 360000 m° per turn, in 2^-32 turn units */
	theta = (u32)div_s64((s64)env->sweep_amplitude_mdeg * s1 * 4, 360000);
	adxc_sincos(theta, &st, &ct);
	in[ADXC_CH_ACCEL_X] = adxc_round_q30(st, ADXC_ONE_G_LSB);
	in[ADXC_CH_ACCEL_Y] = 0;
	in[ADXC_CH_ACCEL_Z] = adxc_round_q30(ct, ADXC_ONE_G_LSB);
	in[ADXC_CH_GYRO_Z] = (s16)n;
}

static const u16 adxc_filt_hz[ADXC_FILT_CTRL_MAX + 1] = { 0, 200, 100, 50, 25 };

/*
 * First-order low-pass by backward Euler, y += a (x - y) with
 * a = w / (1 + w), w = 2π fc / fs: deterministic and stable for any ratio.
 */
static u32 adxc_filt_alpha_q16(const struct adxc_emul_model *m)
{
	u64 w = div_u64(411775ULL /* 2π · 2^16 */ * adxc_filt_hz[m->filt_ctrl] *
			(m->dec_rate + 1), ADXC_ODR_BASE_HZ);

	return (u32)div_u64(w << 16, (u32)(BIT(16) + w));
}

static void adxc_model_filter(struct adxc_emul_model *m, s32 *in)
{
	static const int filtered[] = {
		ADXC_CH_GYRO_Z, ADXC_CH_ACCEL_X, ADXC_CH_ACCEL_Y, ADXC_CH_ACCEL_Z
	};
	u32 a;
	unsigned int i;

	if (!m->filt_ctrl) {
		m->filt_primed = false;
		return;
	}
	a = adxc_filt_alpha_q16(m);
	for (i = 0; i < ARRAY_SIZE(filtered); i++) {
		int ch = filtered[i];
		s64 x = (s64)in[ch] * BIT(16);
		s64 *y = &m->filt_state[ch];

		if (!m->filt_primed)
			*y = x;
		else
			*y += div_s64((x - *y) * a, BIT(16));
		in[ch] = (s32)(*y >= 0 ? (*y + BIT(15)) >> 16 :
			       -((-*y + BIT(15)) >> 16));
	}
	m->filt_primed = true;
}

static s16 adxc_model_out(const struct adxc_emul_model *m, enum adxc_chan ch)
{
	return adxc_sat16((s32)m->sample[ch] + m->bias[ch]);
}

/*
 * STATUS bits 1..3. The sweep's gyro_z is DATA_CNTR, a ramp from which a
 * reader recovers the sample, not a rate: it never over-ranges (else every
 * burst from n = 24001 to 41535 would be a fault, which a slow guest reaches).
 */
static void adxc_model_range_flags(struct adxc_emul_model *m,
				   bool gyro_is_counter)
{
	int ch;
	s32 v;

	for (ch = ADXC_CH_ACCEL_X; ch <= ADXC_CH_ACCEL_Z; ch++) {
		if (ch == ADXC_CH_ACCEL_Z && m->part == 1500)
			continue;
		v = (s32)m->sample[ch] + m->bias[ch];
		if (v >= S16_MAX || v <= S16_MIN)
			m->status |= ADXC_STATUS_ACCEL_OR;
	}
	v = (s32)m->sample[ADXC_CH_GYRO_Z] + m->bias[ADXC_CH_GYRO_Z];
	if (!gyro_is_counter && abs(v) > ADXC_GYRO_RANGE_LSB)
		m->status |= ADXC_STATUS_GYRO_OR;
	v = m->sample[ADXC_CH_TEMP];
	if (v < ADXC_TEMP_MIN_LSB || v > ADXC_TEMP_MAX_LSB)
		m->status |= ADXC_STATUS_TEMP_OR;
}

static void adxc_model_compute(struct adxc_emul *emul)
{
	struct adxc_emul_model *m = &emul->model;
	s32 in[ADXC_CH_NUM];
	int ch;

	adxc_model_input(emul, m->data_cntr, in);
	adxc_model_filter(m, in);
	for (ch = 0; ch < ADXC_CH_NUM; ch++)
		m->sample[ch] = adxc_sat16(in[ch]);
	if (m->part == 1500)
		m->sample[ADXC_CH_ACCEL_Z] = 0;
}

bool adxc_model_booting(const struct adxc_emul *emul, ktime_t now)
{
	return ktime_before(now, emul->model.boot_until);
}

/* Finishes what takes time on the chip: the self-test */
static void adxc_model_advance(struct adxc_emul *emul, ktime_t now)
{
	struct adxc_emul_model *m = &emul->model;

	if (m->selftest_running && !ktime_before(now, m->selftest_until)) {
		m->selftest_running = false;
		if (emul->env.fault_selftest)
			m->status |= ADXC_STATUS_SELFTEST;
	}
}

void adxc_model_power_up(struct adxc_emul *emul, unsigned int part, ktime_t now)
{
	struct adxc_emul_model *m = &emul->model;

	memset(m, 0, sizeof(*m));
	m->part = part;
	m->boot_until = ktime_add_ms(now, ADXC_BOOT_MS);
	m->status = ADXC_STATUS_BOOT;
	m->config = ADXC_CONFIG_DEFAULT;
	m->dec_rate = ADXC_DEC_RATE_DEFAULT;
	m->pending = adxc_answer(ADXC_REG_NOP, 0, ADXC_SV_INIT, 0);
	/* The first sample is there at the end of the boot, DRDY or not */
	adxc_model_compute(emul);
	m->sample_read = true;
}

ktime_t adxc_model_period(const struct adxc_emul *emul)
{
	return ns_to_ktime((u64)(emul->model.dec_rate + 1) *
			   (NSEC_PER_SEC / ADXC_ODR_BASE_HZ));
}

/* Latches a new sample; true when a DRDY pulse must be fired */
bool adxc_model_latch(struct adxc_emul *emul, ktime_t now)
{
	struct adxc_emul_model *m = &emul->model;
	struct adxc_emul_env *env = &emul->env;

	adxc_model_advance(emul, now);
	if (adxc_model_booting(emul, now))
		return false;

	m->data_cntr++;
	adxc_model_compute(emul);
	adxc_model_range_flags(m, env->waveform == ADXC_WAVE_SWEEP);
	/*
	 * An overrun is only meaningful while DRDY tells the host to read
	 * every sample; a host polling without DRDY skips samples by design.
	 */
	if ((m->config & ADXC_CONFIG_DRDY_EN) && !m->sample_read)
		m->status |= ADXC_STATUS_OVERRUN;
	m->sample_read = false;
	emul->stats.samples++;

	if (!(m->config & ADXC_CONFIG_DRDY_EN)) {
		adxc_record_locked(&emul->latch_log, now, m->data_cntr, 0, 0);
		return false;
	}
	if (env->fault_drop_drdy) {
		env->fault_drop_drdy--;
		emul->stats.drdy_dropped++;
		adxc_record_locked(&emul->latch_log, now, m->data_cntr, 0,
				   ADXC_LOG_DRDY_DROPPED);
		return false;
	}
	emul->stats.drdy++;
	adxc_record_locked(&emul->latch_log, now, m->data_cntr, 0, ADXC_LOG_DRDY);
	return true;
}

static u16 adxc_model_status(const struct adxc_emul *emul)
{
	return emul->model.status |
	       (emul->env.fault_sv_nok ? ADXC_STATUS_SENSOR : 0);
}

static u8 adxc_model_sv(const struct adxc_emul *emul)
{
	return emul->env.fault_sv_nok ? ADXC_SV_NOK : ADXC_SV_OK;
}

static bool adxc_model_valid(const struct adxc_emul *emul,
			     const struct adxc_reg_desc *desc, u8 access)
{
	if (!desc || !(desc->access & access))
		return false;
	return !(desc->access & ADXC_ACC_1501) || emul->model.part == 1501;
}

/* Reads a register; with @consume the read has the chip's side effects */
static bool adxc_model_read(struct adxc_emul *emul, u8 addr, u16 *val,
			    bool consume)
{
	struct adxc_emul_model *m = &emul->model;

	if (!adxc_model_valid(emul, adxc_reg_find(addr), ADXC_ACC_R))
		return false;

	switch (addr) {
	case ADXC_REG_STATUS:
		*val = adxc_model_status(emul);
		if (consume)
			m->status = 0;
		return true;
	case ADXC_REG_TEMP_OUT:
		*val = (u16)adxc_model_out(m, ADXC_CH_TEMP);
		break;
	case ADXC_REG_GYRO_Z_OUT:
		*val = (u16)adxc_model_out(m, ADXC_CH_GYRO_Z);
		break;
	case ADXC_REG_ACCEL_X_OUT:
		*val = (u16)adxc_model_out(m, ADXC_CH_ACCEL_X);
		break;
	case ADXC_REG_ACCEL_Y_OUT:
		*val = (u16)adxc_model_out(m, ADXC_CH_ACCEL_Y);
		break;
	case ADXC_REG_ACCEL_Z_OUT:
		*val = (u16)adxc_model_out(m, ADXC_CH_ACCEL_Z);
		break;
	case ADXC_REG_DATA_CNTR:
		*val = m->data_cntr;
		break;
	case ADXC_REG_GYRO_Z_BIAS:
		*val = (u16)m->bias[ADXC_CH_GYRO_Z];
		return true;
	case ADXC_REG_ACCEL_X_BIAS:
		*val = (u16)m->bias[ADXC_CH_ACCEL_X];
		return true;
	case ADXC_REG_ACCEL_Y_BIAS:
		*val = (u16)m->bias[ADXC_CH_ACCEL_Y];
		return true;
	case ADXC_REG_ACCEL_Z_BIAS:
		*val = (u16)m->bias[ADXC_CH_ACCEL_Z];
		return true;
	case ADXC_REG_CONFIG:
		*val = m->config;
		return true;
	case ADXC_REG_DEC_RATE:
		*val = m->dec_rate;
		return true;
	case ADXC_REG_FILT_CTRL:
		*val = m->filt_ctrl;
		return true;
	case ADXC_REG_FW_REV:
		*val = ADXC_FW_REV;
		return true;
	case ADXC_REG_SERIAL_NUM:
		*val = emul->env.serial_num ? emul->env.serial_num :
		       m->part == 1500 ? ADXC_SERIAL_1500 : ADXC_SERIAL_1501;
		return true;
	case ADXC_REG_PROD_ID:
		*val = emul->env.prod_id ? emul->env.prod_id :
		       m->part == 1500 ? ADXC_PROD_ID_1500 : ADXC_PROD_ID_1501;
		return true;
	default:		/* NOP, BURST_CMD */
		*val = 0;
		return true;
	}
	/* one of the data registers: the host has seen this sample */
	if (consume)
		m->sample_read = true;
	return true;
}

bool adxc_model_reg_peek(struct adxc_emul *emul, u8 addr, u16 *val,
			 ktime_t now)
{
	adxc_model_advance(emul, now);
	return adxc_model_read(emul, addr, val, false);
}

static s16 *adxc_model_bias_reg(struct adxc_emul_model *m, u8 addr)
{
	switch (addr) {
	case ADXC_REG_GYRO_Z_BIAS:
		return &m->bias[ADXC_CH_GYRO_Z];
	case ADXC_REG_ACCEL_X_BIAS:
		return &m->bias[ADXC_CH_ACCEL_X];
	case ADXC_REG_ACCEL_Y_BIAS:
		return &m->bias[ADXC_CH_ACCEL_Y];
	case ADXC_REG_ACCEL_Z_BIAS:
		return &m->bias[ADXC_CH_ACCEL_Z];
	default:
		return NULL;
	}
}

/*
 * Writes a register; *echo is what the register now holds (docs/chip.md,
 * link layer). A new output data rate, or a reset, sets *rearm: the DRDY
 * timer follows.
 */
static bool adxc_model_write(struct adxc_emul *emul, u8 addr, u16 val,
			     u16 *echo, bool *rearm, ktime_t now)
{
	struct adxc_emul_model *m = &emul->model;
	s16 *bias;
	u16 old;

	if (!adxc_model_valid(emul, adxc_reg_find(addr), ADXC_ACC_W))
		return false;

	bias = adxc_model_bias_reg(m, addr);
	if (bias) {
		*bias = (s16)val;
		*echo = val;
		return true;
	}

	switch (addr) {
	case ADXC_REG_COMMAND:
		*echo = 0;
		if (val & ADXC_CMD_RESET) {
			adxc_model_power_up(emul, m->part, now);
			emul->stats.resets++;
			*rearm = true;
		} else if (val & ADXC_CMD_SELFTEST) {
			m->selftest_running = true;
			m->selftest_until = ktime_add_ms(now, ADXC_SELFTEST_MS);
		}
		return true;
	case ADXC_REG_CONFIG:
		old = m->config;
		m->config = val & ADXC_CONFIG_MASK;
		/* No overrun for the sample that was there before DRDY */
		if (!(old & ADXC_CONFIG_DRDY_EN) &&
		    (m->config & ADXC_CONFIG_DRDY_EN))
			m->sample_read = true;
		*echo = m->config;
		return true;
	case ADXC_REG_DEC_RATE:
		old = m->dec_rate;
		m->dec_rate = min_t(u16, val, ADXC_DEC_RATE_MAX);
		*rearm |= m->dec_rate != old;
		*echo = m->dec_rate;
		return true;
	case ADXC_REG_FILT_CTRL:
		m->filt_ctrl = min_t(u16, val, ADXC_FILT_CTRL_MAX);
		m->filt_primed = false;
		*echo = m->filt_ctrl;
		return true;
	default:
		return false;
	}
}

/*
 * The pending answer leaves on MISO, CRC-corrupted if a fault asks so. The
 * answers to NOP and BURST_CMD reads are not counted: a host ignores them
 * (they are the filler of "read R, then any frame"), so a fault spent on one
 * would test nothing.
 */
static u32 adxc_model_shift_out(struct adxc_emul *emul)
{
	u32 miso = emul->model.pending;

	if (emul->env.fault_crc && !emul->model.pending_idle) {
		emul->env.fault_crc--;
		miso ^= ADXC_FRAME_CRC;
	}
	return miso;
}

/*
 * One 4-byte chip-select period: returns the MISO word (the answer to the
 * previous frame) and prepares the answer to @mosi for the next one.
 */
u32 adxc_model_frame(struct adxc_emul *emul, u32 mosi, ktime_t now,
		     bool *rearm)
{
	struct adxc_emul_model *m = &emul->model;
	u8 addr = FIELD_GET(ADXC_FRAME_ADDR, mosi);
	u16 data = FIELD_GET(ADXC_FRAME_DATA, mosi);
	bool write = mosi & ADXC_FRAME_WRITE;
	u32 miso = adxc_model_shift_out(emul);
	u16 echo = 0;
	bool ok;

	emul->stats.frames++;
	m->burst_armed = false;
	m->pending_idle = false;
	adxc_model_advance(emul, now);

	if (adxc_model_booting(emul, now)) {
		m->pending = adxc_answer(ADXC_REG_NOP, 0, ADXC_SV_INIT, m->tc);
		return miso;
	}
	if (adxc_crc4(mosi) != FIELD_GET(ADXC_FRAME_CRC, mosi)) {
		emul->stats.bad_crc_rx++;
		m->status |= ADXC_STATUS_SPI_ERR;
		m->pending = adxc_answer(ADXC_REG_NOP, 0, ADXC_SV_SPI_ERR, m->tc);
		return miso;
	}

	m->tc = (m->tc + 1) & 3;
	if (write)
		ok = adxc_model_write(emul, addr, data, &echo, rearm, now);
	else
		ok = adxc_model_read(emul, addr, &echo, true);

	if (!ok) {
		emul->stats.bad_access++;
		m->status |= ADXC_STATUS_SPI_ERR;
		m->pending = adxc_answer(addr, 0, ADXC_SV_SPI_ERR, m->tc);
	} else if (adxc_model_booting(emul, now)) {
		/* a software reset: the chip answers as it boots */
		m->pending = adxc_answer(ADXC_REG_NOP, 0, ADXC_SV_INIT, m->tc);
	} else {
		m->pending = adxc_answer(addr, echo, adxc_model_sv(emul), m->tc);
		m->burst_armed = !write && addr == ADXC_REG_BURST_CMD;
		/* The host judges the burst by the state vector it came with */
		m->burst_sv_nok = FIELD_GET(ADXC_FRAME_SV, miso) == ADXC_SV_NOK;
		m->pending_idle = !write && (addr == ADXC_REG_NOP ||
					     addr == ADXC_REG_BURST_CMD);
	}
	return miso;
}

/* The 16-byte period after a read of BURST_CMD (docs/chip.md, burst read) */
void adxc_model_burst(struct adxc_emul *emul, u8 *miso, ktime_t now)
{
	struct adxc_emul_model *m = &emul->model;
	u16 words[ADXC_BURST_WORDS];
	u16 crc, log_flags;
	int i;

	adxc_model_advance(emul, now);
	m->burst_armed = false;
	emul->stats.bursts++;

	words[0] = adxc_model_status(emul);	/* not cleared by a burst */
	words[1] = (u16)adxc_model_out(m, ADXC_CH_TEMP);
	words[2] = (u16)adxc_model_out(m, ADXC_CH_GYRO_Z);
	words[3] = (u16)adxc_model_out(m, ADXC_CH_ACCEL_X);
	words[4] = (u16)adxc_model_out(m, ADXC_CH_ACCEL_Y);
	words[5] = m->part == 1500 ? 0 : (u16)adxc_model_out(m, ADXC_CH_ACCEL_Z);
	words[6] = m->data_cntr;
	for (i = 0; i < ADXC_BURST_WORDS - 1; i++) {
		miso[2 * i] = words[i] >> 8;
		miso[2 * i + 1] = words[i] & 0xFF;
	}
	crc = adxc_crc16(miso, ADXC_BURST_LEN - 2);
	log_flags = m->burst_sv_nok ? ADXC_LOG_SV_NOK : 0;
	if (emul->env.fault_crc) {
		emul->env.fault_crc--;
		crc ^= 0xA5A5;
		log_flags |= ADXC_LOG_BAD_CRC;
	}
	adxc_record_locked(&emul->burst_log, now, words[6], words[0], log_flags);
	miso[ADXC_BURST_LEN - 2] = crc >> 8;
	miso[ADXC_BURST_LEN - 1] = crc & 0xFF;
	m->sample_read = true;

	/* The burst was the answer to the BURST_CMD frame: next comes a NOP */
	m->pending = adxc_answer(ADXC_REG_NOP, 0, adxc_model_sv(emul), m->tc);
	m->pending_idle = true;
}

/* A chip-select period that is neither a frame nor a burst */
void adxc_model_no_frame(struct adxc_emul *emul)
{
	emul->stats.framing_errors++;
	emul->model.burst_armed = false;
}

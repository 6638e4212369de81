// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: the debugfs control interface of README.md,
 * /sys/kernel/debug/adxc150x_emul/. Numbers are read and written in decimal
 * (or 0x-prefixed hex), one value per file.
 */
#include <linux/debugfs.h>
#include <linux/fs.h>
#include <linux/kernel.h>
#include <linux/seq_file.h>
#include <linux/string.h>
#include <linux/uaccess.h>

#include "emul.h"

#define ADXC_SWEEP_AMPLITUDE_MAX	180000	/* m° */
#define ADXC_CTL_BUF			32

enum adxc_param_id {
	ADXC_P_PART,
	ADXC_P_ATTACH,
	ADXC_P_ACCEL_X,
	ADXC_P_ACCEL_Y,
	ADXC_P_ACCEL_Z,
	ADXC_P_GYRO_Z,
	ADXC_P_TEMP,
	ADXC_P_WAVEFORM,
	ADXC_P_SWEEP_AMPLITUDE,
	ADXC_P_SWEEP_PERIOD,
	ADXC_P_FAULT_CRC,
	ADXC_P_FAULT_SV_NOK,
	ADXC_P_FAULT_SPI_ERROR,
	ADXC_P_FAULT_SELFTEST,
	ADXC_P_FAULT_DROP_DRDY,
	ADXC_P_LATCH_IN_BURST,
	ADXC_P_PROD_ID,
	ADXC_P_SERIAL_NUM,
	ADXC_P_BUTTON,
	ADXC_P_ALARM,
};

struct adxc_param {
	const char *name;
	enum adxc_param_id id;
	umode_t mode;
	s64 min;
	s64 max;
};

static const struct adxc_param adxc_params[] = {
	{ "part", ADXC_P_PART, 0644, 1500, 1501 },
	{ "attach", ADXC_P_ATTACH, 0644, 0, 1 },
	{ "accel_x", ADXC_P_ACCEL_X, 0644, S16_MIN, S16_MAX },
	{ "accel_y", ADXC_P_ACCEL_Y, 0644, S16_MIN, S16_MAX },
	{ "accel_z", ADXC_P_ACCEL_Z, 0644, S16_MIN, S16_MAX },
	{ "gyro_z", ADXC_P_GYRO_Z, 0644, S16_MIN, S16_MAX },
	{ "temp", ADXC_P_TEMP, 0644, S16_MIN, S16_MAX },
	{ "waveform", ADXC_P_WAVEFORM, 0644, 0, 0 },
	{ "sweep_amplitude_mdeg", ADXC_P_SWEEP_AMPLITUDE, 0644,
	  -ADXC_SWEEP_AMPLITUDE_MAX, ADXC_SWEEP_AMPLITUDE_MAX },
	{ "sweep_period", ADXC_P_SWEEP_PERIOD, 0644, 1, U32_MAX },
	{ "fault_crc", ADXC_P_FAULT_CRC, 0644, 0, U32_MAX },
	{ "fault_sv_nok", ADXC_P_FAULT_SV_NOK, 0644, 0, 1 },
	{ "fault_spi_error", ADXC_P_FAULT_SPI_ERROR, 0644, 0, U32_MAX },
	{ "fault_selftest", ADXC_P_FAULT_SELFTEST, 0644, 0, 1 },
	{ "fault_drop_drdy", ADXC_P_FAULT_DROP_DRDY, 0644, 0, U32_MAX },
	{ "latch_in_burst", ADXC_P_LATCH_IN_BURST, 0644, 0, U32_MAX },
	{ "prod_id", ADXC_P_PROD_ID, 0644, 0, U16_MAX },
	{ "serial_num", ADXC_P_SERIAL_NUM, 0644, 0, U16_MAX },
	{ "button", ADXC_P_BUTTON, 0644, 0, 1 },
	{ "alarm", ADXC_P_ALARM, 0444, 0, 1 },
};

/* The one emulator instance, set by adxc_control_init() */
static struct adxc_emul *adxc_ctl;

static const enum adxc_chan adxc_param_chan[] = {
	[ADXC_P_ACCEL_X] = ADXC_CH_ACCEL_X,
	[ADXC_P_ACCEL_Y] = ADXC_CH_ACCEL_Y,
	[ADXC_P_ACCEL_Z] = ADXC_CH_ACCEL_Z,
	[ADXC_P_GYRO_Z] = ADXC_CH_GYRO_Z,
	[ADXC_P_TEMP] = ADXC_CH_TEMP,
};

static s64 adxc_param_get_locked(struct adxc_emul *emul, enum adxc_param_id id)
{
	const struct adxc_emul_env *env = &emul->env;

	switch (id) {
	case ADXC_P_PART:
		return env->next_part;
	case ADXC_P_ACCEL_X:
	case ADXC_P_ACCEL_Y:
	case ADXC_P_ACCEL_Z:
	case ADXC_P_GYRO_Z:
	case ADXC_P_TEMP:
		return env->value[adxc_param_chan[id]];
	case ADXC_P_WAVEFORM:
		return env->waveform;
	case ADXC_P_SWEEP_AMPLITUDE:
		return env->sweep_amplitude_mdeg;
	case ADXC_P_SWEEP_PERIOD:
		return env->sweep_period;
	case ADXC_P_FAULT_CRC:
		return env->fault_crc;
	case ADXC_P_FAULT_SV_NOK:
		return env->fault_sv_nok;
	case ADXC_P_FAULT_SPI_ERROR:
		return env->fault_spi_error;
	case ADXC_P_FAULT_SELFTEST:
		return env->fault_selftest;
	case ADXC_P_FAULT_DROP_DRDY:
		return env->fault_drop_drdy;
	case ADXC_P_LATCH_IN_BURST:
		return env->latch_in_burst;
	case ADXC_P_PROD_ID:
		return env->prod_id;
	case ADXC_P_SERIAL_NUM:
		return env->serial_num;
	case ADXC_P_BUTTON:
		return env->button;
	case ADXC_P_ALARM:
		return env->alarm;
	default:
		return 0;
	}
}

static void adxc_param_set_locked(struct adxc_emul *emul,
				  enum adxc_param_id id, s64 v)
{
	struct adxc_emul_env *env = &emul->env;

	switch (id) {
	case ADXC_P_PART:
		env->next_part = (unsigned int)v;
		break;
	case ADXC_P_ACCEL_X:
	case ADXC_P_ACCEL_Y:
	case ADXC_P_ACCEL_Z:
	case ADXC_P_GYRO_Z:
	case ADXC_P_TEMP:
		env->value[adxc_param_chan[id]] = (s16)v;
		break;
	case ADXC_P_WAVEFORM:
		env->waveform = v ? ADXC_WAVE_SWEEP : ADXC_WAVE_STATIC;
		break;
	case ADXC_P_SWEEP_AMPLITUDE:
		env->sweep_amplitude_mdeg = (s32)v;
		break;
	case ADXC_P_SWEEP_PERIOD:
		env->sweep_period = (u32)v;
		break;
	case ADXC_P_FAULT_CRC:
		env->fault_crc = (u32)v;
		break;
	case ADXC_P_FAULT_SV_NOK:
		env->fault_sv_nok = v;
		break;
	case ADXC_P_FAULT_SPI_ERROR:
		env->fault_spi_error = (u32)v;
		break;
	case ADXC_P_FAULT_SELFTEST:
		env->fault_selftest = v;
		break;
	case ADXC_P_FAULT_DROP_DRDY:
		env->fault_drop_drdy = (u32)v;
		break;
	case ADXC_P_LATCH_IN_BURST:
		env->latch_in_burst = (u32)v;
		break;
	case ADXC_P_PROD_ID:
		env->prod_id = (u16)v;
		break;
	case ADXC_P_SERIAL_NUM:
		env->serial_num = (u16)v;
		break;
	default:
		break;
	}
}

static ssize_t adxc_param_read(struct file *file, char __user *ubuf,
			       size_t count, loff_t *ppos)
{
	const struct adxc_param *p = file->private_data;
	struct adxc_emul *emul = adxc_ctl;
	char buf[ADXC_CTL_BUF];
	unsigned long flags;
	int len;
	s64 v;

	if (p->id == ADXC_P_ATTACH) {
		mutex_lock(&emul->ctl_lock);
		v = !!emul->spi;
		mutex_unlock(&emul->ctl_lock);
	} else {
		raw_spin_lock_irqsave(&emul->lock, flags);
		v = adxc_param_get_locked(emul, p->id);
		raw_spin_unlock_irqrestore(&emul->lock, flags);
	}

	if (p->id == ADXC_P_WAVEFORM)
		len = scnprintf(buf, sizeof(buf), "%s\n",
				v == ADXC_WAVE_SWEEP ? "sweep" : "static");
	else
		len = scnprintf(buf, sizeof(buf), "%lld\n", v);
	return simple_read_from_buffer(ubuf, count, ppos, buf, len);
}

static int adxc_param_parse(const struct adxc_param *p, const char __user *ubuf,
			    size_t count, s64 *v)
{
	char buf[ADXC_CTL_BUF];
	int ret;

	if (count >= sizeof(buf))
		return -EINVAL;
	if (copy_from_user(buf, ubuf, count))
		return -EFAULT;
	buf[count] = '\0';

	if (p->id == ADXC_P_WAVEFORM) {
		if (sysfs_streq(buf, "static"))
			*v = ADXC_WAVE_STATIC;
		else if (sysfs_streq(buf, "sweep"))
			*v = ADXC_WAVE_SWEEP;
		else
			return -EINVAL;
		return 0;
	}
	ret = kstrtoll(strim(buf), 0, v);
	if (ret)
		return ret;
	if (*v < p->min || *v > p->max)
		return -ERANGE;
	/* "part" takes exactly 1500 or 1501 */
	return 0;
}

static ssize_t adxc_param_write(struct file *file, const char __user *ubuf,
				size_t count, loff_t *ppos)
{
	const struct adxc_param *p = file->private_data;
	struct adxc_emul *emul = adxc_ctl;
	unsigned long flags;
	int ret = 0;
	s64 v;

	ret = adxc_param_parse(p, ubuf, count, &v);
	if (ret)
		return ret;

	switch (p->id) {
	case ADXC_P_ATTACH:
		mutex_lock(&emul->ctl_lock);
		if (v)
			ret = adxc_spi_attach(emul);
		else
			adxc_spi_detach(emul);
		mutex_unlock(&emul->ctl_lock);
		break;
	case ADXC_P_BUTTON:
		adxc_gpio_set_button(emul, v);
		break;
	case ADXC_P_ALARM:
		return -EPERM;
	default:
		raw_spin_lock_irqsave(&emul->lock, flags);
		adxc_param_set_locked(emul, p->id, v);
		raw_spin_unlock_irqrestore(&emul->lock, flags);
		break;
	}
	return ret ? ret : count;
}

static const struct file_operations adxc_param_fops = {
	.owner = THIS_MODULE,
	.open = simple_open,
	.read = adxc_param_read,
	.write = adxc_param_write,
	.llseek = default_llseek,
};

struct adxc_reg_snap {
	u8 addr;
	u16 val;
};

static int adxc_regs_show(struct seq_file *s, void *unused)
{
	struct adxc_emul *emul = s->private;
	struct adxc_reg_snap snap[64];
	unsigned int n = 0, i;
	unsigned long flags;
	ktime_t now;
	int addr;

	raw_spin_lock_irqsave(&emul->lock, flags);
	now = ktime_get();
	for (addr = 0; addr <= 0x7E && n < ARRAY_SIZE(snap); addr += 2) {
		u16 val;

		if (adxc_model_reg_peek(emul, (u8)addr, &val, now)) {
			snap[n].addr = (u8)addr;
			snap[n].val = val;
			n++;
		}
	}
	raw_spin_unlock_irqrestore(&emul->lock, flags);

	for (i = 0; i < n; i++)
		seq_printf(s, "0x%02X 0x%04X %s\n", snap[i].addr, snap[i].val,
			   adxc_model_reg_name(snap[i].addr));
	return 0;
}
DEFINE_SHOW_ATTRIBUTE(adxc_regs);

static int adxc_stats_show(struct seq_file *s, void *unused)
{
	struct adxc_emul *emul = s->private;
	struct adxc_emul_stats st;
	unsigned long flags;
	bool booting, reset_line;

	raw_spin_lock_irqsave(&emul->lock, flags);
	st = emul->stats;
	booting = adxc_model_booting(emul, ktime_get());
	reset_line = emul->env.reset_line;
	raw_spin_unlock_irqrestore(&emul->lock, flags);

	seq_printf(s, "frames %llu\n", st.frames);
	seq_printf(s, "bursts %llu\n", st.bursts);
	seq_printf(s, "bad_crc_rx %llu\n", st.bad_crc_rx);
	seq_printf(s, "drdy %llu\n", st.drdy);
	seq_printf(s, "drdy_dropped %llu\n", st.drdy_dropped);
	seq_printf(s, "resets %llu\n", st.resets);
	seq_printf(s, "framing_errors %llu\n", st.framing_errors);
	seq_printf(s, "bad_access %llu\n", st.bad_access);
	seq_printf(s, "spi_errors_injected %llu\n", st.spi_errors_injected);
	seq_printf(s, "samples %llu\n", st.samples);
	seq_printf(s, "booting %d\n", booting);
	seq_printf(s, "drdy_irq_type %u\n",
		   READ_ONCE(emul->irq_type[ADXC_HWIRQ_DRDY]));
	seq_printf(s, "reset_pulses %llu\n", st.reset_pulses);
	seq_printf(s, "reset_line %d\n", reset_line);
	return 0;
}
DEFINE_SHOW_ATTRIBUTE(adxc_stats);

void adxc_control_init(struct adxc_emul *emul)
{
	unsigned int i;

	adxc_ctl = emul;
	/* debugfs failures are not errors: the emulator works without it */
	emul->debugfs = debugfs_create_dir("adxc150x_emul", NULL);
	for (i = 0; i < ARRAY_SIZE(adxc_params); i++)
		debugfs_create_file(adxc_params[i].name, adxc_params[i].mode,
				    emul->debugfs, (void *)&adxc_params[i],
				    &adxc_param_fops);
	debugfs_create_file("regs", 0444, emul->debugfs, emul, &adxc_regs_fops);
	debugfs_create_file("stats", 0444, emul->debugfs, emul,
			    &adxc_stats_fops);
	adxc_record_debugfs(emul);
	adxc_power_init(emul);
}

void adxc_control_exit(struct adxc_emul *emul)
{
	/* waits for the control writes under way */
	debugfs_remove_recursive(emul->debugfs);
	emul->debugfs = NULL;
}

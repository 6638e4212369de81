// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: system sleep. A real part on a rail that is
 * switched off in suspend comes back from a power-on reset: every RW register
 * at its default, DATA_CNTR at 0, 50 ms of boot. The emulator's SPI controller
 * gets a PM domain whose resume does that to the attached part (debugfs
 * "power_loss", on by default), so a driver's resume must put its whole
 * configuration back. The controller is the part's parent: it resumes before
 * the part's driver does, as a regulator would.
 */
#include <linux/debugfs.h>
#include <linux/device.h>
#include <linux/pm.h>
#include <linux/pm_domain.h>
#include <linux/spi/spi.h>

#include "emul.h"

static int adxc_power_resume(struct device *dev)
{
	/* the controller's devdata */
	struct adxc_emul *emul = dev_get_drvdata(dev);
	unsigned long flags;

	if (!READ_ONCE(emul->power_loss))
		return 0;

	raw_spin_lock_irqsave(&emul->lock, flags);
	if (emul->timer_running) {
		adxc_model_power_up(emul, emul->model.part, ktime_get());
		/* the default DEC_RATE: the timer follows it at once */
		adxc_drdy_rearm_locked(emul);
		emul->power_losses++;
	}
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	return 0;
}

static struct dev_pm_domain adxc_power_domain = {
	.ops = {
		SET_SYSTEM_SLEEP_PM_OPS(NULL, adxc_power_resume)
	},
};

/* After the controller is registered, with the debugfs directory there */
void adxc_power_init(struct adxc_emul *emul)
{
	emul->power_loss = true;
	dev_pm_domain_set(&emul->ctlr->dev, &adxc_power_domain);
	debugfs_create_bool("power_loss", 0644, emul->debugfs, &emul->power_loss);
	debugfs_create_u64("power_losses", 0444, emul->debugfs,
			   &emul->power_losses);
}

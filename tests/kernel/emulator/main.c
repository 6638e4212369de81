// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator (test only): a software SPI controller with the
 * part behind it, its DRDY interrupt and the module's alarm/button GPIOs.
 * See README.md for the control interface.
 */
#include <linux/module.h>
#include <linux/moduleparam.h>
#include <linux/platform_device.h>

#include "emul.h"

static bool attach = true;
module_param(attach, bool, 0444);
MODULE_PARM_DESC(attach, "attach the part at load (default 1)");

static uint part = 1501;
module_param(part, uint, 0444);
MODULE_PARM_DESC(part, "1500 or 1501, the part the next attach creates (default 1501)");

static struct adxc_emul adxc_emul_dev;

static void adxc_env_defaults(struct adxc_emul_env *env)
{
	env->next_part = part;
	env->value[ADXC_CH_ACCEL_Z] = 16384;	/* flat: +1 g on z */
	env->waveform = ADXC_WAVE_STATIC;
	env->sweep_amplitude_mdeg = 20000;
	env->sweep_period = 2000;
}

/*
 * Everything after the platform device exists, whether the module made it
 * (no device tree) or the tree did (emul_of.c)
 */
int adxc_emul_start(struct adxc_emul *emul)
{
	int ret;

	emul->env.reset_line = true;	/* RST released */
	ret = adxc_record_init(emul);
	if (ret)
		return ret;
	ret = adxc_irq_init(emul);
	if (ret)
		goto err_record;
	ret = adxc_gpio_init(emul);
	if (ret)
		goto err_irq;
	ret = adxc_spi_register(emul);
	if (ret)
		goto err_gpio;
	adxc_control_init(emul);

	if (attach) {
		mutex_lock(&emul->ctl_lock);
		ret = adxc_spi_attach(emul);
		mutex_unlock(&emul->ctl_lock);
		if (ret)
			goto err_control;
	}
	return 0;

err_control:
	adxc_control_exit(emul);
	adxc_spi_unregister(emul);
err_gpio:
	adxc_gpio_exit(emul);
err_irq:
	adxc_irq_exit(emul);
err_record:
	adxc_record_exit(emul);
	return ret;
}

void adxc_emul_stop(struct adxc_emul *emul)
{
	adxc_control_exit(emul);
	mutex_lock(&emul->ctl_lock);
	adxc_spi_detach(emul);
	mutex_unlock(&emul->ctl_lock);
	adxc_spi_unregister(emul);
	adxc_gpio_exit(emul);
	adxc_irq_exit(emul);
	adxc_record_exit(emul);
}

static int __init adxc_emul_init(void)
{
	struct adxc_emul *emul = &adxc_emul_dev;
	int ret;

	if (part != 1500 && part != 1501)
		return -EINVAL;

	mutex_init(&emul->ctl_lock);
	raw_spin_lock_init(&emul->lock);
	adxc_env_defaults(&emul->env);

	/* A device tree that describes the emulator brings its own device */
	ret = adxc_of_init(emul);
	if (ret != -ENODEV)
		return ret;

	emul->pdev = platform_device_register_simple("adxc150x-emul",
						     PLATFORM_DEVID_NONE,
						     NULL, 0);
	if (IS_ERR(emul->pdev))
		return PTR_ERR(emul->pdev);

	ret = adxc_emul_start(emul);
	if (ret)
		platform_device_unregister(emul->pdev);
	return ret;
}
module_init(adxc_emul_init);

static void __exit adxc_emul_exit(void)
{
	struct adxc_emul *emul = &adxc_emul_dev;

	if (emul->from_tree) {
		adxc_of_exit(emul);
		return;
	}
	adxc_emul_stop(emul);
	platform_device_unregister(emul->pdev);
}
module_exit(adxc_emul_exit);

MODULE_DESCRIPTION("ADXC1500/ADXC1501 emulator for the tilt driver tests");
MODULE_AUTHOR("tilt project");
MODULE_LICENSE("GPL");

// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: described by a device tree, as a board is.
 *
 * When the tree has a "tilt,adxc150x-emul" node (tests/kernel/arm64/), the
 * emulator is the platform driver of that node instead of making a device
 * of its own: its interrupt domain and GPIO chip are created on the node,
 * then its SPI controller is registered with the same node, so the SPI core
 * instantiates the part from the node's child and the driver under test
 * probes through its of_match_table, with its interrupt, reset line and
 * supply resolved from the tree.
 */
#include <linux/device.h>
#include <linux/mod_devicetable.h>
#include <linux/module.h>
#include <linux/of.h>
#include <linux/platform_device.h>

#include "emul.h"

static const struct of_device_id adxc_of_match[] = {
	{ .compatible = "tilt,adxc150x-emul" },
	{ }
};
MODULE_DEVICE_TABLE(of, adxc_of_match);

/* The module's one emulator, which the tree's node, if any, drives */
static struct adxc_emul *adxc_of_emul;

static void adxc_of_stop(void *data)
{
	struct adxc_emul *emul = data;

	adxc_emul_stop(emul);
	emul->pdev = NULL;
}

static int adxc_of_probe(struct platform_device *pdev)
{
	struct adxc_emul *emul = adxc_of_emul;
	int ret;

	if (emul->pdev)
		return dev_err_probe(&pdev->dev, -EBUSY,
				     "one emulator only: %pOF drives it\n",
				     emul->pdev->dev.of_node);
	emul->pdev = pdev;
	ret = adxc_emul_start(emul);
	if (ret) {
		emul->pdev = NULL;
		return dev_err_probe(&pdev->dev, ret, "failed to start\n");
	}
	return devm_add_action_or_reset(&pdev->dev, adxc_of_stop, emul);
}

static struct platform_driver adxc_of_driver = {
	.driver = {
		.name = "adxc150x-emul",
		.of_match_table = adxc_of_match,
	},
	.probe = adxc_of_probe,
};

int adxc_of_init(struct adxc_emul *emul)
{
	struct device_node *np;
	int ret;

	np = of_find_matching_node(NULL, adxc_of_match);
	if (!np)
		return -ENODEV;
	of_node_put(np);

	adxc_of_emul = emul;
	emul->from_tree = true;
	ret = platform_driver_register(&adxc_of_driver);
	if (ret)
		emul->from_tree = false;
	return ret;
}

void adxc_of_exit(struct adxc_emul *emul)
{
	platform_driver_unregister(&adxc_of_driver);
}

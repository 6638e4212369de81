// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: the output data rate and the DRDY interrupt.
 *
 * An hrtimer at the ODR runs while the part is attached and latches one
 * sample per expiry, so data advances whether DRDY is enabled or not; a
 * late expiry (guest scheduling) latches one sample, not the missed ones, so
 * DATA_CNTR gaps only ever come from the host. DRDY pulses, only when
 * CONFIG.DRDY_EN is set, are delivered through a small irq domain that also
 * carries the GPIO chip's button interrupt. Each pulse is one interrupt
 * whatever the trigger type the consumer asked for: the type is recorded,
 * and polarity would only matter to a level consumer of the wrong sense.
 */
#include <linux/interrupt.h>
#include <linux/irq.h>
#include <linux/irqdomain.h>
#include <linux/platform_device.h>
#include <linux/property.h>

#include "compat.h"
#include "emul.h"

static void adxc_irq_noop(struct irq_data *d)
{
}

static int adxc_irq_set_type(struct irq_data *d, unsigned int type)
{
	struct adxc_emul *emul = irq_data_get_irq_chip_data(d);
	irq_hw_number_t hw = irqd_to_hwirq(d);

	if (hw >= ADXC_HWIRQ_NUM)
		return -EINVAL;
	WRITE_ONCE(emul->irq_type[hw], type & IRQ_TYPE_SENSE_MASK);
	return 0;
}

static struct irq_chip adxc_irq_chip = {
	.name = "adxc150x-emul",
	.irq_mask = adxc_irq_noop,
	.irq_unmask = adxc_irq_noop,
	.irq_set_type = adxc_irq_set_type,
};

static int adxc_irq_map(struct irq_domain *d, unsigned int virq,
			irq_hw_number_t hw)
{
	irq_set_chip_data(virq, d->host_data);
	irq_set_chip_and_handler(virq, &adxc_irq_chip, handle_simple_irq);
	return 0;
}

static const struct irq_domain_ops adxc_irq_ops = {
	.map = adxc_irq_map,
	/* a tree's consumers may give the trigger type (#interrupt-cells = 2) */
	.xlate = irq_domain_xlate_onetwocell,
};

unsigned int adxc_irq_virq(struct adxc_emul *emul, enum adxc_hwirq hwirq)
{
	return irq_find_mapping(emul->irq_domain, hwirq);
}

/*
 * Only an interrupt somebody requested is fired: one fired into a disabled
 * descriptor stays pending and would be replayed, as a stale edge, to the
 * next consumer that requests it.
 */
static bool adxc_irq_wanted(struct adxc_emul *emul, enum adxc_hwirq hwirq)
{
	unsigned int virq = adxc_irq_virq(emul, hwirq);

	return virq && irq_has_action(virq);
}

/* From any context (debugfs writes) */
void adxc_irq_fire_safe(struct adxc_emul *emul, enum adxc_hwirq hwirq)
{
	if (adxc_irq_wanted(emul, hwirq))
		generic_handle_domain_irq_safe(emul->irq_domain, hwirq);
}

static enum hrtimer_restart adxc_drdy_tick(struct hrtimer *timer)
{
	struct adxc_emul *emul = container_of(timer, struct adxc_emul, timer);
	enum hrtimer_restart ret = HRTIMER_RESTART;
	unsigned long flags;
	bool fire;

	raw_spin_lock_irqsave(&emul->lock, flags);
	if (!emul->timer_running) {
		raw_spin_unlock_irqrestore(&emul->lock, flags);
		return HRTIMER_NORESTART;
	}
	fire = adxc_model_latch(emul, ktime_get());
	/*
	 * A new ODR re-armed the timer while this expiry was on its way (the
	 * restart happens under emul->lock, so this test is exact).
	 */
	if (hrtimer_is_queued(timer))
		ret = HRTIMER_NORESTART;
	else
		hrtimer_forward_now(timer, adxc_model_period(emul));
	raw_spin_unlock_irqrestore(&emul->lock, flags);

	/* hard irq context, as generic_handle_domain_irq() wants */
	if (fire && adxc_irq_wanted(emul, ADXC_HWIRQ_DRDY))
		generic_handle_domain_irq(emul->irq_domain, ADXC_HWIRQ_DRDY);
	return ret;
}

/* A new ODR (or a reset) takes effect now, not at the old period's end */
void adxc_drdy_rearm_locked(struct adxc_emul *emul)
{
	lockdep_assert_held(&emul->lock);
	if (emul->timer_running)
		hrtimer_start(&emul->timer, adxc_model_period(emul),
			      HRTIMER_MODE_REL_HARD);
}

void adxc_drdy_start(struct adxc_emul *emul)
{
	unsigned long flags;

	raw_spin_lock_irqsave(&emul->lock, flags);
	emul->timer_running = true;
	adxc_drdy_rearm_locked(emul);
	raw_spin_unlock_irqrestore(&emul->lock, flags);
}

void adxc_drdy_stop(struct adxc_emul *emul)
{
	unsigned long flags;

	raw_spin_lock_irqsave(&emul->lock, flags);
	emul->timer_running = false;
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	/* waits for a running expiry, which sees timer_running and stops */
	hrtimer_cancel(&emul->timer);
}

int adxc_irq_init(struct adxc_emul *emul)
{
	static const unsigned int types[ADXC_HWIRQ_NUM] = {
		[ADXC_HWIRQ_DRDY] = IRQ_TYPE_EDGE_RISING,	/* CONFIG default */
		[ADXC_HWIRQ_BUTTON] = IRQ_TYPE_EDGE_BOTH,
	};
	struct fwnode_handle *fwnode;
	unsigned int hw, virq;
	int ret;

	adxc_hrtimer_setup(&emul->timer, adxc_drdy_tick, CLOCK_MONOTONIC,
			   HRTIMER_MODE_REL_HARD);

	/* From a tree the domain is its node's, for the consumers' interrupts */
	fwnode = dev_fwnode(&emul->pdev->dev);
	if (!fwnode) {
		emul->irq_fwnode = irq_domain_alloc_named_fwnode("adxc150x-emul");
		if (!emul->irq_fwnode)
			return -ENOMEM;
		fwnode = emul->irq_fwnode;
	}
	emul->irq_domain = irq_domain_create_linear(fwnode, ADXC_HWIRQ_NUM,
						    &adxc_irq_ops, emul);
	if (!emul->irq_domain) {
		ret = -ENOMEM;
		goto err_fwnode;
	}
	for (hw = 0; hw < ADXC_HWIRQ_NUM; hw++) {
		virq = irq_create_mapping(emul->irq_domain, hw);
		if (!virq) {
			ret = -ENOSPC;
			goto err_domain;
		}
		/* a tree's consumer gives the type, which must not clash */
		if (!emul->from_tree)
			irq_set_irq_type(virq, types[hw]);
	}
	return 0;

err_domain:
	adxc_irq_exit(emul);
	return ret;
err_fwnode:
	if (emul->irq_fwnode)
		irq_domain_free_fwnode(emul->irq_fwnode);
	emul->irq_fwnode = NULL;
	return ret;
}

void adxc_irq_exit(struct adxc_emul *emul)
{
	unsigned int hw, virq;

	for (hw = 0; hw < ADXC_HWIRQ_NUM; hw++) {
		virq = irq_find_mapping(emul->irq_domain, hw);
		if (virq)
			irq_dispose_mapping(virq);
	}
	irq_domain_remove(emul->irq_domain);
	emul->irq_domain = NULL;
	if (emul->irq_fwnode)
		irq_domain_free_fwnode(emul->irq_fwnode);
	emul->irq_fwnode = NULL;
}

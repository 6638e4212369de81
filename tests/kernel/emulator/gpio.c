// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: the GPIO chip standing in for the module's
 * alarm output and push button, for tiltd. Line 0 `tilt-alarm` is an output
 * driven by the host (read back through debugfs `alarm`), line 1
 * `tilt-button` an input set through debugfs `button`, with an edge
 * interrupt so that a gpiod edge-event request works. Line 2 `tilt-reset`
 * is the part's RST input (active low, an output of the host): releasing
 * it restarts the part as a power-up does (the 50 ms boot), and the
 * releases are counted (stats `reset_pulses`).
 */
#include <linux/gpio/driver.h>
#include <linux/platform_device.h>

#include "emul.h"

static const char * const adxc_gpio_names[ADXC_GPIO_NUM] = {
	[ADXC_GPIO_ALARM] = "tilt-alarm",
	[ADXC_GPIO_BUTTON] = "tilt-button",
	[ADXC_GPIO_RESET] = "tilt-reset",
};

static int adxc_gpio_get_direction(struct gpio_chip *gc, unsigned int offset)
{
	return offset == ADXC_GPIO_BUTTON ? GPIO_LINE_DIRECTION_IN :
					    GPIO_LINE_DIRECTION_OUT;
}

static int adxc_gpio_direction_input(struct gpio_chip *gc, unsigned int offset)
{
	return offset == ADXC_GPIO_BUTTON ? 0 : -EINVAL;
}

static void adxc_gpio_set(struct gpio_chip *gc, unsigned int offset, int value)
{
	struct adxc_emul *emul = gpiochip_get_data(gc);
	unsigned long flags;

	raw_spin_lock_irqsave(&emul->lock, flags);
	if (offset == ADXC_GPIO_ALARM) {
		emul->env.alarm = value;
	} else if (offset == ADXC_GPIO_RESET) {
		if (value && !emul->env.reset_line) {
			/* released: the part boots as after power-up */
			adxc_model_power_up(emul, emul->model.part, ktime_get());
			adxc_drdy_rearm_locked(emul);
			emul->stats.reset_pulses++;
		}
		emul->env.reset_line = value;
	}
	raw_spin_unlock_irqrestore(&emul->lock, flags);
}

static int adxc_gpio_direction_output(struct gpio_chip *gc,
				      unsigned int offset, int value)
{
	if (offset == ADXC_GPIO_BUTTON)
		return -EINVAL;
	adxc_gpio_set(gc, offset, value);
	return 0;
}

static int adxc_gpio_get(struct gpio_chip *gc, unsigned int offset)
{
	struct adxc_emul *emul = gpiochip_get_data(gc);
	unsigned long flags;
	int value;

	raw_spin_lock_irqsave(&emul->lock, flags);
	switch (offset) {
	case ADXC_GPIO_ALARM:
		value = emul->env.alarm;
		break;
	case ADXC_GPIO_RESET:
		value = emul->env.reset_line;
		break;
	default:
		value = emul->env.button;
		break;
	}
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	return value;
}

static int adxc_gpio_to_irq(struct gpio_chip *gc, unsigned int offset)
{
	struct adxc_emul *emul = gpiochip_get_data(gc);

	if (offset != ADXC_GPIO_BUTTON)
		return -ENXIO;
	return adxc_irq_virq(emul, ADXC_HWIRQ_BUTTON) ?: -ENXIO;
}

/* From debugfs: a change of the button is an edge on its interrupt */
void adxc_gpio_set_button(struct adxc_emul *emul, bool value)
{
	unsigned long flags;
	unsigned int type;
	bool old;

	raw_spin_lock_irqsave(&emul->lock, flags);
	old = emul->env.button;
	emul->env.button = value;
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	if (old == value)
		return;

	type = READ_ONCE(emul->irq_type[ADXC_HWIRQ_BUTTON]);
	if ((value && (type & (IRQ_TYPE_EDGE_RISING | IRQ_TYPE_LEVEL_HIGH))) ||
	    (!value && (type & (IRQ_TYPE_EDGE_FALLING | IRQ_TYPE_LEVEL_LOW))))
		adxc_irq_fire_safe(emul, ADXC_HWIRQ_BUTTON);
}

int adxc_gpio_init(struct adxc_emul *emul)
{
	struct gpio_chip *gc = &emul->gc;
	int ret;

	gc->label = "adxc150x-emul";
	gc->parent = &emul->pdev->dev;
	gc->owner = THIS_MODULE;
	gc->base = -1;
	gc->ngpio = ADXC_GPIO_NUM;
	gc->names = adxc_gpio_names;
	gc->can_sleep = false;
	gc->get_direction = adxc_gpio_get_direction;
	gc->direction_input = adxc_gpio_direction_input;
	gc->direction_output = adxc_gpio_direction_output;
	gc->get = adxc_gpio_get;
	gc->set = adxc_gpio_set;
	gc->to_irq = adxc_gpio_to_irq;

	ret = gpiochip_add_data(gc, emul);
	if (ret)
		return ret;
	emul->gc_added = true;
	return 0;
}

void adxc_gpio_exit(struct adxc_emul *emul)
{
	if (emul->gc_added)
		gpiochip_remove(&emul->gc);
	emul->gc_added = false;
}

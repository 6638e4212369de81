// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: the software SPI controller the part sits on.
 *
 * A message is cut into chip-select periods (a transfer with cs_change ends
 * one, so does the end of the message); each period is decoded as a whole:
 * 4 bytes are a frame, 16 bytes right after a read of BURST_CMD in the same
 * message are a burst, anything else is a framing error whose MISO is zero.
 * cs_change on the last transfer (keep CS asserted after the message) is not
 * modelled: the end of a message always ends the period.
 */
#include <linux/errno.h>
#include <linux/list.h>
#include <linux/platform_device.h>
#include <linux/property.h>
#include <linux/spi/spi.h>
#include <linux/string.h>

#include "compat.h"
#include "emul.h"

#define ADXC_SPI_MAX_HZ		8000000	/* the part's limit (docs/chip.md) */
#define ADXC_SPI_DEFAULT_HZ	4000000
/* What the controller accepts, so a host that exceeds the part's limit is seen */
#define ADXC_SPI_CTLR_MAX_HZ	50000000

static const char * const adxc_mount_matrix[] = {
	"1", "0", "0",
	"0", "1", "0",
	"0", "0", "1",
};

static const struct property_entry adxc_props[] = {
	PROPERTY_ENTRY_STRING("label", "tilt-emul"),
	PROPERTY_ENTRY_STRING_ARRAY("mount-matrix", adxc_mount_matrix),
	{ }
};

static const struct software_node adxc_swnode = {
	.name = "adxc150x-emul",
	.properties = adxc_props,
};

static unsigned int adxc_word_bytes(const struct spi_transfer *x)
{
	if (x->bits_per_word <= 8)
		return 1;
	return x->bits_per_word <= 16 ? 2 : 4;
}

/*
 * Byte @off of the transfer in wire order: with words wider than 8 bits the
 * buffer holds CPU-order words that go out MSB first.
 */
static u8 adxc_wire_get(const struct spi_transfer *x, unsigned int off)
{
	const u8 *buf = x->tx_buf;
	unsigned int wb = adxc_word_bytes(x);
	unsigned int base = off - off % wb, shift = 8 * (wb - 1 - off % wb);
	u16 w16;
	u32 w32;

	if (!buf)
		return 0;
	switch (wb) {
	case 2:
		memcpy(&w16, buf + base, sizeof(w16));
		return (w16 >> shift) & 0xFF;
	case 4:
		memcpy(&w32, buf + base, sizeof(w32));
		return (w32 >> shift) & 0xFF;
	default:
		return buf[off];
	}
}

static void adxc_wire_put(const struct spi_transfer *x, unsigned int off, u8 v)
{
	u8 *buf = x->rx_buf;
	unsigned int wb = adxc_word_bytes(x);
	unsigned int base = off - off % wb, shift = 8 * (wb - 1 - off % wb);
	u16 w16;
	u32 w32;

	if (!buf)
		return;
	switch (wb) {
	case 2:
		memcpy(&w16, buf + base, sizeof(w16));
		w16 = (w16 & ~(0xFF << shift)) | (v << shift);
		memcpy(buf + base, &w16, sizeof(w16));
		break;
	case 4:
		memcpy(&w32, buf + base, sizeof(w32));
		w32 = (w32 & ~(0xFFU << shift)) | ((u32)v << shift);
		memcpy(buf + base, &w32, sizeof(w32));
		break;
	default:
		buf[off] = v;
		break;
	}
}

/* Whether the host talks the part's link at all: mode 3, MSB first, ≤ 8 MHz */
static bool adxc_link_ok(const struct spi_device *spi,
			 const struct spi_transfer *x)
{
	if ((spi->mode & (SPI_CPOL | SPI_CPHA | SPI_LSB_FIRST)) != SPI_MODE_3)
		return false;
	return x->speed_hz <= ADXC_SPI_MAX_HZ;
}

static u32 adxc_be32(const u8 *b)
{
	return (u32)b[0] << 24 | (u32)b[1] << 16 | (u32)b[2] << 8 | b[3];
}

static void adxc_put_be32(u32 v, u8 *b)
{
	b[0] = v >> 24;
	b[1] = (v >> 16) & 0xFF;
	b[2] = (v >> 8) & 0xFF;
	b[3] = v & 0xFF;
}

struct adxc_period {
	struct spi_transfer *first;
	struct spi_transfer *last;
	unsigned int len;
	bool link_ok;
};

/* Copies the period's MOSI (up to @n bytes) into @tx, in wire order */
static void adxc_period_gather(struct spi_message *msg,
			       const struct adxc_period *p, u8 *tx,
			       unsigned int n)
{
	struct spi_transfer *x = p->first;
	unsigned int pos = 0, off;

	for (;;) {
		for (off = 0; off < x->len && pos < n; off++)
			tx[pos++] = adxc_wire_get(x, off);
		if (x == p->last)
			break;
		x = list_next_entry(x, transfer_list);
	}
}

/* Copies @rx (@n bytes, zeros past it) to the period's MISO buffers */
static void adxc_period_scatter(struct spi_message *msg,
				const struct adxc_period *p, const u8 *rx,
				unsigned int n)
{
	struct spi_transfer *x = p->first;
	unsigned int pos = 0, off;

	for (;;) {
		for (off = 0; off < x->len; off++, pos++)
			adxc_wire_put(x, off, pos < n ? rx[pos] : 0);
		if (x == p->last)
			break;
		x = list_next_entry(x, transfer_list);
	}
}

static void adxc_period_run(struct adxc_emul *emul, struct spi_message *msg,
			    const struct adxc_period *p)
{
	u8 tx[ADXC_BURST_LEN], rx[ADXC_BURST_LEN] = { };
	bool frame = p->link_ok && p->len == ADXC_FRAME_LEN;
	bool burst = p->link_ok && p->len == ADXC_BURST_LEN;
	unsigned long flags;
	bool rearm = false, fire = false;
	ktime_t now;

	if (frame)
		adxc_period_gather(msg, p, tx, ADXC_FRAME_LEN);

	raw_spin_lock_irqsave(&emul->lock, flags);
	now = ktime_get();
	if (frame) {
		adxc_put_be32(adxc_model_frame(emul, adxc_be32(tx), now, &rearm),
			      rx);
	} else if (burst && emul->model.burst_armed) {
		/*
		 * latch_in_burst: a sample (and its DRDY) comes just as the
		 * burst starts, so the burst brings it, and the DRDY counts
		 * before the host's read ends: the race a late handler runs.
		 * The output data rate's grid moves to it, as if the burst had
		 * begun on a grid point: the next sample is a period away.
		 */
		if (emul->env.latch_in_burst) {
			emul->env.latch_in_burst--;
			fire = adxc_model_latch(emul, now);
			rearm = true;
		}
		adxc_model_burst(emul, rx, now);
	} else {
		adxc_model_no_frame(emul);
		burst = false;
	}
	if (rearm)
		adxc_drdy_rearm_locked(emul);
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	if (fire)
		adxc_irq_fire_safe(emul, ADXC_HWIRQ_DRDY);

	adxc_period_scatter(msg, p, rx,
			    frame ? ADXC_FRAME_LEN : burst ? ADXC_BURST_LEN : 0);
}

static int adxc_transfer_one_message(struct spi_controller *ctlr,
				     struct spi_message *msg)
{
	struct adxc_emul *emul = spi_controller_get_devdata(ctlr);
	struct adxc_period p = { };
	struct spi_transfer *x;
	unsigned long flags;
	bool inject = false;

	raw_spin_lock_irqsave(&emul->lock, flags);
	if (emul->env.fault_spi_error) {
		emul->env.fault_spi_error--;
		emul->stats.spi_errors_injected++;
		inject = true;
	}
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	if (inject) {
		msg->status = -EIO;
		goto out;
	}

	list_for_each_entry(x, &msg->transfers, transfer_list) {
		if (!p.first) {
			p.first = x;
			p.len = 0;
			p.link_ok = true;
		}
		p.len += x->len;
		p.link_ok &= adxc_link_ok(msg->spi, x);
		msg->actual_length += x->len;
		if (x->cs_change || list_is_last(&x->transfer_list,
						 &msg->transfers)) {
			p.last = x;
			adxc_period_run(emul, msg, &p);
			p.first = NULL;
		}
	}

	/* A burst is one message: a read of BURST_CMD does not outlive it */
	raw_spin_lock_irqsave(&emul->lock, flags);
	emul->model.burst_armed = false;
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	msg->status = 0;
out:
	spi_finalize_current_message(ctlr);
	return 0;
}

static struct spi_controller *adxc_spi_new_controller(struct adxc_emul *emul)
{
	struct spi_controller *ctlr;
	int ret;

	ctlr = adxc_spi_alloc_host(&emul->pdev->dev);
	if (!ctlr)
		return ERR_PTR(-ENOMEM);
	ctlr->bus_num = -1;
	ctlr->num_chipselect = 1;
	/* Accept what the part does not, so a wrong setting is seen as such */
	ctlr->mode_bits = SPI_CPOL | SPI_CPHA | SPI_LSB_FIRST;
	ctlr->bits_per_word_mask = SPI_BPW_MASK(8) | SPI_BPW_MASK(16) |
				   SPI_BPW_MASK(32);
	ctlr->max_speed_hz = ADXC_SPI_CTLR_MAX_HZ;
	ctlr->transfer_one_message = adxc_transfer_one_message;
	spi_controller_set_devdata(ctlr, emul);
	/* From a tree, its node's children are the devices on the bus */
	device_set_node(&ctlr->dev, dev_fwnode(&emul->pdev->dev));

	ret = spi_register_controller(ctlr);
	if (ret) {
		spi_controller_put(ctlr);
		return ERR_PTR(ret);
	}
	return ctlr;
}

static int adxc_spi_first_child(struct device *dev, void *data)
{
	*(struct spi_device **)data = to_spi_device(dev);
	return 1;
}

/*
 * From a tree, the part is the node's child, which the SPI core instantiates
 * when the controller registers: it is powered first, so the driver's probe
 * finds it running, and it stays on the bus (attach and detach bind and
 * unbind its driver, see adxc_spi_attach()).
 */
static int adxc_spi_register_tree(struct adxc_emul *emul)
{
	struct spi_controller *ctlr;
	struct spi_device *spi = NULL;
	unsigned long flags;

	raw_spin_lock_irqsave(&emul->lock, flags);
	adxc_model_power_up(emul, emul->env.next_part, ktime_get());
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	adxc_drdy_start(emul);

	ctlr = adxc_spi_new_controller(emul);
	if (IS_ERR(ctlr)) {
		adxc_drdy_stop(emul);
		return PTR_ERR(ctlr);
	}
	device_for_each_child(&ctlr->dev, &spi, adxc_spi_first_child);
	if (!spi) {
		dev_err(&emul->pdev->dev, "no SPI device node under %pOF\n",
			emul->pdev->dev.of_node);
		spi_unregister_controller(ctlr);
		adxc_drdy_stop(emul);
		return -ENODEV;
	}
	emul->ctlr = ctlr;
	emul->tree_spi = spi;
	emul->spi = spi;
	return 0;
}

int adxc_spi_register(struct adxc_emul *emul)
{
	struct spi_controller *ctlr;
	int ret;

	if (emul->from_tree)
		return adxc_spi_register_tree(emul);

	ret = software_node_register(&adxc_swnode);
	if (ret)
		return ret;

	ctlr = adxc_spi_new_controller(emul);
	if (IS_ERR(ctlr)) {
		software_node_unregister(&adxc_swnode);
		return PTR_ERR(ctlr);
	}
	emul->ctlr = ctlr;
	return 0;
}

void adxc_spi_unregister(struct adxc_emul *emul)
{
	/* not devm-allocated: this also drops the last reference */
	spi_unregister_controller(emul->ctlr);
	emul->ctlr = NULL;
	emul->tree_spi = NULL;
	if (!emul->from_tree)
		software_node_unregister(&adxc_swnode);
}

/* Powers the part up and puts it on the bus; ctl_lock held */
int adxc_spi_attach(struct adxc_emul *emul)
{
	struct spi_board_info bi = {
		.max_speed_hz = ADXC_SPI_DEFAULT_HZ,
		.chip_select = 0,
		.mode = SPI_MODE_3,
		.swnode = &adxc_swnode,
	};
	struct spi_device *spi;
	unsigned long flags;
	unsigned int part;

	if (emul->spi)
		return 0;

	raw_spin_lock_irqsave(&emul->lock, flags);
	part = emul->env.next_part;
	adxc_model_power_up(emul, part, ktime_get());
	raw_spin_unlock_irqrestore(&emul->lock, flags);

	strscpy(bi.modalias, part == 1500 ? "adxc1500" : "adxc1501",
		sizeof(bi.modalias));
	bi.irq = adxc_irq_virq(emul, ADXC_HWIRQ_DRDY);

	/* The chip runs before the driver's probe talks to it */
	adxc_drdy_start(emul);
	if (emul->from_tree) {
		/* the tree's device is there: its driver binds again */
		emul->spi = emul->tree_spi;
		if (device_attach(&emul->spi->dev) < 0)
			dev_warn(&emul->pdev->dev, "no driver bound to the part\n");
		return 0;
	}
	spi = spi_new_device(emul->ctlr, &bi);
	if (!spi) {
		adxc_drdy_stop(emul);
		return -ENODEV;
	}
	emul->spi = spi;
	return 0;
}

/* Takes the part off the bus (unbinding its driver) and stops it */
void adxc_spi_detach(struct adxc_emul *emul)
{
	if (!emul->spi)
		return;
	if (emul->from_tree)
		device_release_driver(&emul->spi->dev);
	else
		spi_unregister_device(emul->spi);
	emul->spi = NULL;
	adxc_drdy_stop(emul);
}

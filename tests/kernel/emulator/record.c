// SPDX-License-Identifier: GPL-2.0
/*
 * ADXC1500/ADXC1501 emulator: the record of what the chip did.
 *
 * Two rings, written under emul->lock where the event happens: one entry per
 * latched sample (when DATA_CNTR advanced and whether DRDY was raised) and one
 * per burst read (when, which DATA_CNTR, the STATUS word and the faults put
 * into it). The guest tests judge the driver against this record instead of
 * against nominal wall-clock periods: under software emulation a starved vCPU
 * makes the chip itself late, which says nothing about the driver.
 *
 * debugfs: "record" (1 starts both logs afresh, 0 stops them; off at load, so
 * the rings hold the window a test asked for), latch_log and burst_log, one
 * "seq cntr t_ns status flags" line per entry, oldest first.
 */
#include <linux/debugfs.h>
#include <linux/fs.h>
#include <linux/seq_file.h>
#include <linux/slab.h>
#include <linux/vmalloc.h>

#include "emul.h"

int adxc_record_init(struct adxc_emul *emul)
{
	emul->latch_log.emul = emul;
	emul->burst_log.emul = emul;
	emul->latch_log.ring = kvcalloc(ADXC_LOG_LEN, sizeof(struct adxc_log_entry),
					GFP_KERNEL);
	emul->burst_log.ring = kvcalloc(ADXC_LOG_LEN, sizeof(struct adxc_log_entry),
					GFP_KERNEL);
	if (!emul->latch_log.ring || !emul->burst_log.ring) {
		adxc_record_exit(emul);
		return -ENOMEM;
	}
	return 0;
}

void adxc_record_exit(struct adxc_emul *emul)
{
	kvfree(emul->latch_log.ring);
	emul->latch_log.ring = NULL;
	kvfree(emul->burst_log.ring);
	emul->burst_log.ring = NULL;
}

void adxc_record_locked(struct adxc_log *log, ktime_t now, u16 cntr, u16 status,
			u16 flags)
{
	struct adxc_log_entry *e;

	if (!log->on)
		return;
	e = &log->ring[log->head % ADXC_LOG_LEN];
	e->t_ns = ktime_to_ns(now);
	e->cntr = cntr;
	e->status = status;
	e->flags = flags;
	log->head++;
}

/* A log file's private data: the emulator and which of its two logs */
struct adxc_log_file {
	struct adxc_emul *emul;
	struct adxc_log *log;
	struct adxc_log_entry *snap;
	u64 first;
	u64 count;
};

static int adxc_log_show(struct seq_file *s, void *unused)
{
	struct adxc_log_file *lf = s->private;
	const struct adxc_log_entry *e;
	u64 i;

	for (i = 0; i < lf->count; i++) {
		e = &lf->snap[i];
		seq_printf(s, "%llu %u %lld %u %u\n", lf->first + i, e->cntr,
			   e->t_ns, e->status, e->flags);
	}
	return 0;
}

static int adxc_log_open(struct inode *inode, struct file *file)
{
	struct adxc_log_file *lf;
	struct adxc_emul *emul;
	struct adxc_log *log;
	unsigned long flags;
	u64 i, head;
	int ret;

	lf = kzalloc(sizeof(*lf), GFP_KERNEL);
	if (!lf)
		return -ENOMEM;
	log = inode->i_private;
	emul = log->emul;
	lf->emul = emul;
	lf->log = log;
	/* The snapshot is taken at open: a reader sees one consistent record */
	lf->snap = kvcalloc(ADXC_LOG_LEN, sizeof(*lf->snap), GFP_KERNEL);
	if (!lf->snap) {
		kfree(lf);
		return -ENOMEM;
	}
	raw_spin_lock_irqsave(&emul->lock, flags);
	head = log->head;
	lf->count = min_t(u64, head, ADXC_LOG_LEN);
	lf->first = head - lf->count;
	for (i = 0; i < lf->count; i++)
		lf->snap[i] = log->ring[(lf->first + i) % ADXC_LOG_LEN];
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	ret = single_open_size(file, adxc_log_show, lf,
			       (size_t)(lf->count + 1) * 48);
	if (ret) {
		kvfree(lf->snap);
		kfree(lf);
	}
	return ret;
}

static int adxc_log_release(struct inode *inode, struct file *file)
{
	struct adxc_log_file *lf = ((struct seq_file *)file->private_data)->private;

	kvfree(lf->snap);
	kfree(lf);
	return single_release(inode, file);
}

static const struct file_operations adxc_log_fops = {
	.owner = THIS_MODULE,
	.open = adxc_log_open,
	.read = seq_read,
	.llseek = seq_lseek,
	.release = adxc_log_release,
};

static int adxc_record_get(void *data, u64 *val)
{
	struct adxc_emul *emul = data;
	unsigned long flags;

	raw_spin_lock_irqsave(&emul->lock, flags);
	*val = emul->latch_log.on;
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	return 0;
}

static int adxc_record_set(void *data, u64 val)
{
	struct adxc_emul *emul = data;
	unsigned long flags;

	if (val > 1)
		return -EINVAL;
	raw_spin_lock_irqsave(&emul->lock, flags);
	if (val) {
		emul->latch_log.head = 0;
		emul->burst_log.head = 0;
	}
	emul->latch_log.on = val;
	emul->burst_log.on = val;
	raw_spin_unlock_irqrestore(&emul->lock, flags);
	return 0;
}
DEFINE_DEBUGFS_ATTRIBUTE(adxc_record_fops, adxc_record_get, adxc_record_set,
			 "%llu\n");

void adxc_record_debugfs(struct adxc_emul *emul)
{
	debugfs_create_file_unsafe("record", 0644, emul->debugfs, emul,
				   &adxc_record_fops);
	debugfs_create_file("latch_log", 0444, emul->debugfs, &emul->latch_log,
			    &adxc_log_fops);
	debugfs_create_file("burst_log", 0444, emul->debugfs, &emul->burst_log,
			    &adxc_log_fops);
}

// SPDX-License-Identifier: GPL-2.0
/*
 * Link-level test of the ADXC1500/ADXC1501 emulator from userspace, through
 * spidev: raw frames, CRC-4, pipelining, TC, bad CRC, access rules, burst
 * CRC16, waveforms, faults, timing, and the GPIO chip through the GPIO v2
 * character device.
 *
 * Run as root in a guest with adxc150x_emul loaded and debugfs mounted:
 *   adxc150x_spidev_test [DEBUGFS_DIR]
 * It attaches each part in turn, binds spidev to it through driver_override
 * (unbinding whatever driver had it) and ends with "N passed, N failed".
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <glob.h>
#include <math.h>
#include <poll.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include <linux/gpio.h>
#include <linux/spi/spidev.h>

#define REG_NOP		0x00
#define REG_BURST	0x0A
#define REG_STATUS	0x0E
#define REG_TEMP	0x10
#define REG_GYRO_Z	0x12
#define REG_ACCEL_X	0x18
#define REG_ACCEL_Z	0x1C
#define REG_DATA_CNTR	0x20
#define REG_ACCEL_X_BIAS 0x48
#define REG_ACCEL_Z_BIAS 0x4C
#define REG_COMMAND	0x50
#define REG_CONFIG	0x52
#define REG_DEC_RATE	0x54
#define REG_FILT_CTRL	0x56
#define REG_FW_REV	0x7A
#define REG_PROD_ID	0x7E

#define SV_INIT	0
#define SV_OK	1
#define SV_NOK	2
#define SV_ERR	3

#define EMUL_SPI_DEVS "/sys/devices/platform/adxc150x-emul/spi_master/spi*/spi*"

static const char *dbg = "/sys/kernel/debug/adxc150x_emul";
static int passed, failed;
static int spi_fd = -1;
static char spi_dev[48];

#define CHECK(cond, ...) check((cond), __LINE__, __VA_ARGS__)

static bool check(bool ok, int line, const char *fmt, ...)
{
	va_list ap;

	if (ok) {
		passed++;
		return true;
	}
	failed++;
	fprintf(stderr, "FAIL line %d: ", line);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	return false;
}

static void msleep(unsigned int ms)
{
	struct timespec ts = { .tv_sec = ms / 1000,
			       .tv_nsec = (long)(ms % 1000) * 1000000L };

	while (nanosleep(&ts, &ts) && errno == EINTR)
		;
}

static int write_file(const char *path, const char *s)
{
	int fd = open(path, O_WRONLY);
	ssize_t n;

	if (fd < 0)
		return -errno;
	n = write(fd, s, strlen(s));
	close(fd);
	return n < 0 ? -errno : 0;
}

static int read_file(const char *path, char *buf, size_t len)
{
	int fd = open(path, O_RDONLY);
	ssize_t n;

	if (fd < 0)
		return -errno;
	n = read(fd, buf, len - 1);
	close(fd);
	if (n < 0)
		return -errno;
	buf[n] = '\0';
	return 0;
}

static int ctl_set(const char *name, const char *fmt, ...)
{
	char path[256], val[64];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(val, sizeof(val), fmt, ap);
	va_end(ap);
	snprintf(path, sizeof(path), "%s/%s", dbg, name);
	return write_file(path, val);
}

static long ctl_get(const char *name)
{
	char path[256], buf[64];

	snprintf(path, sizeof(path), "%s/%s", dbg, name);
	if (read_file(path, buf, sizeof(buf)))
		return -1;
	return strtol(buf, NULL, 0);
}

static long stat_get(const char *key)
{
	char path[256], buf[1024], *p;
	size_t klen = strlen(key);

	snprintf(path, sizeof(path), "%s/stats", dbg);
	if (read_file(path, buf, sizeof(buf)))
		return -1;
	for (p = buf; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : NULL)
		if (!strncmp(p, key, klen) && p[klen] == ' ')
			return strtol(p + klen + 1, NULL, 10);
	return -1;
}

/* The link layer of docs/chip.md */
static uint8_t crc4(uint32_t v)
{
	uint8_t c = 0xA;
	int s;

	for (s = 28; s >= 4; s -= 4)
		c ^= (uint8_t)((v >> s) & 0xF);
	return c;
}

static uint32_t mkframe(uint8_t addr, bool wr, uint16_t data)
{
	uint32_t v = (uint32_t)data << 16 | (uint32_t)addr << 8 |
		     (wr ? 0x80u : 0);

	return v | crc4(v);
}

static uint16_t crc16(const uint8_t *b, size_t n)
{
	uint16_t c = 0xFFFF;
	size_t i;
	int k;

	for (i = 0; i < n; i++) {
		c ^= (uint16_t)(b[i] << 8);
		for (k = 0; k < 8; k++)
			c = (uint16_t)(c & 0x8000 ? (c << 1) ^ 0x1021 : c << 1);
	}
	return c;
}

struct answer {
	uint16_t data;
	uint8_t addr, sv, tc;
	bool crc_ok;
};

static struct answer decode(uint32_t v)
{
	struct answer a = {
		.data = (uint16_t)(v >> 16),
		.addr = (uint8_t)(v >> 8),
		.sv = (uint8_t)((v >> 6) & 3),
		.tc = (uint8_t)((v >> 4) & 3),
		.crc_ok = crc4(v) == (v & 0xF),
	};
	return a;
}

/* One message of @n frames, each its own chip-select period */
static int frames(const uint32_t *mosi, struct answer *ans, unsigned int n)
{
	struct spi_ioc_transfer xf[16];
	uint8_t tx[16][4], rx[16][4];
	unsigned int i;
	int ret;

	memset(xf, 0, sizeof(xf));
	for (i = 0; i < n; i++) {
		tx[i][0] = (uint8_t)(mosi[i] >> 24);
		tx[i][1] = (uint8_t)(mosi[i] >> 16);
		tx[i][2] = (uint8_t)(mosi[i] >> 8);
		tx[i][3] = (uint8_t)mosi[i];
		xf[i].tx_buf = (uintptr_t)tx[i];
		xf[i].rx_buf = (uintptr_t)rx[i];
		xf[i].len = 4;
		xf[i].cs_change = i + 1 < n;
	}
	ret = ioctl(spi_fd, SPI_IOC_MESSAGE(n), xf);
	if (ret < 0)
		return -errno;
	for (i = 0; i < n; i++)
		ans[i] = decode((uint32_t)rx[i][0] << 24 | (uint32_t)rx[i][1] << 16 |
				(uint32_t)rx[i][2] << 8 | rx[i][3]);
	return 0;
}

/* read(R) then NOP: the second answer is R's */
static struct answer rd(uint8_t addr)
{
	uint32_t m[2] = { mkframe(addr, false, 0), mkframe(REG_NOP, false, 0) };
	struct answer a[2] = { 0 };

	if (frames(m, a, 2))
		a[1].sv = 0xFF;
	return a[1];
}

static struct answer wr(uint8_t addr, uint16_t v)
{
	uint32_t m[2] = { mkframe(addr, true, v), mkframe(REG_NOP, false, 0) };
	struct answer a[2] = { 0 };

	if (frames(m, a, 2))
		a[1].sv = 0xFF;
	return a[1];
}

/* read(BURST_CMD) then 16 bytes; returns the 8 words, CRC checked by caller */
static int burst(uint16_t *w)
{
	uint8_t tx0[4], rx0[4], tx1[16] = { 0 }, rx1[16];
	struct spi_ioc_transfer xf[2];
	uint32_t f = mkframe(REG_BURST, false, 0);
	int i;

	tx0[0] = (uint8_t)(f >> 24);
	tx0[1] = (uint8_t)(f >> 16);
	tx0[2] = (uint8_t)(f >> 8);
	tx0[3] = (uint8_t)f;
	memset(xf, 0, sizeof(xf));
	xf[0].tx_buf = (uintptr_t)tx0;
	xf[0].rx_buf = (uintptr_t)rx0;
	xf[0].len = 4;
	xf[0].cs_change = 1;
	xf[1].tx_buf = (uintptr_t)tx1;
	xf[1].rx_buf = (uintptr_t)rx1;
	xf[1].len = 16;
	if (ioctl(spi_fd, SPI_IOC_MESSAGE(2), xf) < 0)
		return -errno;
	for (i = 0; i < 8; i++)
		w[i] = (uint16_t)(rx1[2 * i] << 8 | rx1[2 * i + 1]);
	return crc16(rx1, 14) == w[7] ? 0 : 1;
}

static void reset_part(void)
{
	wr(REG_COMMAND, 0x8000);
	msleep(70);
	rd(REG_STATUS);		/* BOOT, cleared */
}

/* Finds the emulator's SPI device and binds spidev to it */
static int bind_spidev(void)
{
	char path[256], name[32], buf[300];
	glob_t g;
	int i;

	char *bus;

	/* spiB.0 on 6.1, spi-<swnode name> on 6.12: found by its modalias */
	if (glob(EMUL_SPI_DEVS "/modalias", 0, NULL, &g))
		return -ENODEV;
	snprintf(path, sizeof(path), "%.200s", g.gl_pathv[0]);
	globfree(&g);
	*strrchr(path, '/') = '\0';
	snprintf(name, sizeof(name), "%.30s", strrchr(path, '/') + 1);
	/* spidev names its node after the controller's bus number */
	bus = strstr(path, "/spi_master/spi");
	if (!bus)
		return -ENODEV;
	snprintf(spi_dev, sizeof(spi_dev), "/dev/spidev%d.0",
		 atoi(bus + strlen("/spi_master/spi")));

	snprintf(buf, sizeof(buf), "%s/driver/unbind", path);
	write_file(buf, name);		/* whatever driver had it */
	snprintf(buf, sizeof(buf), "%s/driver_override", path);
	if (write_file(buf, "spidev"))
		return -EIO;
	if (write_file("/sys/bus/spi/drivers/spidev/bind", name))
		return -EIO;
	for (i = 0; i < 100 && access(spi_dev, F_OK); i++)
		msleep(10);
	spi_fd = open(spi_dev, O_RDWR);
	return spi_fd < 0 ? -errno : 0;
}

static void unbind_spidev(void)
{
	char path[256];
	glob_t g;

	if (spi_fd >= 0)
		close(spi_fd);
	spi_fd = -1;
	if (glob(EMUL_SPI_DEVS "/driver_override", 0, NULL, &g))
		return;
	snprintf(path, sizeof(path), "%.250s", g.gl_pathv[0]);
	globfree(&g);
	write_file(path, "\n");
}

static void test_link(unsigned int part)
{
	uint16_t prod = part == 1500 ? 0x05DC : 0x05DD;
	uint32_t m[5] = {
		mkframe(REG_PROD_ID, false, 0), mkframe(REG_FW_REV, false, 0),
		mkframe(REG_DEC_RATE, false, 0), mkframe(REG_NOP, false, 0),
		mkframe(REG_NOP, false, 0),
	};
	struct answer a[5], b;
	int i;

	CHECK(!frames(m, a, 5), "message failed");
	for (i = 0; i < 5; i++)
		CHECK(a[i].crc_ok, "answer %d CRC-4", i);
	CHECK(a[1].addr == REG_PROD_ID && a[1].data == prod && a[1].sv == SV_OK,
	      "PROD_ID: addr 0x%02x data 0x%04x sv %u", a[1].addr, a[1].data, a[1].sv);
	CHECK(a[2].addr == REG_FW_REV && a[2].data == 0x0102, "FW_REV 0x%04x", a[2].data);
	CHECK(a[3].addr == REG_DEC_RATE && a[3].data == 3, "DEC_RATE %u", a[3].data);
	CHECK(a[4].addr == REG_NOP && a[4].data == 0, "NOP answer");
	for (i = 2; i < 5; i++)
		CHECK(a[i].tc == ((a[i - 1].tc + 1) & 3), "TC %u after %u",
		      a[i].tc, a[i - 1].tc);

	/* pipelined across messages */
	m[0] = mkframe(REG_PROD_ID, false, 0);
	CHECK(!frames(m, a, 1), "message failed");
	CHECK(!frames(&m[3], &b, 1), "message failed");
	CHECK(b.addr == REG_PROD_ID && b.data == prod, "answer crosses messages");

	/* bad CRC: ignored, SV=3, data 0, TC kept, STATUS bit0 */
	long bad = stat_get("bad_crc_rx");

	m[0] = mkframe(REG_PROD_ID, false, 0) ^ 0x1;
	m[1] = mkframe(REG_NOP, false, 0);
	m[2] = mkframe(REG_NOP, false, 0);
	CHECK(!frames(m, a, 3), "message failed");
	CHECK(a[1].sv == SV_ERR && a[1].data == 0 && a[1].crc_ok,
	      "bad CRC answer sv %u data 0x%04x", a[1].sv, a[1].data);
	CHECK(a[1].tc == a[0].tc, "TC advanced on a bad frame");
	CHECK(a[2].tc == ((a[1].tc + 1) & 3) && a[2].sv == SV_OK, "TC after bad frame");
	CHECK(stat_get("bad_crc_rx") == bad + 1, "bad_crc_rx counted");
	b = rd(REG_STATUS);
	CHECK(b.data & 0x1, "STATUS bit0 after bad CRC: 0x%04x", b.data);
	b = rd(REG_STATUS);
	CHECK(b.data == 0, "STATUS clear on read: 0x%04x", b.data);

	/* access rules */
	b = rd(0x02);
	CHECK(b.sv == SV_ERR && b.data == 0 && b.addr == 0x02, "invalid address");
	CHECK(rd(REG_STATUS).data & 0x1, "STATUS bit0 after invalid address");
	b = wr(REG_PROD_ID, 0x1234);
	CHECK(b.sv == SV_ERR && b.data == 0, "write to read-only");
	b = rd(REG_COMMAND);
	CHECK(b.sv == SV_ERR, "read of write-only COMMAND");
	b = rd(REG_ACCEL_Z);
	CHECK(part == 1500 ? b.sv == SV_ERR : b.sv == SV_OK, "ACCEL_Z_OUT on %u", part);
	b = wr(REG_ACCEL_Z_BIAS, 5);
	CHECK(part == 1500 ? b.sv == SV_ERR : b.sv == SV_OK && b.data == 5,
	      "ACCEL_Z_BIAS on %u", part);
	wr(REG_ACCEL_Z_BIAS, 0);
	rd(REG_STATUS);

	/* writes echo what the register now holds */
	b = wr(REG_DEC_RATE, 5000);
	CHECK(b.sv == SV_OK && b.data == 3999, "DEC_RATE clamps: %u", b.data);
	b = wr(REG_FILT_CTRL, 2);
	CHECK(b.data == 2, "FILT_CTRL stored");
	b = wr(REG_COMMAND, 0x0002);
	CHECK(b.sv == SV_OK && b.data == 0, "COMMAND echo 0");
	b = wr(REG_CONFIG, 0xFFFF);
	CHECK(b.data == 0x0101, "CONFIG keeps bits 0 and 8: 0x%04x", b.data);
	reset_part();
}

static void test_reset(void)
{
	uint32_t m[3] = { mkframe(REG_COMMAND, true, 0x8000),
			  mkframe(REG_PROD_ID, false, 0), mkframe(REG_NOP, false, 0) };
	struct answer a[3], b;
	long resets = stat_get("resets");

	wr(REG_DEC_RATE, 7);
	CHECK(!frames(m, a, 3), "message failed");
	CHECK(a[1].sv == SV_INIT && a[1].data == 0, "reset answer sv %u", a[1].sv);
	CHECK(a[2].sv == SV_INIT && a[2].data == 0 && a[2].crc_ok,
	      "booting answer sv %u data 0x%04x", a[2].sv, a[2].data);
	CHECK(stat_get("resets") == resets + 1, "resets counted");
	msleep(70);
	b = rd(REG_STATUS);
	CHECK(b.sv == SV_OK && (b.data & 0x8000), "STATUS.BOOT after reset: 0x%04x", b.data);
	CHECK(rd(REG_STATUS).data == 0, "BOOT cleared on read");
	CHECK(rd(REG_DEC_RATE).data == 3, "DEC_RATE back to default");
}

static void test_burst(unsigned int part)
{
	uint16_t w[8];
	struct answer b;
	long bursts = stat_get("bursts"), framing;
	uint8_t tx[16] = { 0 }, rx[16];
	struct spi_ioc_transfer xf;

	ctl_set("accel_x", "-1234");
	ctl_set("accel_y", "2222");
	ctl_set("accel_z", "16000");
	ctl_set("gyro_z", "-80");
	ctl_set("temp", "500");
	msleep(10);
	CHECK(burst(w) == 0, "burst CRC16");
	CHECK(stat_get("bursts") == bursts + 1, "bursts counted");
	CHECK(w[1] == 500 && (int16_t)w[2] == -80 && (int16_t)w[3] == -1234 &&
	      w[4] == 2222, "burst words %d %d %d %d", (int16_t)w[1],
	      (int16_t)w[2], (int16_t)w[3], (int16_t)w[4]);
	CHECK(w[5] == (part == 1500 ? 0 : 16000), "burst ACCEL_Z %u", w[5]);
	b = rd(REG_DATA_CNTR);
	CHECK((uint16_t)(b.data - w[6]) < 100, "DATA_CNTR %u then %u", w[6], b.data);

	/* the BIAS trims are added */
	wr(REG_ACCEL_X_BIAS, 100);
	CHECK((int16_t)rd(REG_ACCEL_X).data == -1134, "ACCEL_X + bias");
	burst(w);
	CHECK((int16_t)w[3] == -1134, "burst ACCEL_X + bias");
	wr(REG_ACCEL_X_BIAS, 0);

	/* a burst does not clear STATUS */
	rd(0x02);
	burst(w);
	CHECK(w[0] & 1, "burst STATUS bit0");
	burst(w);
	CHECK(w[0] & 1, "STATUS not cleared by a burst");
	rd(REG_STATUS);
	burst(w);
	CHECK(w[0] == 0, "STATUS after read: 0x%04x", w[0]);

	/* after the burst the next answer is a NOP's */
	b = rd(REG_PROD_ID);
	CHECK(b.crc_ok, "frame after burst");

	/* a 16-byte period without BURST_CMD, and a 3-byte one, are framing errors */
	framing = stat_get("framing_errors");
	memset(&xf, 0, sizeof(xf));
	memset(rx, 0xEE, sizeof(rx));
	xf.tx_buf = (uintptr_t)tx;
	xf.rx_buf = (uintptr_t)rx;
	xf.len = 16;
	CHECK(ioctl(spi_fd, SPI_IOC_MESSAGE(1), &xf) >= 0, "16-byte message");
	CHECK(rx[0] == 0 && rx[15] == 0, "framing error MISO is zero");
	xf.len = 3;
	CHECK(ioctl(spi_fd, SPI_IOC_MESSAGE(1), &xf) >= 0, "3-byte message");
	CHECK(stat_get("framing_errors") == framing + 2, "framing errors counted");
	ctl_set("accel_x", "0");
	ctl_set("accel_y", "0");
	ctl_set("accel_z", "16384");
	ctl_set("gyro_z", "0");
	ctl_set("temp", "0");
}

static void test_word_sizes(void)
{
	struct spi_ioc_transfer xf[2];
	uint32_t tx[2] = { mkframe(REG_FW_REV, false, 0), mkframe(REG_NOP, false, 0) };
	uint32_t rx[2];
	uint8_t mode = SPI_MODE_0;
	long framing = stat_get("framing_errors");
	struct answer a;

	/* 32-bit words: CPU-order words on the wire MSB first */
	memset(xf, 0, sizeof(xf));
	xf[0].tx_buf = (uintptr_t)&tx[0];
	xf[0].rx_buf = (uintptr_t)&rx[0];
	xf[0].len = 4;
	xf[0].bits_per_word = 32;
	xf[0].cs_change = 1;
	xf[1].tx_buf = (uintptr_t)&tx[1];
	xf[1].rx_buf = (uintptr_t)&rx[1];
	xf[1].len = 4;
	xf[1].bits_per_word = 32;
	CHECK(ioctl(spi_fd, SPI_IOC_MESSAGE(2), xf) >= 0, "32-bit message");
	a = decode(rx[1]);
	CHECK(a.crc_ok && a.addr == REG_FW_REV && a.data == 0x0102,
	      "32-bit word frame: 0x%08x", rx[1]);

	/* the wrong SPI mode is no frame at all */
	CHECK(!ioctl(spi_fd, SPI_IOC_WR_MODE, &mode), "set mode 0");
	rd(REG_FW_REV);
	CHECK(stat_get("framing_errors") == framing + 2, "mode 0 is a framing error");
	mode = SPI_MODE_3;
	CHECK(!ioctl(spi_fd, SPI_IOC_WR_MODE, &mode), "set mode 3");
	rd(REG_NOP);
}

static void test_sweep(unsigned int part)
{
	const double amp = 20000, period = 2000;
	uint16_t w[8];
	int i, bad = 0;

	ctl_set("sweep_amplitude_mdeg", "%d", (int)amp);
	ctl_set("sweep_period", "%d", (int)period);
	ctl_set("waveform", "sweep");
	msleep(5);
	for (i = 0; i < 20; i++) {
		double th;
		long ex, ez;

		if (burst(w)) {
			bad++;
			continue;
		}
		th = amp / 1000.0 * sin(2 * M_PI * (w[6] % 2000) / period) * M_PI / 180;
		ex = lround(16384 * sin(th));
		ez = part == 1500 ? 0 : lround(16384 * cos(th));
		if ((int16_t)w[2] != (int16_t)w[6] || labs((int16_t)w[3] - ex) > 1 ||
		    w[4] != 0 || labs((int16_t)w[5] - ez) > 1) {
			fprintf(stderr, "sweep n=%u: gyro %d ax %d (%ld) az %d (%ld)\n",
				w[6], (int16_t)w[2], (int16_t)w[3], ex, (int16_t)w[5], ez);
			bad++;
		}
		msleep(3);
	}
	CHECK(bad == 0, "sweep samples wrong: %d of 20", bad);
	ctl_set("waveform", "static");
}

static void test_faults(void)
{
	uint32_t m[3] = { mkframe(REG_PROD_ID, false, 0), mkframe(REG_NOP, false, 0),
			  mkframe(REG_NOP, false, 0) };
	struct answer a[3], b;
	uint16_t w[8];

	ctl_set("fault_crc", "1");
	CHECK(!frames(m, a, 3), "message failed");
	CHECK(a[0].crc_ok && !a[1].crc_ok && a[2].crc_ok,
	      "fault_crc corrupts the next used answer: %d %d %d",
	      a[0].crc_ok, a[1].crc_ok, a[2].crc_ok);
	CHECK(ctl_get("fault_crc") == 0, "fault_crc counts down");
	ctl_set("fault_crc", "1");
	CHECK(burst(w) == 1, "fault_crc corrupts a burst CRC16");
	CHECK(burst(w) == 0, "next burst fine");

	ctl_set("fault_spi_error", "1");
	CHECK(frames(m, a, 1) == -EIO, "fault_spi_error fails the message");
	CHECK(frames(m, a, 1) == 0, "next message fine");

	ctl_set("fault_sv_nok", "1");
	b = rd(REG_STATUS);
	CHECK(b.sv == SV_NOK && (b.data & 0x40), "SV=NOK, STATUS bit6: sv %u 0x%04x",
	      b.sv, b.data);
	CHECK(rd(REG_STATUS).data & 0x40, "sensor failure persists");
	ctl_set("fault_sv_nok", "0");
	rd(REG_STATUS);
	CHECK(rd(REG_STATUS).sv == SV_OK, "SV OK again");

	ctl_set("prod_id", "0x1234");
	CHECK(rd(REG_PROD_ID).data == 0x1234, "prod_id override");
	ctl_set("prod_id", "0");

	ctl_set("fault_selftest", "1");
	wr(REG_COMMAND, 0x0002);
	msleep(30);
	CHECK(rd(REG_STATUS).data & 0x20, "failed self-test: STATUS bit5");
	ctl_set("fault_selftest", "0");
	wr(REG_COMMAND, 0x0002);
	msleep(30);
	CHECK(!(rd(REG_STATUS).data & 0x20), "passing self-test");
}

static void test_timing(void)
{
	long drdy, dropped;
	uint16_t c0, c1;
	struct answer b;

	/* 100 Hz: data advances at the ODR (a late guest loses, never gains) */
	wr(REG_DEC_RATE, 39);
	c0 = rd(REG_DATA_CNTR).data;
	msleep(1000);
	c1 = rd(REG_DATA_CNTR).data;
	CHECK((uint16_t)(c1 - c0) >= 50 && (uint16_t)(c1 - c0) <= 102,
	      "100 Hz ODR: %u samples in 1 s", (uint16_t)(c1 - c0));

	/* DRDY pulses only when enabled; dropped ones still latch (overrun) */
	drdy = stat_get("drdy");
	msleep(100);
	CHECK(stat_get("drdy") == drdy, "no DRDY while disabled");
	rd(REG_STATUS);
	wr(REG_CONFIG, 0x0101);
	msleep(200);
	CHECK(stat_get("drdy") - drdy >= 5, "DRDY pulses: %ld", stat_get("drdy") - drdy);
	dropped = stat_get("drdy_dropped");
	ctl_set("fault_drop_drdy", "3");
	msleep(100);
	CHECK(stat_get("drdy_dropped") == dropped + 3, "3 DRDY pulses dropped");
	b = rd(REG_STATUS);
	CHECK(b.data & 0x10, "overrun when samples are not read: 0x%04x", b.data);
	wr(REG_CONFIG, 0x0001);

	/* the low-pass filter: a step comes through gradually */
	wr(REG_DEC_RATE, 3);
	wr(REG_FILT_CTRL, 4);
	ctl_set("accel_x", "0");
	msleep(50);
	ctl_set("accel_x", "10000");
	msleep(3);
	b = rd(REG_ACCEL_X);
	CHECK((int16_t)b.data > 0 && (int16_t)b.data < 10000, "filtered step: %d",
	      (int16_t)b.data);
	msleep(500);
	CHECK(rd(REG_ACCEL_X).data == 10000, "filter settles");
	ctl_set("accel_x", "0");
	reset_part();
}

static int gpio_find(void)
{
	struct gpiochip_info info;
	char path[64];
	int i, fd;

	for (i = 0; i < 64; i++) {
		snprintf(path, sizeof(path), "/dev/gpiochip%d", i);
		fd = open(path, O_RDWR);
		if (fd < 0)
			continue;
		if (!ioctl(fd, GPIO_GET_CHIPINFO_IOCTL, &info) &&
		    !strcmp(info.label, "adxc150x-emul"))
			return fd;
		close(fd);
	}
	return -1;
}

static void test_gpio(void)
{
	struct gpio_v2_line_request req;
	struct gpio_v2_line_values vals;
	struct gpio_v2_line_event ev;
	struct pollfd pfd;
	int chip = gpio_find();

	if (!CHECK(chip >= 0, "gpiochip adxc150x-emul not found"))
		return;

	memset(&req, 0, sizeof(req));
	req.offsets[0] = 0;
	req.num_lines = 1;
	req.config.flags = GPIO_V2_LINE_FLAG_OUTPUT;
	snprintf(req.consumer, sizeof(req.consumer), "emul-test");
	if (CHECK(!ioctl(chip, GPIO_V2_GET_LINE_IOCTL, &req), "request alarm line")) {
		vals.bits = 1;
		vals.mask = 1;
		ioctl(req.fd, GPIO_V2_LINE_SET_VALUES_IOCTL, &vals);
		CHECK(ctl_get("alarm") == 1, "alarm high");
		vals.bits = 0;
		ioctl(req.fd, GPIO_V2_LINE_SET_VALUES_IOCTL, &vals);
		CHECK(ctl_get("alarm") == 0, "alarm low");
		close(req.fd);
	}

	ctl_set("button", "0");
	memset(&req, 0, sizeof(req));
	req.offsets[0] = 1;
	req.num_lines = 1;
	req.config.flags = GPIO_V2_LINE_FLAG_INPUT | GPIO_V2_LINE_FLAG_EDGE_RISING |
			   GPIO_V2_LINE_FLAG_EDGE_FALLING;
	snprintf(req.consumer, sizeof(req.consumer), "emul-test");
	if (CHECK(!ioctl(chip, GPIO_V2_GET_LINE_IOCTL, &req), "request button line")) {
		ctl_set("button", "1");
		pfd.fd = req.fd;
		pfd.events = POLLIN;
		CHECK(poll(&pfd, 1, 1000) == 1 &&
		      read(req.fd, &ev, sizeof(ev)) == (ssize_t)sizeof(ev) &&
		      ev.id == GPIO_V2_LINE_EVENT_RISING_EDGE, "button rising edge");
		vals.mask = 1;
		CHECK(!ioctl(req.fd, GPIO_V2_LINE_GET_VALUES_IOCTL, &vals) &&
		      vals.bits == 1, "button reads 1");
		ctl_set("button", "0");
		CHECK(poll(&pfd, 1, 1000) == 1 &&
		      read(req.fd, &ev, sizeof(ev)) == (ssize_t)sizeof(ev) &&
		      ev.id == GPIO_V2_LINE_EVENT_FALLING_EDGE, "button falling edge");
		close(req.fd);
	}
	close(chip);
}

static void run_part(unsigned int part)
{
	char buf[16];

	ctl_set("attach", "0");
	ctl_set("part", "%u", part);
	if (!CHECK(!ctl_set("attach", "1"), "attach %u", part))
		return;
	if (!CHECK(!bind_spidev(), "bind spidev to the %u (spidev built in?)", part))
		return;
	snprintf(buf, sizeof(buf), "%u", part);
	printf("# part %s on %s\n", buf, spi_dev);
	msleep(70);		/* power-up boot */
	rd(REG_STATUS);
	test_link(part);
	test_reset();
	test_burst(part);
	test_word_sizes();
	test_sweep(part);
	test_faults();
	test_timing();
	unbind_spidev();
}

int main(int argc, char **argv)
{
	if (argc > 1)
		dbg = argv[1];
	if (ctl_get("part") < 0) {
		fprintf(stderr, "no %s: load adxc150x_emul and mount debugfs\n", dbg);
		return 2;
	}
	run_part(1500);
	run_part(1501);
	test_gpio();
	/* leave the default part attached */
	ctl_set("attach", "0");
	ctl_set("part", "1501");
	ctl_set("attach", "1");

	printf("adxc150x_spidev_test: %s\n", failed ? "FAIL" : "PASS");
	printf("%d passed, %d failed\n", passed, failed);
	return failed ? 1 : 0;
}

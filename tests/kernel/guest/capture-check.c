// SPDX-License-Identifier: MIT
/*
 * capture-check: decode an iio_readdev capture of the ADXC150x driver and
 * summarise what the guest tests assert on.
 *
 * The capture is the kernel's scan layout (iio_readdev writes the buffer as is
 * when every channel is enabled): N big-endian s16 data channels, then the
 * little-endian s64 timestamp aligned to 8 bytes. The sweep waveform of the
 * emulator puts its DATA_CNTR n into gyro_z, so every sample says which chip
 * sample it is; the accelerations are then a known function of n.
 *
 * Output: key=value lines for the shell to compare.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct sample {
	int16_t v[16];
	int64_t ts;
};

struct opts {
	int nch;
	int cnt, ax, ay, az;
	double amp_mdeg;
	double period;
	double rate;
	int tol;
	int dump;
	const char *file;
};

static void usage(void)
{
	fprintf(stderr,
		"usage: capture-check -n NCH -c CNT_IDX [-x AX -y AY -z AZ] [-a AMP_MDEG -p PERIOD]\n"
		"                     [-r RATE_HZ] [-t TOL_LSB] [-d] FILE\n");
	exit(2);
}

static struct sample *read_capture(const struct opts *o, size_t *count)
{
	size_t ts_off = ((size_t)o->nch * 2 + 7) & ~(size_t)7;
	size_t rec = ts_off + 8, n = 0, cap = 1024;
	unsigned char buf[64];
	struct sample *s = malloc(cap * sizeof(*s));
	FILE *f = fopen(o->file, "rb");

	if (!f || !s) {
		fprintf(stderr, "capture-check: %s: %s\n", o->file, strerror(errno));
		exit(1);
	}
	while (fread(buf, 1, rec, f) == rec) {
		uint64_t ts = 0;

		if (n == cap) {
			cap *= 2;
			s = realloc(s, cap * sizeof(*s));
			if (!s) {
				perror("capture-check");
				exit(1);
			}
		}
		for (int i = 0; i < o->nch; i++)
			s[n].v[i] = (int16_t)(uint16_t)((buf[2 * i] << 8) | buf[2 * i + 1]);
		for (int b = 7; b >= 0; b--)
			ts = (ts << 8) | buf[ts_off + (size_t)b];
		s[n].ts = (int64_t)ts;
		n++;
	}
	fclose(f);
	*count = n;
	return s;
}

/* The emulator's sweep: theta(n) = amp * sin(2 pi n / period), about y. */
static void sweep(const struct opts *o, uint64_t n, int *ax, int *az)
{
	double th = o->amp_mdeg / 1000.0 * M_PI / 180.0 *
		    sin(2.0 * M_PI * (double)(n % (uint64_t)o->period) / o->period);

	*ax = (int)lround(16384.0 * sin(th));
	*az = (int)lround(16384.0 * cos(th));
}

static int wave_err(const struct opts *o, const struct sample *s, uint64_t n)
{
	int ax, az, e = 0, d;

	sweep(o, n, &ax, &az);
	if (o->ax >= 0) {
		d = abs(s->v[o->ax] - ax);
		e = d > e ? d : e;
	}
	if (o->ay >= 0) {
		d = abs(s->v[o->ay]);
		e = d > e ? d : e;
	}
	if (o->az >= 0) {
		d = abs(s->v[o->az] - az);
		e = d > e ? d : e;
	}
	return e;
}

int main(int argc, char **argv)
{
	struct opts o = { .nch = 0, .cnt = -1, .ax = -1, .ay = -1, .az = -1,
			  .tol = 4 };
	size_t n, i;
	struct sample *s;
	int c;

	while ((c = getopt(argc, argv, "n:c:x:y:z:a:p:r:t:d")) != -1) {
		switch (c) {
		case 'n': o.nch = atoi(optarg); break;
		case 'c': o.cnt = atoi(optarg); break;
		case 'x': o.ax = atoi(optarg); break;
		case 'y': o.ay = atoi(optarg); break;
		case 'z': o.az = atoi(optarg); break;
		case 'a': o.amp_mdeg = atof(optarg); break;
		case 'p': o.period = atof(optarg); break;
		case 'r': o.rate = atof(optarg); break;
		case 't': o.tol = atoi(optarg); break;
		case 'd': o.dump = 1; break;
		default: usage();
		}
	}
	if (optind + 1 != argc || o.nch < 1 || o.nch > 16 || o.cnt < 0 || o.cnt >= o.nch)
		usage();
	o.file = argv[optind];
	s = read_capture(&o, &n);
	printf("samples=%zu\n", n);
	if (n < 2)
		return 0;

	/* The counter is 16 bits: unwrap it into a running chip-sample index. */
	uint64_t *idx = calloc(n, sizeof(*idx));
	long repeats = 0, gaps = 0, lost = 0, max_jump = 0, ts_nonmono = 0;

	if (!idx)
		return 1;
	idx[0] = (uint16_t)s[0].v[o.cnt];
	for (i = 1; i < n; i++) {
		uint16_t d = (uint16_t)((uint16_t)s[i].v[o.cnt] - (uint16_t)s[i - 1].v[o.cnt]);

		/* A step back or none at all is a repeat; treat it as such, not as a wrap. */
		if (d == 0 || d > 0x8000) {
			repeats++;
			idx[i] = idx[i - 1];
			continue;
		}
		idx[i] = idx[i - 1] + d;
		if (d > 1) {
			gaps++;
			lost += d - 1;
		}
		if (d > max_jump)
			max_jump = d;
		if (s[i].ts <= s[i - 1].ts)
			ts_nonmono++;
	}
	printf("first_cnt=%u\nlast_cnt=%u\nspan=%" PRIu64 "\n", (uint16_t)s[0].v[o.cnt],
	       (uint16_t)s[n - 1].v[o.cnt], idx[n - 1] - idx[0] + 1);
	printf("ts_step_ns=%.0f\n", (double)(s[n - 1].ts - s[0].ts) / (double)(n - 1));
	printf("repeats=%ld\ngaps=%ld\nlost=%ld\nmax_jump=%ld\nts_nonmono=%ld\n", repeats, gaps,
	       lost, max_jump, ts_nonmono);

	if (o.period > 0) {
		/* The emulator's DATA_CNTR is the 16-bit register: its sine runs on n mod 2^16. */
		long bad = 0;
		int maxerr = 0;

		for (i = 0; i < n; i++) {
			int e = wave_err(&o, &s[i], (uint16_t)s[i].v[o.cnt]);

			if (e > o.tol)
				bad++;
			if (e > maxerr)
				maxerr = e;
		}
		printf("wave_bad=%ld\nwave_maxerr=%d\n", bad, maxerr);
	}

	if (o.rate > 0) {
		/*
		 * Evenly spaced: each timestamp step must match its counter step times
		 * the nominal period within half a period.
		 */
		double t = 1e9 / o.rate, maxdev = 0;
		long jitter_bad = 0;

		for (i = 1; i < n; i++) {
			double dev = fabs((double)(s[i].ts - s[i - 1].ts) -
					  (double)(idx[i] - idx[i - 1]) * t);

			if (dev > t / 2)
				jitter_bad++;
			if (dev > maxdev)
				maxdev = dev;
		}
		double span_n = (double)(idx[n - 1] - idx[0]);

		printf("period_ns=%.0f\n", span_n > 0 ? (double)(s[n - 1].ts - s[0].ts) / span_n : 0.0);
		printf("jitter_bad=%ld\nmax_dev_ns=%.0f\n", jitter_bad, maxdev);
	}

	if (o.dump)
		for (i = 0; i < n; i++) {
			printf("# %" PRId64, s[i].ts);
			for (int ch = 0; ch < o.nch; ch++)
				printf(" %d", s[i].v[ch]);
			printf("\n");
		}
	free(idx);
	free(s);
	return 0;
}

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
 * With the emulator's record (-L latch_log -B burst_log, see
 * tests/kernel/emulator/record.c) the capture is judged against what the chip
 * actually did, not against nominal periods: every clean burst the chip sent
 * must be in the capture once, nothing else may be, and each timestamp must
 * belong to its own sample. -m drdy: the driver's own trigger, so a sample's
 * timestamp lies in [DRDY of that sample, DRDY of the next one). -m trigger: a
 * foreign trigger, so it lies in (the previous burst, this burst].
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

/* One line of a record file: "seq cntr t_ns status flags" */
struct log_entry {
	uint64_t seq;
	int64_t t_ns;
	unsigned int cntr, status, flags;
};

/* flags of tests/kernel/emulator/emul.h */
#define LOG_DRDY	0x1
#define LOG_BAD_CRC	0x4
#define LOG_SV_NOK	0x8
/* STATUS bits that make the driver drop a sample (driver/adxc1500.c) */
#define STATUS_FAULT	0x01EEu

struct opts {
	int nch;
	const char *latch_log, *burst_log;
	int mode_trigger;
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
		"                     [-r RATE_HZ] [-t TOL_LSB] [-d]\n"
		"                     [-L LATCH_LOG -B BURST_LOG [-m drdy|trigger]] FILE\n");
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

static struct log_entry *read_log(const char *path, size_t *count)
{
	size_t n = 0, cap = 1024;
	struct log_entry *e = malloc(cap * sizeof(*e));
	FILE *f = fopen(path, "r");
	unsigned long long seq;
	long long t;
	unsigned int c, st, fl;

	if (!f || !e) {
		fprintf(stderr, "capture-check: %s: %s\n", path, strerror(errno));
		exit(1);
	}
	while (fscanf(f, "%llu %u %lld %u %u", &seq, &c, &t, &st, &fl) == 5) {
		if (n == cap) {
			cap *= 2;
			e = realloc(e, cap * sizeof(*e));
			if (!e) {
				perror("capture-check");
				exit(1);
			}
		}
		e[n].seq = seq;
		e[n].cntr = c;
		e[n].t_ns = t;
		e[n].status = st;
		e[n].flags = fl;
		n++;
	}
	fclose(f);
	*count = n;
	return e;
}

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;

	return x < y ? -1 : x > y;
}

/*
 * The capture against the record: bursts matched to samples in order, then
 * each timestamp against the DRDY (or burst) times around it.
 */
static void judge_record(const struct opts *o, const struct sample *s, size_t n)
{
	size_t nl, nb, i, j = 0, k;
	struct log_entry *lat = read_log(o->latch_log, &nl);
	struct log_entry *bur = read_log(o->burst_log, &nb);
	long missing = 0, faulty = 0, unmatched = 0, ts_bad = 0, no_latch = 0;
	long first_b = -1, last_b = -1, stale = 0;
	size_t lc = 0;
	/* The first stamp outside its window, for the log of a failed check */
	char ts_bad_first[192] = "none";
	int64_t *lat_ns = calloc(n ? n : 1, sizeof(*lat_ns));
	size_t nlat = 0;
	/* DATA_CNTR -> latest latch index (the record is shorter than 2^16) */
	long *latch_of = malloc(65536 * sizeof(*latch_of));

	if (!lat_ns || !latch_of)
		exit(1);
	for (i = 0; i < 65536; i++)
		latch_of[i] = -1;
	for (i = 0; i < nl; i++)
		latch_of[lat[i].cntr & 0xFFFF] = (long)i;

	for (i = 0; i < n; i++) {
		unsigned int c = (uint16_t)s[i].v[o->cnt];
		size_t m = j;

		while (m < nb && bur[m].cntr != c)
			m++;
		if (m == nb) {
			unmatched++;	/* a sample the chip never sent */
			continue;
		}
		/* bursts in between were sent and are not in the capture */
		for (k = j; k < m; k++) {
			if ((bur[k].flags & (LOG_BAD_CRC | LOG_SV_NOK)) ||
			    (bur[k].status & STATUS_FAULT))
				faulty++;
			else
				missing++;	/* before the first sample too */
		}
		/* The burst must carry the newest sample the chip had latched */
		while (lc + 1 < nl && lat[lc + 1].t_ns <= bur[m].t_ns)
			lc++;
		if (lc >= nl || lat[lc].t_ns > bur[m].t_ns || lat[lc].cntr != c)
			stale++;
		if (first_b < 0)
			first_b = (long)m;
		last_b = (long)m;
		j = m + 1;

		if (o->mode_trigger) {
			if (s[i].ts > bur[m].t_ns || (m > 0 && s[i].ts <= bur[m - 1].t_ns))
				ts_bad++;
			if (nlat < n)
				lat_ns[nlat++] = bur[m].t_ns - s[i].ts;
			continue;
		}
		long l = latch_of[c];

		if (l < 0 || lat[l].t_ns > bur[m].t_ns) {
			no_latch++;
			continue;
		}
		if (s[i].ts < lat[l].t_ns ||
		    ((size_t)l + 1 < nl && s[i].ts >= lat[l + 1].t_ns)) {
			if (!ts_bad++)
				snprintf(ts_bad_first, sizeof(ts_bad_first),
					 "sample %zu (DATA_CNTR %u): stamp at DRDY%+" PRId64
					 " ns, next DRDY at %+" PRId64 " ns, its burst at %+" PRId64
					 " ns, previous DRDY at %+" PRId64 " ns",
					 i, c, s[i].ts - lat[l].t_ns,
					 (size_t)l + 1 < nl ? lat[l + 1].t_ns - lat[l].t_ns : 0,
					 bur[m].t_ns - lat[l].t_ns,
					 l > 0 ? lat[l - 1].t_ns - lat[l].t_ns : 0);
		}
		if (nlat < n)
			lat_ns[nlat++] = s[i].ts - lat[l].t_ns;
	}

	/* Samples the chip latched in the window that no burst read (overruns) */
	long latched = 0, overrun = 0;

	if (first_b >= 0) {
		long lf = latch_of[bur[first_b].cntr], ll = latch_of[bur[last_b].cntr];

		if (lf >= 0 && ll >= lf) {
			latched = ll - lf + 1;
			overrun = latched - (last_b - first_b + 1);
			if (overrun < 0)
				overrun = 0;
		}
	}
	/* The chip's own period, from the DRDY times of the window */
	int64_t *iv = calloc(nl ? nl : 1, sizeof(*iv));
	size_t niv = 0;

	if (!iv)
		exit(1);
	for (i = 1; i < nl; i++)
		iv[niv++] = lat[i].t_ns - lat[i - 1].t_ns;
	qsort(iv, niv, sizeof(*iv), cmp_i64);
	qsort(lat_ns, nlat, sizeof(*lat_ns), cmp_i64);

	/* A record that wrapped lost its beginning: the window is not whole */
	printf("rec_wrapped=%d\n", (nl && lat[0].seq) || (nb && bur[0].seq));
	printf("rec_latched=%zu\nrec_bursts=%zu\n", nl, nb);
	printf("rec_window_latched=%ld\nrec_overrun=%ld\n", latched, overrun);
	printf("rec_missing=%ld\nrec_faulty=%ld\nrec_unmatched=%ld\nrec_no_latch=%ld\n",
	       missing, faulty, unmatched, no_latch);
	printf("rec_ts_bad=%ld\nrec_stale=%ld\n", ts_bad, stale);
	printf("rec_ts_bad_first=%s\n", ts_bad_first);
	printf("rec_latency_med_ns=%" PRId64 "\nrec_latency_p99_ns=%" PRId64
	       "\nrec_latency_max_ns=%" PRId64 "\n",
	       nlat ? lat_ns[nlat / 2] : 0, nlat ? lat_ns[nlat * 99 / 100] : 0,
	       nlat ? lat_ns[nlat - 1] : 0);
	printf("rec_period_med_ns=%" PRId64 "\n", niv ? iv[niv / 2] : 0);
	free(iv);
	free(lat_ns);
	free(latch_of);
	free(lat);
	free(bur);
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

	while ((c = getopt(argc, argv, "n:c:x:y:z:a:p:r:t:dL:B:m:")) != -1) {
		switch (c) {
		case 'L': o.latch_log = optarg; break;
		case 'B': o.burst_log = optarg; break;
		case 'm':
			if (strcmp(optarg, "trigger") == 0)
				o.mode_trigger = 1;
			else if (strcmp(optarg, "drdy") != 0)
				usage();
			break;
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
	if (optind + 1 != argc || o.nch < 1 || o.nch > 16 || o.cnt < 0 || o.cnt >= o.nch ||
	    !o.latch_log != !o.burst_log)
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

	if (o.latch_log)
		judge_record(&o, s, n);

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

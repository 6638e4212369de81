// SPDX-License-Identifier: MIT
/*
 * Follow tiltd's inclination over D-Bus with sd-bus.
 *
 * Prints the current reading (GetSnapshot), then one line per
 * PropertiesChanged that moves Pitch, Roll or Accuracy, until COUNT changes
 * or TIMEOUT seconds.
 *
 *     tilt_follow [ADDRESS [COUNT [TIMEOUT]]]     (no ADDRESS: the system bus)
 *
 * Build: cc tilt_follow.c $(pkg-config --cflags --libs libsystemd)
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <systemd/sd-bus.h>

#define NAME "org.tiltd.Tilt1"
#define PATH "/org/tiltd/Tilt1"
#define IFACE "org.tiltd.Tilt1"

/* Reads an a{sv} of readings; prints the angles found, returns how many. */
static int print_angles(sd_bus_message *m, const char *prefix)
{
	int found = 0, r;

	r = sd_bus_message_enter_container(m, 'a', "{sv}");
	if (r < 0)
		return r;
	printf("%s", prefix);
	while ((r = sd_bus_message_enter_container(m, 'e', "sv")) > 0) {
		const char *key;
		double v;

		r = sd_bus_message_read(m, "s", &key);
		if (r < 0)
			return r;
		if (!strcmp(key, "Pitch") || !strcmp(key, "Roll") || !strcmp(key, "Accuracy")) {
			r = sd_bus_message_read(m, "v", "d", &v);
			if (r < 0)
				return r;
			printf(" %c%s=%.3f", key[0] + ('a' - 'A'), key + 1, v);
			found++;
		} else {
			r = sd_bus_message_skip(m, "v");
			if (r < 0)
				return r;
		}
		r = sd_bus_message_exit_container(m);
		if (r < 0)
			return r;
	}
	if (r < 0)
		return r;
	printf("\n");
	fflush(stdout);
	r = sd_bus_message_exit_container(m);
	return r < 0 ? r : found;
}

struct follow {
	unsigned int seen;
	unsigned int count;
};

static int on_changed(sd_bus_message *m, void *userdata, sd_bus_error *ret_error)
{
	struct follow *f = userdata;
	const char *iface;
	int r;

	(void)ret_error;
	r = sd_bus_message_read(m, "s", &iface);
	if (r < 0 || strcmp(iface, IFACE))
		return 0;
	r = print_angles(m, "changed");
	if (r > 0)
		f->seen++;
	return 0;
}

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

int main(int argc, char **argv)
{
	sd_bus_error error = SD_BUS_ERROR_NULL;
	sd_bus_message *reply = NULL;
	sd_bus_slot *slot = NULL;
	sd_bus *bus = NULL;
	struct follow f = { 0, argc > 2 ? (unsigned int)strtoul(argv[2], NULL, 10) : 0 };
	double timeout = argc > 3 ? strtod(argv[3], NULL) : 0, end;
	int r, rc = 0;

	if (argc > 1) {
		r = sd_bus_new(&bus);
		if (r >= 0)
			r = sd_bus_set_address(bus, argv[1]);
		if (r >= 0)
			r = sd_bus_set_bus_client(bus, 1);
		if (r >= 0)
			r = sd_bus_start(bus);
	} else {
		r = sd_bus_open_system(&bus);
	}
	if (r < 0) {
		fprintf(stderr, "tilt_follow: cannot connect to the bus: %s\n", strerror(-r));
		rc = 3;
		goto out;
	}
	r = sd_bus_match_signal(bus, &slot, NAME, PATH, "org.freedesktop.DBus.Properties",
				"PropertiesChanged", on_changed, &f);
	if (r < 0) {
		fprintf(stderr, "tilt_follow: cannot subscribe: %s\n", strerror(-r));
		rc = 1;
		goto out;
	}
	r = sd_bus_call_method(bus, NAME, PATH, IFACE, "GetSnapshot", &error, &reply, "");
	if (r < 0) {
		fprintf(stderr, "tilt_follow: GetSnapshot: %s\n", error.message ? error.message : strerror(-r));
		rc = 3;
		goto out;
	}
	r = print_angles(reply, "now");
	if (r < 0) {
		fprintf(stderr, "tilt_follow: bad snapshot: %s\n", strerror(-r));
		rc = 1;
		goto out;
	}

	end = now_s() + timeout;
	while (!f.count || f.seen < f.count) {
		double left = end - now_s();

		if (timeout > 0 && left <= 0) {
			if (f.count) {
				fprintf(stderr, "tilt_follow: %u of %u changes in %g s\n", f.seen, f.count, timeout);
				rc = 1;
			}
			break;
		}
		r = sd_bus_process(bus, NULL);
		if (r < 0) {
			fprintf(stderr, "tilt_follow: %s\n", strerror(-r));
			rc = 3;
			break;
		}
		if (r > 0)
			continue;
		r = sd_bus_wait(bus, timeout > 0 ? (uint64_t)(left * 1e6) : UINT64_MAX);
		if (r < 0 && r != -EINTR) {
			fprintf(stderr, "tilt_follow: %s\n", strerror(-r));
			rc = 3;
			break;
		}
	}
out:
	sd_bus_message_unref(reply);
	sd_bus_error_free(&error);
	sd_bus_slot_unref(slot);
	sd_bus_flush_close_unref(bus);
	return rc;
}

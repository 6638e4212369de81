// SPDX-License-Identifier: MIT
/*
 * notify-listen SOCKET: the systemd side of sd_notify(3) for a guest test.
 * Binds SOCKET (an AF_UNIX datagram socket, what NOTIFY_SOCKET names) and
 * prints one line per datagram on stdout: the CLOCK_MONOTONIC time it arrived
 * in ns, a space, then the datagram with each newline shown as '|'. The time
 * is the clock the emulator's record uses, so a test can set the pings beside
 * what the chip did. Runs until killed; stdout is flushed after every line.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

int main(int argc, char **argv)
{
	struct sockaddr_un addr = { .sun_family = AF_UNIX };
	char buf[4096];
	struct timespec ts;
	ssize_t n;
	int fd;

	if (argc != 2 || strlen(argv[1]) >= sizeof(addr.sun_path)) {
		fprintf(stderr, "usage: notify-listen SOCKET (a path under %zu bytes)\n",
			sizeof(addr.sun_path));
		return 2;
	}
	strcpy(addr.sun_path, argv[1]);
	fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	if (fd < 0) {
		perror("notify-listen: socket");
		return 1;
	}
	unlink(addr.sun_path);
	if (bind(fd, (struct sockaddr *)&addr, sizeof(addr)) < 0) {
		fprintf(stderr, "notify-listen: bind %s: %s\n", addr.sun_path, strerror(errno));
		return 1;
	}
	for (;;) {
		n = recv(fd, buf, sizeof(buf) - 1, 0);
		if (n < 0) {
			if (errno == EINTR)
				continue;
			perror("notify-listen: recv");
			return 1;
		}
		clock_gettime(CLOCK_MONOTONIC, &ts);
		buf[n] = '\0';
		for (ssize_t i = 0; i < n; i++)
			if (buf[i] == '\n' || buf[i] == '\0')
				buf[i] = '|';
		printf("%lld %s\n", (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec, buf);
		fflush(stdout);
	}
}

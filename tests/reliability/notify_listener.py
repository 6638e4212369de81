#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# A NOTIFY_SOCKET for tiltd outside systemd: receives sd_notify() datagrams on
# a Unix socket and writes one line per field, "MONOTONIC_SECONDS FIELD"
# (WATCHDOG=1, READY=1, STATUS=..., WATCHDOG=trigger), flushed at once, so the
# test reads them while tiltd runs. The clock is CLOCK_MONOTONIC, the load
# client's. Runs until killed.
# usage: notify_listener.py SOCKET_PATH LOG_FILE
import os
import socket
import sys
import time


def main() -> int:
    path, log = sys.argv[1], sys.argv[2]
    if os.path.exists(path):
        os.unlink(path)
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sock.bind(path)
    with open(log, "a", encoding="utf-8", errors="replace") as out:
        while True:
            data = sock.recv(65536)
            t = time.clock_gettime(time.CLOCK_MONOTONIC)
            for field in data.decode("utf-8", "replace").splitlines():
                if field:
                    out.write(f"{t:.6f} {field}\n")
            out.flush()


if __name__ == "__main__":
    sys.exit(main())

# SPDX-License-Identifier: MIT
"""kill -9 of a writer at random moments inside its atomic write, N times.

Run by tests/reliability/power_loss_test.sh with /usr/bin/python3 (python3-gi).
Three writers, one mode each:

  tiltd      Calibration.Commit over D-Bus (calibration.json) and, sent with
             it, ResetOffsetTracking (the tracker's state, offset_tracker.json,
             bound to the new calibration). After each kill tiltd is started
             again on the same state directory and must report (Export,
             CalibrationState, OffsetTracking) the calibration that is on disk,
             move nothing aside as damaged, and have removed the temp files
             the kill left.
  calibrate  tiltctl calibrate CAPTURES -o PATH
  export     tiltctl export PATH (tiltd alternates its active calibration)

Each iteration switches the target between two known contents (OLD -> NEW).
The kill moment is a delay in microseconds after the write is started (the
Commit sent, the tiltctl process spawned), drawn uniformly around the window
measured beforehand with inotify: from the temp file's creation to its rename
over the target, widened by that span on each side (tiltd: every other kill
around each of its two files). Afterwards every file is exactly OLD
or exactly NEW (bytes compared), never torn, never missing; the figures say
where the kills landed: before the temp file existed, inside the write (temp
file there, target still OLD), or after the rename.
"""

import argparse
import ctypes
import os
import random
import re
import select
import signal
import struct
import subprocess
import sys
import time

import gi

gi.require_version("Gio", "2.0")
from gi.repository import Gio, GLib  # noqa: E402

BUS_NAME = "org.tiltd.Tilt1"
OBJECT = "/org/tiltd/Tilt1"
CAL_IFACE = "org.tiltd.Tilt1.Calibration"
MAIN_IFACE = "org.tiltd.Tilt1"

IN_CLOSE_WRITE = 0x008
IN_MOVED_TO = 0x080
IN_CREATE = 0x100
IN_NONBLOCK = 0o4000
IN_CLOEXEC = 0o2000000


class Failure(Exception):
    pass


class DirWatch:
    """inotify on one directory: (monotonic ns, event, name) as they happen."""

    def __init__(self, directory):
        self.libc = ctypes.CDLL(None, use_errno=True)
        self.fd = self.libc.inotify_init1(IN_NONBLOCK | IN_CLOEXEC)
        if self.fd < 0:
            raise OSError(ctypes.get_errno(), "inotify_init1")
        mask = IN_CREATE | IN_MOVED_TO | IN_CLOSE_WRITE
        if self.libc.inotify_add_watch(self.fd, os.fsencode(directory), mask) < 0:
            raise OSError(ctypes.get_errno(), "inotify_add_watch " + directory)

    def drain(self):
        try:
            while os.read(self.fd, 65536):
                pass
        except BlockingIOError:
            pass

    def until(self, done, timeout_s=10.0):
        """Events until done(name, mask) is true; each stamped when read."""
        events = []
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            r, _, _ = select.select([self.fd], [], [], max(0.0, end - time.monotonic()))
            if not r:
                break
            now = time.monotonic_ns()
            buf = os.read(self.fd, 65536)
            off = 0
            finished = False
            while off < len(buf):
                _wd, mask, _cookie, length = struct.unpack_from("iIII", buf, off)
                name = buf[off + 16:off + 16 + length].rstrip(b"\0").decode()
                off += 16 + length
                events.append((now, mask, name))
                finished = finished or done(name, mask)
            if finished:
                return events
        raise Failure("the write did not finish within %.0f s: %s" % (timeout_s, events))


def is_temp_of(target, name):
    return name.startswith("." + target + ".tmp-")


def temps_in(directory, targets):
    return sorted(n for n in os.listdir(directory) if any(is_temp_of(t, n) for t in targets))


def read_or_none(path):
    try:
        with open(path, "rb") as f:
            return f.read()
    except FileNotFoundError:
        return None


def busy_wait_until(t_ns):
    while time.monotonic_ns() < t_ns:
        pass


def median(xs):
    xs = sorted(xs)
    return xs[len(xs) // 2]


class Window:
    """Where the write lies after its start: the kill delays are drawn around it."""

    def __init__(self, created_us, renamed_us):
        self.created_us = created_us
        self.renamed_us = renamed_us
        # The write's own span, or a quarter of the way to it (a process start
        # under load varies that much), or 200 µs.
        span = max(renamed_us - created_us, created_us // 4, 200)
        self.lo_us = max(0, created_us - span)
        self.hi_us = renamed_us + span

    def draw(self, rng):
        return rng.uniform(self.lo_us, self.hi_us)

    def __str__(self):
        return "temp file at %d µs, last rename at %d µs after the start; kills drawn in %d…%d µs" % (
            self.created_us, self.renamed_us, self.lo_us, self.hi_us)


def window_of(samples):
    return Window(median([c for c, _ in samples]), median([r for _, r in samples]))


def stamps(events, t0, target):
    """(µs to the temp file's creation, µs to its rename over target) after t0."""
    created = [t for t, m, n in events if m & IN_CREATE and is_temp_of(target, n)]
    renamed = [t for t, m, n in events if m & IN_MOVED_TO and n == target]
    if not created or not renamed:
        raise Failure("no temp file and rename seen: %s" % events)
    return (created[0] - t0) // 1000, (renamed[-1] - t0) // 1000


class Tally:
    def __init__(self, name):
        self.name = name
        self.n = 0
        self.torn = 0
        self.missing = 0
        self.old = 0
        self.new = 0
        self.before = 0
        self.inside = 0
        self.after = 0
        self.temps_left = 0
        self.temps_after_restart = 0

    def line(self):
        return ("%s: kill -9 iterations: %d, torn: %d, missing: %d, old: %d, new: %d; "
                "kills before the temp file: %d, inside the write (temp file there, target old): %d, "
                "after the rename: %d; iterations leaving temp files: %d, left after the next start: %d"
                % (self.name, self.n, self.torn, self.missing, self.old, self.new, self.before,
                   self.inside, self.after, self.temps_left, self.temps_after_restart))


CREATED = re.compile(rb'"created": "\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ"')
CRC = re.compile(rb'"crc32": "[0-9a-f]{8}"')


def same_but_time(a, b):
    """tiltctl calibrate stamps its file ("created", to the second, and so the
    crc32): byte for byte the same file but for those two values."""
    def norm(x):
        return CRC.sub(b'"crc32": ""', CREATED.sub(b'"created": ""', x))
    return a is not None and b is not None and norm(a) == norm(b)


def judge(tally, what, content, old, new, extra_ok=(), stamped=False):
    """The file at one moment: exactly old or exactly new (or extra_ok)."""
    if content is None:
        tally.missing += 1
        raise Failure("%s is missing" % what)
    if content == new or (stamped and same_but_time(content, new)):
        return "new"
    if content == old or content in extra_ok:
        return "old"
    tally.torn += 1
    raise Failure("%s is neither the old nor the new contents (%d bytes): %r" % (what, len(content), content[:200]))


# --- tiltd ------------------------------------------------------------------------


DAEMONS = []  # every tiltd started, killed when the run ends however it ends


class Tiltd:
    def __init__(self, args):
        DAEMONS.append(self)
        self.args = args
        self.proc = None
        self.runs = 0
        self.conn = Gio.DBusConnection.new_for_address_sync(
            args.address,
            Gio.DBusConnectionFlags.AUTHENTICATION_CLIENT | Gio.DBusConnectionFlags.MESSAGE_BUS_CONNECTION,
            None, None)

    def start(self):
        self.runs += 1
        log = open(os.path.join(self.args.work, "tiltd.log"), "wb")
        cmd = [self.args.tiltd, "--config=" + os.path.join(self.args.work, "tiltd.conf"),
               "--bus-address=" + self.args.address, "--backend=dummy",
               "--dummy-scenario=pitch=0,roll=0", "--state-dir=" + self.args.state, "--log=stderr"]
        self.proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        log.close()
        end = time.monotonic() + 15
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise Failure("tiltd exited with %d at start: %s" % (self.proc.returncode, self.log_text()))
            try:
                self.conn.call_sync(BUS_NAME, OBJECT, "org.freedesktop.DBus.Peer", "Ping", None, None,
                                    Gio.DBusCallFlags.NONE, 1000, None)
                return
            except GLib.Error:
                time.sleep(0.002)
        raise Failure("tiltd did not come up in 15 s: " + self.log_text())

    def log_text(self):
        with open(os.path.join(self.args.work, "tiltd.log"), "rb") as f:
            return f.read().decode(errors="replace")[-3000:]

    def kill(self):
        if self.proc and self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        if self.proc:
            self.proc.wait()
        self.proc = None

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait()
        self.proc = None

    def call(self, iface, method, params=None, timeout_ms=20000):
        return self.conn.call_sync(BUS_NAME, OBJECT, iface, method, params, None, Gio.DBusCallFlags.NONE,
                                   timeout_ms, None).unpack()

    def get(self, iface, prop):
        return self.call("org.freedesktop.DBus.Properties", "Get", GLib.Variant("(ss)", (iface, prop)))[0]

    def send_commit(self):
        """Commit, then ResetOffsetTracking, sent together without waiting for
        replies (the kill comes instead): tiltd writes the calibration, then the
        tracker's state bound to it. A Commit alone does not write the tracker
        state: it is saved when a stationary period is kept, on this reset and
        at shutdown."""
        for method in ("Commit", "ResetOffsetTracking"):
            msg = Gio.DBusMessage.new_method_call(BUS_NAME, OBJECT, CAL_IFACE, method)
            msg.set_flags(Gio.DBusMessageFlags.NO_REPLY_EXPECTED)
            self.conn.send_message(msg, Gio.DBusSendMessageFlags.NONE)
        self.conn.flush_sync(None)

    def capture_zero(self):
        """A zero calibration from a fresh level capture: its noise makes each one differ."""
        self.call(CAL_IFACE, "Reset", GLib.Variant("(b)", (False,)))
        self.call(CAL_IFACE, "Capture", GLib.Variant("(su)", ("level", 200)))
        return self.call(CAL_IFACE, "Compute", GLib.Variant("(s)", ("zero",)))[0]


def run_tiltd(args, rng):
    cal_name, trk_name = "calibration.json", "offset_tracker.json"
    cal_path = os.path.join(args.state, cal_name)
    trk_path = os.path.join(args.state, trk_name)
    os.makedirs(args.state, exist_ok=True)
    open(os.path.join(args.work, "tiltd.conf"), "w").close()
    d = Tiltd(args)
    d.start()
    watch = DirWatch(args.state)

    # Two calibrations of this part, A and B; their files and tracker states as
    # tiltd writes them, and the write window of a Commit, measured.
    texts = [d.capture_zero(), d.capture_zero()]
    if texts[0] == texts[1]:
        raise Failure("two captures gave the same calibration: old and new would not differ")
    expected_state = None
    cal_bytes, trk_bytes, samples, trk_samples = [None, None], [None, None], [], []
    for k in range(args.measure):
        which = k % 2
        # As in the kill loop below: a tiltd just started and asked what it
        # runs with (its first Commit is slower than later ones).
        d.kill()
        d.start()
        d.call(CAL_IFACE, "Export")
        if k > 0:
            expected_state = d.get(MAIN_IFACE, "CalibrationState")
            d.get(CAL_IFACE, "OffsetTracking")
        d.call(CAL_IFACE, "Import", GLib.Variant("(s)", (texts[which],)))
        watch.drain()
        t0 = time.monotonic_ns()
        d.send_commit()
        ev = watch.until(lambda n, m: m & IN_MOVED_TO and n == trk_name)
        d.call("org.freedesktop.DBus.Peer", "Ping")  # both are done
        samples.append(stamps(ev, t0, cal_name))
        trk_samples.append(stamps(ev, t0, trk_name))
        cb, tb = read_or_none(cal_path), read_or_none(trk_path)
        if cal_bytes[which] not in (None, cb) or trk_bytes[which] not in (None, tb):
            raise Failure("committing the same calibration twice wrote different files")
        cal_bytes[which], trk_bytes[which] = cb, tb
    # Half the kills around each file's write.
    wins = [window_of(samples), window_of(trk_samples)]
    print("  tiltd Commit, calibration.json: %s (median of %d)" % (wins[0], args.measure), flush=True)
    print("  tiltd ResetOffsetTracking right after it, offset_tracker.json: %s" % wins[1], flush=True)
    d.kill()

    t = Tally("tiltd Calibration.Commit")
    trk = Tally("tiltd offset tracker state (ResetOffsetTracking right after the Commit)")
    on_disk = (args.measure - 1) % 2  # the last one committed
    d.start()
    start = time.monotonic()
    for i in range(args.iterations):
        old, new = on_disk, 1 - on_disk
        # The tracker state on disk may be the one bound to either calibration:
        # a kill between the two renames leaves the new calibration beside the
        # old tracker state (tiltd then starts tracking afresh).
        trk_before = read_or_none(trk_path)
        d.call(CAL_IFACE, "Import", GLib.Variant("(s)", (texts[new],)))
        delay = wins[i % 2].draw(rng)
        t0 = time.monotonic_ns()
        d.send_commit()
        busy_wait_until(t0 + int(delay * 1000))
        d.kill()
        t.n += 1
        trk.n += 1
        temps = temps_in(args.state, (cal_name, trk_name))
        try:
            verdict = judge(t, "iteration %d: %s" % (i, cal_path), read_or_none(cal_path), cal_bytes[old],
                            cal_bytes[new])
            tv = judge(trk, "iteration %d: %s" % (i, trk_path), read_or_none(trk_path), trk_before,
                       trk_bytes[new], extra_ok=(trk_bytes[old],))
        except Failure:
            d.stop()
            raise
        cal_temp = any(is_temp_of(cal_name, n) for n in temps)
        trk_temp = any(is_temp_of(trk_name, n) for n in temps)
        if verdict == "new":
            t.new += 1
            t.after += 1
            on_disk = new
        else:
            t.old += 1
            if cal_temp:
                t.inside += 1
            else:
                t.before += 1
        if tv == "new" and trk_bytes[new] != trk_before:
            trk.new += 1
            trk.after += 1
        else:
            trk.old += 1
            if trk_temp:
                trk.inside += 1
            else:
                trk.before += 1
        if cal_temp:
            t.temps_left += 1
        if trk_temp:
            trk.temps_left += 1

        d.start()
        # The restarted tiltd runs with what is on disk.
        exported = d.call(CAL_IFACE, "Export")[0]
        if exported.encode() != cal_bytes[on_disk]:
            d.stop()
            raise Failure("iteration %d: after the restart tiltd exports another calibration than "
                          "the one on disk:\n%s\n---\n%s" % (i, exported, cal_bytes[on_disk].decode()))
        state = d.get(MAIN_IFACE, "CalibrationState")
        tracking = d.get(CAL_IFACE, "OffsetTracking")
        if state != expected_state or tracking != "tracking":
            d.stop()
            raise Failure("iteration %d: after the restart CalibrationState '%s' (expected '%s'), "
                          "OffsetTracking '%s'" % (i, state, expected_state, tracking))
        refused = [n for n in os.listdir(args.state) if ".refused" in n]
        if refused:
            d.stop()
            raise Failure("iteration %d: tiltd moved a file aside as damaged: %s" % (i, refused))
        left = temps_in(args.state, (cal_name, trk_name))
        if left:
            t.temps_after_restart += 1
            if args.require_cleanup:
                d.stop()
                raise Failure("iteration %d: temp files still there after tiltd started: %s" % (i, left))
        if (i + 1) % 250 == 0 and i + 1 < args.iterations:
            print("  … %d of %d in %.0f s: torn 0, missing 0" % (i + 1, args.iterations, time.monotonic() - start),
                  flush=True)
    d.stop()
    wall = time.monotonic() - start
    for x in (t, trk):
        print("  " + x.line(), flush=True)
    print("  tiltd: %d kills and restarts in %.1f s" % (t.n, wall), flush=True)
    return [t, trk], wall


# --- tiltctl calibrate / export ----------------------------------------------------


def put(path, content):
    """The test's own atomic write: PATH back to the old contents."""
    tmp = path + ".test-restore"
    with open(tmp, "wb") as f:
        f.write(content)
    os.rename(tmp, path)


def run_tiltctl(args, rng):
    """Each iteration puts OLD (the other contents, made by the same command
    beforehand) at PATH and kills the command while it writes NEW."""
    target_dir = os.path.join(args.work, "out-" + args.mode)
    os.makedirs(target_dir, exist_ok=True)
    name = "calibration.json"
    path = os.path.join(target_dir, name)
    watch = DirWatch(target_dir)
    d = None
    if args.mode == "calibrate":
        caps = sorted(os.path.join(args.captures, f) for f in os.listdir(args.captures) if f.endswith(".csv"))
        level = [c for c in caps if "level" in os.path.basename(c)]
        six = [c for c in caps if "level" not in os.path.basename(c)]
        if not level or len(six) != 6:
            raise Failure("expected a level and six ±1 g captures in %s: %s" % (args.captures, caps))
        # OLD: a zero calibration; NEW: a six-position one, killed.
        old_cmd = [args.tiltctl, "calibrate", level[0], "--method", "zero", "-o", path]
        cmd = [args.tiltctl, "calibrate"] + six + ["--method", "six-position", "-o", path]
    else:
        open(os.path.join(args.work, "tiltd.conf"), "w").close()
        d = Tiltd(args)
        d.start()
        texts = [d.capture_zero(), d.capture_zero()]
        cmd = [args.tiltctl, "export", path, "--bus-address=" + args.address]
        old_cmd = cmd
        # OLD: tiltd's first calibration exported; NEW: its second one, killed.
        d.call(CAL_IFACE, "Import", GLib.Variant("(s)", (texts[0],)))
        d.call(CAL_IFACE, "Commit")
    p = subprocess.run(old_cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    if p.returncode != 0:
        raise Failure("%s failed: %s" % (" ".join(old_cmd), p.stderr.decode()))
    old = read_or_none(path)
    if d:
        d.call(CAL_IFACE, "Import", GLib.Variant("(s)", (texts[1],)))
        d.call(CAL_IFACE, "Commit")

    stamped = args.mode == "calibrate"
    new, samples = None, []
    for _ in range(args.measure):
        put(path, old)
        watch.drain()
        t0 = time.monotonic_ns()
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if p.returncode != 0:
            raise Failure("%s failed: %s" % (" ".join(cmd), p.stderr.decode()))
        ev = watch.until(lambda n, m: m & IN_MOVED_TO and n == name, 1.0)
        samples.append(stamps(ev, t0, name))
        content = read_or_none(path)
        if new is not None and not (content == new or (stamped and same_but_time(content, new))):
            raise Failure("the same %s twice wrote different files" % args.mode)
        new = content
    if old == new:
        raise Failure("the two contents are the same: old and new would not differ")
    win = window_of(samples)
    print("  tiltctl %s: %s (median of %d)" % (args.mode, win, args.measure), flush=True)

    t = Tally("tiltctl calibrate -o PATH" if args.mode == "calibrate" else "tiltctl export PATH")
    start = time.monotonic()
    try:
        for i in range(args.iterations):
            put(path, old)
            for n in temps_in(target_dir, (name,)):
                os.unlink(os.path.join(target_dir, n))  # the last iteration's, counted there
            delay = win.draw(rng)
            t0 = time.monotonic_ns()
            p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            busy_wait_until(t0 + int(delay * 1000))
            p.send_signal(signal.SIGKILL)
            p.wait()
            t.n += 1
            temps = temps_in(target_dir, (name,))
            verdict = judge(t, "iteration %d: %s" % (i, path), read_or_none(path), old, new, stamped=stamped)
            if verdict == "new":
                t.new += 1
                t.after += 1
            else:
                t.old += 1
                if temps:
                    t.inside += 1
                else:
                    t.before += 1
            if temps:
                t.temps_left += 1
    finally:
        if d:
            d.stop()
    wall = time.monotonic() - start
    print("  " + t.line().replace(", left after the next start: 0", " (not removed: see README)"), flush=True)
    print("  tiltctl %s: %d kills in %.1f s" % (args.mode, t.n, wall), flush=True)
    return [t], wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["tiltd", "calibrate", "export"])
    ap.add_argument("--tiltd")
    ap.add_argument("--tiltctl")
    ap.add_argument("--address")
    ap.add_argument("--work", required=True)
    ap.add_argument("--state")
    ap.add_argument("--captures")
    ap.add_argument("--iterations", type=int, default=1000)
    ap.add_argument("--measure", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--require-cleanup", action="store_true",
                    help="a temp file left by a kill must be gone once tiltd has started again")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    try:
        tallies, _wall = run_tiltd(args, rng) if args.mode == "tiltd" else run_tiltctl(args, rng)
    except Failure as e:
        print("  FAIL  %s" % e, flush=True)
        return 1
    finally:
        for d in DAEMONS:
            d.kill()
    bad = sum(x.torn + x.missing for x in tallies)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

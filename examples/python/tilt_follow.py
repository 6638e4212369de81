#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Follow tiltd's inclination over D-Bus with GLib's GDBus (python3-gi).

Prints the current reading, then one line per PropertiesChanged that moves
Pitch, Roll or Accuracy, until --count changes or --timeout seconds.

    tilt_follow.py [--address ADDRESS] [--count N] [--timeout S]
"""
import argparse
import sys

from gi.repository import Gio, GLib

NAME = "org.tiltd.Tilt1"
PATH = "/org/tiltd/Tilt1"
IFACE = "org.tiltd.Tilt1"
ANGLES = ("Pitch", "Roll", "Accuracy")


def line(values):
    return " ".join(f"{k.lower()}={values[k]:.3f}" for k in ANGLES if k in values)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--address", help="D-Bus address (default: the system bus)")
    ap.add_argument("--count", type=int, default=0, help="stop after N changes")
    ap.add_argument("--timeout", type=float, default=0, help="stop after S seconds")
    args = ap.parse_args()

    try:
        if args.address:
            flags = (Gio.DBusConnectionFlags.AUTHENTICATION_CLIENT
                     | Gio.DBusConnectionFlags.MESSAGE_BUS_CONNECTION)
            bus = Gio.DBusConnection.new_for_address_sync(args.address, flags, None, None)
        else:
            bus = Gio.bus_get_sync(Gio.BusType.SYSTEM, None)
        proxy = Gio.DBusProxy.new_sync(bus, Gio.DBusProxyFlags.NONE, None,
                                       NAME, PATH, IFACE, None)
        snapshot = proxy.call_sync("GetSnapshot", None, Gio.DBusCallFlags.NONE,
                                   5000, None).unpack()[0]
    except GLib.Error as e:
        print(f"tilt_follow: {e.message}", file=sys.stderr)
        return 3

    print("now", line(snapshot), f"state={snapshot.get('SensorState', '?')}", flush=True)
    loop = GLib.MainLoop()
    seen = 0
    result = 0

    def changed(_proxy, props, _invalidated):
        nonlocal seen
        values = props.unpack()
        if not any(k in values for k in ANGLES):
            return
        seen += 1
        print("changed", line(values), flush=True)
        if args.count and seen >= args.count:
            loop.quit()

    def timed_out():
        nonlocal result
        if args.count and seen < args.count:
            print(f"tilt_follow: {seen} of {args.count} changes in {args.timeout} s",
                  file=sys.stderr)
            result = 1
        loop.quit()
        return GLib.SOURCE_REMOVE

    proxy.connect("g-properties-changed", changed)
    if args.timeout:
        GLib.timeout_add(int(args.timeout * 1000), timed_out)
    loop.run()
    return result


if __name__ == "__main__":
    sys.exit(main())

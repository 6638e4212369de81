#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Checks readings (JSON lines as mosquitto_sub prints them) against fixed
# expectations.   reading.py FILE [--any] [--count-min N] [KEY=TARGET:TOL | KEY==VALUE]...
# Without --any every line must satisfy every expectation, with --any at least one.
import datetime
import json
import math
import sys

EXPECTED_UNITS = {"pitch": "deg", "roll": "deg", "accuracy": "deg", "temperature": "Cel", "yaw_rate": "deg/s"}
FIELDS = ["pitch", "roll", "accuracy", "temperature", "yaw_rate", "stationary", "averaging", "time",
          "timestamp_us", "sensor_state", "calibration", "sensor", "units", "accuracy_confidence"]


def problems(r, expectations):
    out = []
    missing = [f for f in FIELDS if f not in r]
    if missing:
        return [f"missing {missing}"]
    if r["units"] != EXPECTED_UNITS:
        out.append(f"units {r['units']}")
    if r["accuracy_confidence"] != 0.99:
        out.append("accuracy_confidence")
    if r["sensor_state"] == "running" and r["pitch"] is not None:
        if not (isinstance(r["accuracy"], float) and math.isfinite(r["accuracy"]) and r["accuracy"] > 0):
            out.append(f"accuracy {r['accuracy']}")
        t = datetime.datetime.strptime(r["time"], "%Y-%m-%dT%H:%M:%S.%fZ").replace(tzinfo=datetime.timezone.utc)
        us = int(t.timestamp()) * 1000000 + t.microsecond
        if us != r["timestamp_us"]:
            out.append(f"time {r['time']} is not timestamp_us {r['timestamp_us']}")
    for e in expectations:
        if "==" in e:
            k, v = e.split("==", 1)
            have = r.get(k)
            if str(have).lower() != v.lower() and not (v in ("null", "None") and have is None):
                out.append(f"{k} is {have!r}, not {v}")
        else:
            k, rest = e.split("=", 1)
            target, tol = map(float, rest.split(":"))
            v = r.get(k)
            if not isinstance(v, (int, float)) or abs(v - target) > tol:
                out.append(f"{k} {v!r} is not within ±{tol} of {target}")
    return out


def main():
    args = sys.argv[1:]
    path = args.pop(0)
    any_mode = "--any" in args
    args = [a for a in args if a != "--any"]
    count_min = 1
    if "--count-min" in args:
        i = args.index("--count-min")
        count_min = int(args[i + 1])
        del args[i:i + 2]
    lines = [l for l in open(path, encoding="utf-8").read().splitlines() if l.strip()]
    if len(lines) < count_min:
        print(f"{len(lines)} readings, expected at least {count_min}")
        return 1
    bad = []
    good = 0
    for l in lines:
        try:
            p = problems(json.loads(l), args)
        except (ValueError, KeyError, TypeError) as exc:
            p = [f"not a reading: {exc}"]
        if p:
            bad.append((l, p))
        else:
            good += 1
    if (any_mode and good == 0) or (not any_mode and bad):
        for l, p in bad[:3]:
            print(f"{'; '.join(p)}: {l}")
        return 1
    return 0


sys.exit(main())

#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# The fixed tolerances of tests/dbus/run.sh, derived from the simulated part's error
# bounds (libtilt/include/tilt/part_model.hpp: the article's Table 1), not from
# anything tiltd computes. Run it to see where each number in run.sh comes from;
# run.sh does not run it (the tolerances there are constants).
#
# The dummy part in run.sh sits at 25 °C, age 0: its temperature terms and drift
# are 0 there. What is left per axis i, in g:
#   raw_i = offset_i + gain_i·u_i + nl_i(u_i) + noise,   u = cross·a
# with |offset| <= 15 mg, |gain - 1| <= 3 %, nl = e·E(u) + o·O(u), |e| + |o| <= 10 mg,
# off-diagonal |cross| <= 0.1 %. Noise 4 mg rms per sample: a mean of N samples
# within 5σ = 20 mg/√N (tiltd's Pitch: N = 100; captures: N >= 400).
# The worst case puts every term at its limit with the sign that adds to the
# error (signs from the error's gradient), then runs the exact atan2 of the
# pipeline's attitude on it; the calibration steps are modelled as the article
# defines them (zero: the level mean; flip: half sum and half difference of ±1 g;
# six-position: the least-squares affine fit of the six ±1 g captures).
import math

OFFSET, GAIN, NL, CROSS = 0.015, 0.03, 0.010, 0.001


def noise(n):
    return 5 * 0.004 / math.sqrt(n)


READ = noise(100)


def E(u):
    u = max(-1.2, min(1.2, u))
    return u * u * (1 - u * u) / 0.1875


def O(u):
    u = max(-1.2, min(1.2, u))
    return u * (1 - u * u) / 0.375


def gravity(pitch, roll):
    th, ph = math.radians(pitch), math.radians(roll)
    return [math.sin(th), math.cos(th) * math.sin(ph), math.cos(th) * math.cos(ph)]


def attitude(v):
    x, y, z = v
    return math.degrees(math.atan2(x, math.hypot(y, z))), math.degrees(math.atan2(y, z))


class Part:
    # x: 18 part terms (offset, gain-1, e, o per axis; 6 cross terms), then noise terms.
    def __init__(self, x):
        self.off, self.gain = x[0:3], [1 + g for g in x[3:6]]
        self.e, self.o, c = x[6:9], x[9:12], x[12:18]
        self.cross = [[1, c[0], c[1]], [c[2], 1, c[3]], [c[4], c[5], 1]]
        self.noise = list(x[18:])

    def measure(self, a):
        n, self.noise = self.noise[:3], self.noise[3:]
        out = []
        for i in range(3):
            u = sum(self.cross[i][j] * a[j] for j in range(3))
            out.append(self.off[i] + self.gain[i] * u + self.e[i] * E(u) + self.o[i] * O(u) + n[i])
        return out


def unit(k, s):
    a = [0.0, 0.0, 0.0]
    a[k] = s
    return a


def uncalibrated(part):
    return lambda v: v


def zero(part):
    m = part.measure([0, 0, 1])
    off = [m[0], m[1], m[2] - 1]
    return lambda v: [v[i] - off[i] for i in range(3)]


def flip(part):
    up = [part.measure(unit(k, 1))[k] for k in range(3)]
    dn = [part.measure(unit(k, -1))[k] for k in range(3)]
    off = [(u + d) / 2 for u, d in zip(up, dn)]
    gain = [(u - d) / 2 for u, d in zip(up, dn)]
    return lambda v: [(v[i] - off[i]) / gain[i] for i in range(3)]


def six_position(part):
    # raw = M·a + b over ±x, ±y, ±z: b the mean of the six, column k half the
    # difference of ±k (the least-squares solution of this design).
    m = {(k, s): part.measure(unit(k, s)) for k in range(3) for s in (1, -1)}
    b = [sum(v[i] for v in m.values()) / 6 for i in range(3)]
    M = [[(m[(k, 1)][i] - m[(k, -1)][i]) / 2 for k in range(3)] for i in range(3)]

    def solve(v):
        r = [v[i] - b[i] for i in range(3)]
        det = lambda A: (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1])
                         - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0])
                         + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]))
        d = det(M)
        out = []
        for k in range(3):
            A = [row[:] for row in M]
            for i in range(3):
                A[i][k] = r[i]
            out.append(det(A) / d)
        return out
    return solve


def worst(procedure, captures, capture_samples, truth):
    # Noise terms: captures × 3 axes, then the reading's 3.
    limits = ([OFFSET] * 3 + [GAIN] * 3 + [NL] * 6 + [CROSS] * 6 +
              [noise(capture_samples)] * (3 * captures) + [READ] * 3)

    def error(x, which):
        part = Part(x)
        correct = procedure(part)
        return attitude(correct(part.measure(gravity(*truth))))[which] - truth[which]

    result = []
    for which in (0, 1):
        base = error([0.0] * len(limits), which)
        grad = []
        for k, lim in enumerate(limits):
            x = [0.0] * len(limits)
            x[k] = lim * 1e-3
            grad.append(error(x, which) - base)
        best = 0.0
        for sign in (1, -1):
            x = [sign * lim * (1 if g >= 0 else -1) for lim, g in zip(limits, grad)]
            for a in range(3):  # e and o share one 10 mg budget: the larger one takes it
                x[9 + a if abs(grad[6 + a]) >= abs(grad[9 + a]) else 6 + a] = 0.0
            best = max(best, abs(error(x, which)))
        result.append(best)
    return result


cases = [
    ("uncalibrated, read at pitch 5°, roll -3°", uncalibrated, 0, 1, (5, -3)),
    ("zero at level (500 samples), read level", zero, 1, 500, (0, 0)),
    ("zero at level (500 samples), read at pitch 5°, roll -3°", zero, 1, 500, (5, -3)),
    ("flip (500 samples each), read at pitch 5°", flip, 6, 500, (5, 0)),
    ("six-position (400 samples each), read level", six_position, 6, 400, (0, 0)),
]
for name, proc, captures, samples, truth in cases:
    p, r = worst(proc, captures, samples, truth)
    print(f"{name}: pitch ±{p:.3f}°, roll ±{r:.3f}°")

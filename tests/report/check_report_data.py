#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Assertions over DIR/report.html (made by make_report.sh): every number is checked
# against what the files themselves say — the calibration store's coefficients, the
# capture CSVs' own means, the article's Table 1, and tiltctl replay's rows of the
# same captures — never against the report's own output.
#   check_report_data.py DIR TILTCTL
import csv
import html
import json
import re
import statistics
import subprocess
import sys

DIR, TILTCTL = sys.argv[1], sys.argv[2]
page = open(DIR + '/report.html', encoding='utf-8').read()
m = re.search(r'<script id="report-data" type="application/json">(.*?)</script>', page, re.S)
assert m, 'no report data in the page'
rep = json.loads(m.group(1))
store = json.load(open(DIR + '/cal.json'))


def close(a, b, tol, what):
    assert abs(a - b) <= tol, f'{what}: {a} vs {b} (tolerance {tol})'


def read_capture(path):
    meta, rows = {}, []
    with open(path) as f:
        for line in f:
            if line.startswith('#'):
                k, _, v = line[1:].strip().partition('=')
                meta[k] = v
            elif line.startswith('time_s'):
                header = line.strip().split(',')
            else:
                rows.append(dict(zip(header, line.strip().split(','))))
    return meta, rows


def mean(rows, col):
    return sum(float(r[col]) for r in rows) / len(rows)


# The part, as the store names it, in the data and on the page.
for k in ('model', 'serial', 'steps', 'created', 'accel_axes'):
    assert rep['part'][k] == store[k], (k, rep['part'][k], store[k])
assert re.search(r'<span id="serial">' + re.escape(store['serial']) + '</span>', page)
assert f'<td>{store["steps"]}</td>' in page
assert store['steps'] == 'temp-offset+temp-gain+six-position+linearity', store['steps']
assert [s['step'] for s in rep['method']] == ['six-position', 'temp-offset', 'temp-gain', 'linearity']
print('part and method: as stored')

# Coefficients exactly as stored, curves evaluated from them.
ref = store['reference_temperature_c']
for ax in rep['axes']:
    s = store['axes'][ax['name']]
    assert ax['offset_g'] == s['offset_g'] and ax['gain'] == s['gain'], ax['name']
    assert ax['k2'] == s['k2'] and ax['k3'] == s['k3'], ax['name']
    o, g = s['offset_g'], s['gain']
    ts = [p[0] for p in ax['offset_curve']]
    assert ts[0] == -40 and ts[-1] == 105 and len(ts) == 146, ts[:3]
    for t, mg in ax['offset_curve']:
        d = t - ref
        close(mg, 1000 * (o['a'] * d * d + o['b'] * d + o['c']), 1e-9, f'{ax["name"]} offset curve at {t}')
    for t, pct in ax['gain_curve']:
        d = t - ref
        close(pct, 100 * (g['a'] * d * d + g['b'] * d + g['c'] - 1), 1e-9, f'{ax["name"]} gain curve at {t}')
    for a, mg in ax['linearity_curve']:
        close(mg, 1000 * (s['k2'] * a * a + s['k3'] * a ** 3), 1e-9, f'{ax["name"]} linearity at {a}')
    # On the page: the offset at the reference temperature in mg, 3 decimals.
    assert f'<td class="n">{1000 * o["c"]:.3f}</td>' in page, (ax['name'], 1000 * o['c'])
print('coefficients and curves: the stored polynomials')

# The flip points, from the CSVs: (A+ + A-)/2 and (A+ - A-)/2 at each temperature.
col = {'x': 'accel_x_g', 'y': 'accel_y_g', 'z': 'accel_z_g'}
for ax in rep['axes']:
    n = ax['name']
    pts = sorted(ax['offset_points'])
    gains = sorted(ax['gain_points'])
    assert len(pts) == 3 and len(gains) == 3, (n, pts)
    diffs = []
    for (t, mg), (tg, pct), T in zip(pts, gains, (-40, 25, 85)):
        up_meta, up = read_capture(f'{DIR}/set/t{T}_+{n}.csv')
        _, down = read_capture(f'{DIR}/set/t{T}_-{n}.csv')
        close(t, T, 1.0, f'{n} point temperature')
        a_plus, a_minus = mean(up, col[n]), mean(down, col[n])
        close(mg, 1000 * (a_plus + a_minus) / 2, 1e-6, f'{n} offset point at {T} °C')
        close(pct, 100 * ((a_plus - a_minus) / 2 - 1), 1e-7, f'{n} gain point at {T} °C')
        o = store['axes'][n]['offset_g']
        d = t - ref
        diffs.append(1000 * (o['a'] * d * d + o['b'] * d + o['c']) - mg)
    # A three-point fit goes through its points, up to one bias the method's
    # reference estimate has against a flip midpoint (the same at each point).
    assert max(diffs) - min(diffs) < 0.01, (n, diffs)
    # What the calibration leaves of its own 30 captures: within the part's 10 mg
    # nonlinearity limit.
    assert len(ax['residual_points']) == 30, len(ax['residual_points'])
    worst = max(abs(r) for _, r in ax['residual_points'])
    assert worst < 10.0, (n, worst)
# Over all captures and axes, the residuals are the calibration's own fit residual
# (tiltctl calibrate stored it from the same captures).
res = [r for ax in rep['axes'] for _, r in ax['residual_points']]
rms = (sum(r * r for r in res) / len(res)) ** 0.5
close(rms, store['residual_rms_mg'], 0.01, 'residual rms against the stored one')
print(f'flip points: the captures\' own means; the curves pass through them; residuals {rms:.3f} mg rms as stored')

# The budget: the article's Table 1, and a 99 % bound below its 1.28° worst case.
t1 = rep['budget']['table1']
close(t1[0]['total_mg'], 129.0, 1e-9, 'Table 1 before')
close(t1[1]['total_mg'], 22.4, 1e-9, 'Table 1 after')
close(t1[0]['worst_case_deg'], 7.41, 0.005, 'Table 1 before, degrees')
close(t1[1]['worst_case_deg'], 1.28, 0.005, 'Table 1 after, degrees')
assert '129.0 mg' in page and '22.4 mg' in page and '7.41°' in page and '1.28°' in page
acc = rep['budget']['accuracy']
assert 0.05 < acc['pitch_deg'] < 1.21 and 0.05 < acc['roll_deg'] < 1.21, acc
# The bound is the terms' own 99 % quantile: no more than a Gaussian's 2.576 σ
# (uniform terms have lighter tails), no less than a single uniform term's 0.99·√3 σ.
assert acc['coverage'] == 0.99, acc['coverage']
assert 0.99 * 3 ** 0.5 <= acc['coverage_factor'] <= 2.576, acc['coverage_factor']
assert all(t['sensitivity_mg'] == 0 and t['initial_offset_mg'] == 0 and t['nonlinearity_mg'] == 0
           for t in acc['terms']), 'a six-position + linearity calibration removes these terms'
print(f'budget: Table 1 129 mg → 22.4 mg; this calibration ±{acc["pitch_deg"]:.3f}° pitch')

# The errors: tiltctl replay of the same captures, against their true angles.
errs_p, errs_r, accs = [], [], []
for k in (1, 2, 3, 4):
    path = f'{DIR}/known_{k}.csv'
    meta, _ = read_capture(path)
    out = subprocess.run([TILTCTL, 'replay', path, '-c', DIR + '/cal.json'], check=True,
                         capture_output=True, text=True).stdout
    for r in csv.DictReader(out.splitlines()):
        if r['stationary'] == '1':
            errs_p.append(float(r['pitch_deg']) - float(meta['pitch_deg']))
            errs_r.append(float(r['roll_deg']) - float(meta['roll_deg']))
            accs.append(float(r['accuracy_deg']))
e = rep['errors']
assert e['readings'] == len(accs) and len(accs) > 100, (e['readings'], len(accs))
assert sum(e['pitch_counts']) == len(accs) and sum(e['roll_counts']) == len(accs)
close(e['accuracy_median_deg'], statistics.median(accs), 1e-4, 'median Accuracy')
close(e['accuracy_max_deg'], max(accs), 1e-4, 'largest Accuracy')
close(e['error_max_abs_deg'], max(map(abs, errs_p + errs_r)), 2e-5, 'largest error')
within = sum(abs(x) <= a for x, a in zip(errs_p, accs)) / len(accs)
close(e['pitch_within_accuracy'], within, 2.0 / len(accs), 'pitch coverage')
assert within >= 0.99, within
# The histogram: each replay error in its bin (an error on a bin edge may fall
# either side after replay's 5-decimal rounding).
w, c0 = e['bin_width_deg'], e['bin_centres_deg'][0] - e['bin_width_deg'] / 2
mine = [0] * len(e['pitch_counts'])
for x in errs_p:
    mine[min(max(int((x - c0) // w), 0), len(mine) - 1)] += 1
assert sum(abs(a - b) for a, b in zip(mine, e['pitch_counts'])) <= 2, (mine, e['pitch_counts'])
print(f'errors: {len(accs)} readings as tiltctl replay gives them, {100 * within:.1f} % within the Accuracy')

# Self-contained: the library inlined, nothing to fetch.
assert 'Chart.js v3.9.1' in page
assert not re.search(r'<(script|img|iframe)[^>]*\ssrc=|<link\b', page, re.I), 'the page loads something'
print('self-contained: Chart.js inlined, no src= or <link>')

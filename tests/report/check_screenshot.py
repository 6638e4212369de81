#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# A rendered report's screenshot, judged plot by plot: the data area of each plot
# (located by the page itself in the serialized DOM, title, legend and axes left
# out) must be far from blank and hold each of its datasets' colours — so a plot
# that drew nothing, or drew only some of its datasets, fails.
#   check_screenshot.py SCREENSHOT.png DOM.html [--copy SMALL.png]
import html
import json
import re
import sys

from PIL import Image

# The datasets' colours, as the report's script draws them (report_page.cpp).
COLOUR = {'x': (0x1f, 0x77, 0xb4), 'y': (0xd6, 0x27, 0x28), 'z': (0x2c, 0xa0, 0x2c),
          'pitch': (0x94, 0x67, 0xbd), 'roll': (0xff, 0x7f, 0x0e),
          # The measured points' outline (black): nothing else inside these data
          # areas is that dark, so a plot whose points were not drawn fails even
          # where the fitted curve has their colour.
          'points': (0, 0, 0)}
# Each plot of a report of a 3-axis part with calibration captures and replays.
PLOTS = {'plot-offset-x': ['x', 'points'], 'plot-offset-y': ['y', 'points'],
         'plot-offset-z': ['z', 'points'], 'plot-gain': ['x', 'y', 'z', 'points'],
         'plot-linearity': ['x', 'y', 'z', 'points'],
         'plot-budget': ['x', 'y', 'z'], 'plot-errors': ['pitch', 'roll']}
MIN_INKED = 0.01      # share of the data area that is not background
MIN_COLOUR_PIXELS = {'points': 25}  # a 1 px outline; the default below for strokes and bars
MIN_STROKE_PIXELS = 150
TOLERANCE = 24        # per channel: anti-aliased edges fall outside, the strokes' cores inside
DARK = 100            # every channel at most this: the points' outline



def matches(pixel, dataset):
    if dataset == 'points':  # a thin dark outline, anti-aliased over its fill
        return max(pixel) <= DARK
    return all(abs(a - b) <= TOLERANCE for a, b in zip(pixel, COLOUR[dataset]))


shot_path, dom_path = sys.argv[1], sys.argv[2]
dom = open(dom_path, encoding='utf-8').read()
m = re.search(r'data-layout="([^"]*)"', dom)
assert m, 'the page recorded no layout: its script did not run'
layout = json.loads(html.unescape(m.group(1)))
img = Image.open(shot_path).convert('RGB')
print(f'screenshot {img.width}x{img.height}')

failures = 0
for plot, datasets in PLOTS.items():
    if plot not in layout:
        print(f'FAIL: {plot}: not on the page')
        failures += 1
        continue
    left, top, width, height = (round(v) for v in layout[plot])
    if width < 200 or height < 100 or left + width > img.width or top + height > img.height:
        print(f'FAIL: {plot}: data area {width}x{height} at {left},{top} is not inside the screenshot')
        failures += 1
        continue
    pixels = list(img.crop((left, top, left + width, top + height)).getdata())
    inked = sum(1 for p in pixels if min(p) < 235) / len(pixels)
    counts = {d: sum(1 for p in pixels if matches(p, d)) for d in datasets}
    bad = inked < MIN_INKED or any(n < MIN_COLOUR_PIXELS.get(d, MIN_STROKE_PIXELS) for d, n in counts.items())
    failures += bad
    print(f'{"FAIL" if bad else "ok"}: {plot}: {width}x{height} at {left},{top}: '
          f'{100 * inked:.1f} % inked; ' + ', '.join(f'{d} {n} px' for d, n in counts.items()))

if '--copy' in sys.argv:
    out = sys.argv[sys.argv.index('--copy') + 1]
    small = img.resize((img.width // 2, img.height // 2), Image.LANCZOS)
    small.quantize(colors=64, method=Image.MEDIANCUT).save(out, optimize=True)
    print(f'copy: {out} {small.width}x{small.height}')

print('PASS: every plot drew its datasets' if failures == 0 else f'FAILED: {failures} plots')
sys.exit(1 if failures else 0)

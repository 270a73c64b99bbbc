#!/usr/bin/env python3
"""Minimal SVG line plots from rcfsim CSV output (Python standard library only).

Shared by the plot scripts of the test decks (netlists/battery/plot.py) and of the
validation (docs/validation/plot_bus.py).
"""

import csv
import math
import sys

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    cols = {h: [] for h in head}
    for r in rows[1:]:
        for h, v in zip(head, r):
            cols[h].append(float(v))
    return cols


def nice_ticks(lo, hi, n=5):
    if hi <= lo:
        hi = lo + 1.0
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=10 * mag)
    t = math.ceil(lo / step) * step
    ticks = []
    while t <= hi + 1e-9 * step:
        ticks.append(t)
        t += step
    return ticks


def fmt(v):
    return f"{v:.6g}"


def svg(path, title, panels, xlabel, width=720, panel_h=210):
    """panels: list of (ylabel, [(label, xs, ys, style)][, xlabel]), style 'line' or 'dot'.

    Each panel takes its own x range; a panel with its own xlabel gets it below its axis."""
    left, right, top, gap = 70, 20, 40, 45
    height = top + len(panels) * (panel_h + gap)
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'font-family="sans-serif" font-size="11">',
        f'<rect width="{width}" height="{height}" fill="white"/>',
        f'<text x="{width / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>',
    ]
    for k, panel in enumerate(panels):
        ylabel, series = panel[0], panel[1]
        y0 = top + k * (panel_h + gap)
        xs_all = [x for _, xs, _, _ in series for x in xs]
        ys_all = [y for _, _, ys, _ in series for y in ys if math.isfinite(y)]
        xlo, xhi = min(xs_all), max(xs_all)
        ylo, yhi = min(ys_all), max(ys_all)
        pad = 0.05 * (yhi - ylo) if yhi > ylo else max(abs(yhi), 1.0) * 0.05
        ylo, yhi = ylo - pad, yhi + pad
        if xhi <= xlo:
            xhi = xlo + 1.0
        w = width - left - right

        def px(x):
            return left + (x - xlo) / (xhi - xlo) * w

        def py(y):
            return y0 + panel_h - (y - ylo) / (yhi - ylo) * panel_h

        out.append(f'<rect x="{left}" y="{y0}" width="{w}" height="{panel_h}" fill="none" stroke="black"/>')
        for t in nice_ticks(ylo, yhi):
            out.append(f'<line x1="{left}" x2="{left + w}" y1="{py(t):.1f}" y2="{py(t):.1f}" stroke="#ddd"/>')
            out.append(f'<text x="{left - 4}" y="{py(t) + 4:.1f}" text-anchor="end">{fmt(t)}</text>')
        for t in nice_ticks(xlo, xhi, 8):
            out.append(f'<line y1="{y0}" y2="{y0 + panel_h}" x1="{px(t):.1f}" x2="{px(t):.1f}" stroke="#eee"/>')
            out.append(f'<text x="{px(t):.1f}" y="{y0 + panel_h + 14}" text-anchor="middle">{fmt(t)}</text>')
        out.append(
            f'<text transform="translate(14,{y0 + panel_h / 2}) rotate(-90)" text-anchor="middle">{ylabel}</text>'
        )
        if len(panel) == 3:
            out.append(f'<text x="{left + w / 2}" y="{y0 + panel_h + 28}" text-anchor="middle">{panel[2]}</text>')
        for j, (label, xs, ys, style) in enumerate(series):
            c = COLOURS[j % len(COLOURS)]
            stride = max(1, len(xs) // 1500)
            pts = [(px(x), py(y)) for x, y in list(zip(xs, ys))[::stride] if math.isfinite(y)]
            if style == "dot":
                for a, b in pts:
                    out.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="3" fill="{c}"/>')
            else:
                d = " ".join(f"{a:.1f},{b:.1f}" for a, b in pts)
                out.append(f'<polyline points="{d}" fill="none" stroke="{c}" stroke-width="1.5"/>')
            out.append(f'<text x="{left + 8}" y="{y0 + 14 + 13 * j}" fill="{c}">{label}</text>')
    out.append(f'<text x="{left + (width - left - right) / 2}" y="{height - 8}" text-anchor="middle">{xlabel}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")



#!/usr/bin/env python3
"""Plots and derived numbers for the battery test decks (Python standard library only).

    python3 netlists/battery/plot.py DECK CSV [SVG]

DECK is one of cc_discharge_46ah, cc_cv_charge, ocv_test, pulse_test, internal_resistance;
CSV the output of `rcfsim run netlists/battery/DECK.cir -o CSV`; the SVG defaults to CSV with
the extension .svg. The derived numbers (capacity delivered, handover, OCV points, time
constant, internal resistance) are printed.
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


def cc_discharge_46ah(d, out):
    t = [x / 3600 for x in d["time"]]
    soc = d["abat.soc"]
    k = next((j for j, s in enumerate(soc) if s <= 0.0), len(soc) - 1)
    print(f"SOC reaches {soc[k]:.4f} at {t[k]:.3f} h: {6 * t[k]:.2f} Ah delivered at 6 A")
    print(f"terminal voltage {d['v(p)'][0]:.3f} V at the start, {d['v(p)'][k]:.3f} V at empty")
    svg(
        out,
        "Hawker Genesis 12 V 46 Ah, 6 A discharge at 25 °C (thesis fig. 8-2)",
        [
            ("voltage (V)", [("terminal v(p)", t, d["v(p)"], "line"), ("OCV", t, d["abat.ocv"], "line")]),
            ("SOC", [("soc", t, soc, "line")]),
            ("temperature (K)", [("cell temperature", t, d["abat.temperature"], "line")]),
        ],
        "time (h)",
    )


def cc_cv_charge(d, out):
    d = {k: v[1:] for k, v in d.items()}  # the UIC start row has no current yet
    t = [x / 3600 for x in d["time"]]
    i = d["abat.current"]
    k = max(j for j, x in enumerate(i) if abs(x + 30) < 1e-6)
    print(f"CC 30 A until {t[k]:.3f} h (SOC {d['abat.soc'][k]:.3f}), then CV at {d['v(vset)'][-1]:.3f} V")
    print(f"final: current {-i[-1]:.3f} A, SOC {d['abat.soc'][-1]:.4f}")
    svg(
        out,
        "Hawker Genesis 12 V 46 Ah, 30 A CC then CV charge (thesis fig. 8-1)",
        [
            ("voltage (V)", [("terminal v(p)", t, d["v(p)"], "line"), ("OCV", t, d["abat.ocv"], "line")]),
            ("charge current (A)", [("current into p", t, [-x for x in i], "line")]),
            ("SOC", [("soc", t, d["abat.soc"], "line")]),
        ],
        "time (h)",
    )


def ocv_test(d, out):
    t, i, v = d["time"], d["abat.current"], d["v(p)"]
    # The end of every rest: the last zero-current sample before a pulse, and the last sample.
    ends = [j for j in range(len(t) - 1) if i[j] == 0.0 and i[j + 1] > 0.0] + [len(t) - 1]
    soc = [d["abat.soc"][j] for j in ends]
    ocv = [v[j] for j in ends]
    print("soc, measured OCV (V), table OCV (V)")
    for j, s, o in zip(ends, soc, ocv):
        print(f"{s:.3f}, {o:.4f}, {d['abat.ocv'][j]:.4f}")
    th = [x / 3600 for x in t]
    svg(
        out,
        "Saft 6 Ah Li-ion cell: OCV test, 1 A pulses with 30 min rests (thesis figs. 5-7, 5-8)",
        [
            ("voltage (V)", [("terminal v(p)", th, v, "line"), ("rest ends", [th[j] for j in ends], ocv, "dot")]),
            ("current (A)", [("discharge current", th, i, "line")], "time (h)"),
            ("OCV (V)", [("measured at the rest ends", soc, ocv, "dot")], "SOC"),
        ],
        "",
    )


def pulse_test(d, out):
    t, v = d["time"], d["v(p)"]
    ks = max(j for j, x in enumerate(t) if x <= 60.0 + 1e-9)
    # Remove the slow OCV drift: a straight line through the last quarter of the run.
    tail = [j for j in range(len(t)) if t[j] >= t[-1] - (t[-1] - 60) / 4]
    tm = sum(t[j] for j in tail) / len(tail)
    vm = sum(v[j] for j in tail) / len(tail)
    slope = sum((t[j] - tm) * (v[j] - vm) for j in tail) / sum((t[j] - tm) ** 2 for j in tail)
    resid = [v[j] - (vm + slope * (t[j] - tm)) for j in range(len(t))]
    r0 = resid[ks + 1]
    k63 = next(j for j in range(ks + 1, len(t)) if abs(resid[j]) <= abs(r0) * math.exp(-1))
    tau = t[k63] - t[ks + 1] + (t[ks + 1] - 60.0)
    print(f"voltage {v[ks]:.4f} V before the switch, {v[ks + 1]:.4f} V just after")
    print(f"RC transient: amplitude {1e3 * r0:.2f} mV, time constant {tau:.1f} s (63 % point, drift removed)")
    svg(
        out,
        "Saft 6 Ah Li-ion cell: load step R1+R2 → R1 (thesis figs. 5-12, 5-13)",
        [
            ("voltage (V)", [("terminal v(p)", t, v, "line")]),
            ("current (A)", [("current", t, d["abat.current"], "line")]),
            ("RC voltage (V)", [("v1", t, d["abat.v1"], "line")]),
        ],
        "time (s)",
    )


def internal_resistance(d, out, rload=1.0):
    t = d["time"]
    kb = max(j for j, x in enumerate(t) if x <= 10.0 - 1e-9)
    ka = kb + 2
    socs, rints = [], []
    print("soc, Voc (V), Vb (V), Rint = Rload (Voc - Vb)/Vb (Ohm)")
    for s in (20, 40, 60, 80, 100):
        voc, vb = d[f"v(p{s})"][kb], d[f"v(p{s})"][ka]
        r = rload * (voc - vb) / vb
        socs.append(s / 100)
        rints.append(r)
        print(f"{s / 100:.1f}, {voc:.4f}, {vb:.4f}, {r:.5f}")
    svg(
        out,
        "Saft Li-ion 3-cell module: internal resistance by eq. 5-13 (thesis figs. 5-9, 5-10)",
        [
            ("voltage (V)", [(f"soc {s}%", t, d[f"v(p{s})"], "line") for s in (20, 40, 60, 80, 100)], "time (s)"),
            ("Rint (Ohm)", [("eq. 5-13", socs, rints, "dot")], "SOC"),
        ],
        "",
    )


DECKS = {
    "cc_discharge_46ah": cc_discharge_46ah,
    "cc_cv_charge": cc_cv_charge,
    "ocv_test": ocv_test,
    "pulse_test": pulse_test,
    "internal_resistance": internal_resistance,
}

if __name__ == "__main__":
    if len(sys.argv) not in (3, 4) or sys.argv[1] not in DECKS:
        sys.exit(__doc__)
    csv_path = sys.argv[2]
    svg_path = sys.argv[3] if len(sys.argv) == 4 else csv_path.rsplit(".", 1)[0] + ".svg"
    DECKS[sys.argv[1]](read(csv_path), svg_path)
    print(f"wrote {svg_path}")

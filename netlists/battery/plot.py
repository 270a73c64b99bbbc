#!/usr/bin/env python3
"""Plots and derived numbers for the battery test decks (Python standard library only).

    python3 netlists/battery/plot.py DECK CSV [SVG]

DECK is one of cc_discharge_46ah, cc_cv_charge, ocv_test, pulse_test, internal_resistance;
CSV the output of `rcfsim run netlists/battery/DECK.cir -o CSV`; the SVG defaults to CSV with
the extension .svg. The derived numbers (capacity delivered, handover, OCV points, time
constant, internal resistance) are printed.
"""

import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from svgplot import COLOURS, fmt, nice_ticks, read, svg  # noqa: E402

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

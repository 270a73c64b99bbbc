#!/usr/bin/env python3
"""Run the 27-case design study of the bus and plot it (Python standard library only).

    cargo build --release && python3 docs/validation/bus_study.py [OUTDIR]

Runs netlists/bus/study_battery_ems_generator.cir (battery strings np x SOC gain k_soc x
generator efficiency gen_eta, .step on the unchanged flagship powertrain) on every core, reads
its results table, prints it as Markdown and writes OUTDIR/bus_study.svg (default
docs/validation/img): km/L, end SOC and battery RMS current against the generator's efficiency,
one line per battery size and SOC gain.
"""

import csv
import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from svgplot import svg  # noqa: E402

RCFSIM = os.environ.get("RCFSIM", os.path.join(ROOT, "target", "release", "rcfsim"))
DECK = os.path.join(ROOT, "netlists", "bus", "study_battery_ems_generator.cir")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "validation", "img")
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([RCFSIM, "run", DECK, "-o", os.path.join(tmp, "study.csv"), "--quiet"], check=True)
        rows = list(csv.DictReader(open(os.path.join(tmp, "study.results.csv"))))
    print("| np | k_soc (kW/unit) | generator η | km/L | SOC end | battery RMS current (A) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['np']} | {float(r['k_soc']) / 1e3:.0f} | {r['gen_eta']} | {float(r['km_per_l']):.3f} | "
              f"{float(r['soc_end']):.4f} | {float(r['i_bat_rms']):.1f} |")
    groups = {}
    for r in rows:
        groups.setdefault((r["np"], r["k_soc"]), []).append(r)
    panels = []
    for key, label in [("km_per_l", "km/L"), ("soc_end", "SOC at the end"), ("i_bat_rms", "battery RMS current (A)")]:
        lines = []
        for (np_, k), rs in groups.items():
            lines.append((f"np={np_}, k_soc={float(k) / 1e3:.0f} kW", [float(r["gen_eta"]) for r in rs],
                          [float(r[key]) for r in rs], "line"))
        panels.append((label, lines))
    svg(os.path.join(out, "bus_study.svg"), "Bus on CBD14: battery strings × SOC gain × generator efficiency",
        panels, "generator efficiency")
    print(f"\nplot in {out}/bus_study.svg")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Reproduce the thesis's bus results (chapter 8) and write the plots (Python standard library only).

    cargo build --release && python3 docs/validation/bus_validation.py [OUTDIR]

Runs target/release/rcfsim on
  - netlists/series_hybrid_bus.cir (CBD14: fuel economy, SOC, powers; thesis figs 8-6 to 8-10),
  - netlists/bus/acceleration.cir (fig 8-3),
  - netlists/vehicle/slip_test.cir (figs 8-4, 8-5),
  - variants of netlists/bus/powertrain.inc, one documented assumption changed at a time
    (the sensitivity table),
prints the results as Markdown tables and writes SVG plots to OUTDIR (default docs/validation/img).
"""

import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from svgplot import read, svg  # noqa: E402

RCFSIM = os.environ.get("RCFSIM", os.path.join(ROOT, "target", "release", "rcfsim"))
MEASURED = 1.91  # km/L, New Flyer D40LF on CBD (thesis table 8-2)
THESIS = 2.04  # km/L, the thesis's own simulation


def run(deck, out, energy=False, params=()):
    cmd = [RCFSIM, "run", deck, "-o", out, "--quiet"] + [a for p in params for a in ("-p", p)]
    if energy:
        cmd += ["--format", "json", "--energy"]
    subprocess.run(cmd, check=True)


def economy(csv):
    d = read(csv)
    dist, fuel = d["veh.distance"][-1], d["eng.fuel"][-1]
    soc = d["bat.soc"]
    return d, dist / 1000 / fuel, dist, fuel, soc[-1], min(soc), max(soc)


# One documented assumption changed at a time, on the unchanged deck: (label, -p overrides of the
# .params at the top of netlists/bus/powertrain.inc, or text substitutions for the two structural
# changes that no parameter expresses).
VARIANTS = [
    ("as documented", [], []),
    ("battery 168s3p (18 Ah) instead of 168s5p", ["np=3"], []),
    ("battery 168s8p (48 Ah)", ["np=8"], []),
    ("SOC gain k_soc 250 kW per unit (half)", ["k_soc=250e3"], []),
    ("SOC gain k_soc 1 MW per unit (double)", ["k_soc=1e6"], []),
    ("generator η 0.95 (no rectifier loss)", ["gen_eta=0.95"], []),
    ("generator η 0.90", ["gen_eta=0.90"], []),
    ("gearbox η 0.95 instead of 0.9", ["gear_eta=0.95"], []),
    ("motor: constant η 0.9 instead of the scaled MC_AC75 map (a variant deck)", [],
     [('map="../data/motor_map_MC_AC75.csv"\n+ spd_scale=1.52 trq_scale=1.6228', "eta=0.9")]),
    ("engine torque lag 0.5 s instead of 1.5 s", ["eng_lag=0.5"], []),
    ("engine on above 20 kW (p_on) instead of 5 kW", ["p_on=20e3", "p_off=10e3"], []),
    ("auxiliary load 10 kW (a variant deck)", [], [("Aptr dc dcm dcm 0 ptrac power_sensor",
                                                    "Aptr dc dcm dcm 0 ptrac power_sensor\nRaux dc 0 37.6"),
                                                   ("p_off={p_off}", "p_off={p_off} p_aux=10e3")]),
]


def variant_deck(tmp, k, subs):
    inc = open(os.path.join(ROOT, "netlists", "bus", "powertrain.inc")).read()
    data = os.path.join(ROOT, "netlists", "data") + "/"
    for old, new in subs:
        if old not in inc:
            raise SystemExit(f"variant {k}: '{old}' not in powertrain.inc")
        inc = inc.replace(old, new)
    inc = inc.replace('"../data/', '"' + data)
    inc_path = os.path.join(tmp, f"powertrain_{k}.inc")
    open(inc_path, "w").write(inc)
    main = open(os.path.join(ROOT, "netlists", "series_hybrid_bus.cir")).read()
    main = main.replace('"data/', '"' + data).replace(".include bus/powertrain.inc", f".include {inc_path}")
    deck = os.path.join(tmp, f"bus_{k}.cir")
    open(deck, "w").write(main)
    return deck


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "validation", "img")
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        # The flagship.
        csv = os.path.join(tmp, "bus.csv")
        run(os.path.join(ROOT, "netlists", "series_hybrid_bus.cir"), csv)
        d, kml, dist, fuel, soc_end, soc_lo, soc_hi = economy(csv)
        t = d["time"]
        print("| result | rcfsim | reference |\n| --- | --- | --- |")
        print(f"| CBD14 fuel economy | {kml:.3f} km/L | measured {MEASURED} km/L ({100 * (kml / MEASURED - 1):+.1f} %); "
              f"thesis simulation {THESIS} km/L |")
        print(f"| distance driven, fuel | {dist / 1000:.3f} km, {fuel:.3f} L | |")
        print(f"| SOC start → end (min … max) | 0.650 → {soc_end:.4f} ({soc_lo:.4f} … {soc_hi:.4f}) | held near 0.65 |")
        eff = [e for e, p in zip(d["eng.efficiency"], d["eng.power"]) if p > 1e3]
        fuel_energy = sum(0.5 * (a + b) * (t2 - t1) for a, b, t1, t2 in
                          zip(d["eng.fuel_power"], d["eng.fuel_power"][1:], t, t[1:]))
        work = sum(0.5 * (a + b) * (t2 - t1) for a, b, t1, t2 in zip(d["eng.power"], d["eng.power"][1:], t, t[1:]))
        print(f"| engine average efficiency (work/fuel) | {work / fuel_energy:.3f} | |")
        print(f"| engine efficiency while delivering (median) | {sorted(eff)[len(eff) // 2]:.3f} | |")
        # Energy ledger.
        js = os.path.join(tmp, "bus.json")
        run(os.path.join(ROOT, "netlists", "series_hybrid_bus.cir"), js, energy=True)
        import json
        meta = json.load(open(js))["meta"]["energy"]
        print(f"| energy balance closure | {meta['closure_error']:.1e} | ≤ 5e-3 (issue) |")
        print()
        print("| component | type | supplied (kJ) | dissipated (kJ) | Δ stored (kJ) |\n| --- | --- | --- | --- | --- |")
        for c in meta["components"]:
            print(f"| {c['component']} | {c['type']} | {c['supplied_j'] / 1e3:.1f} | {c['dissipated_j'] / 1e3:.1f} | "
                  f"{(c['stored_j'] - c['stored_start_j']) / 1e3:.1f} |")
        print()
        # Plots of the cycle (thesis figs 8-6 to 8-10).
        svg(os.path.join(out, "bus_speed.svg"), "Bus speed on CBD14 (thesis fig. 8-6)",
            [("speed (m/s)", [("cycle", t, d["v(vref)"], "line"), ("bus", t, d["veh.speed"], "line")])], "time (s)")
        svg(os.path.join(out, "bus_engine_generator.svg"), "Engine and generator (thesis fig. 8-7)",
            [("power (kW)", [("engine", t, [p / 1e3 for p in d["eng.power"]], "line"),
                             ("generator (electrical)", t, [p / 1e3 for p in d["gen.p_elec"]], "line")]),
             ("engine speed (rpm)", [("speed", t, [w * 30 / 3.141592653589793 for w in d["eng.speed"]], "line")])],
            "time (s)")
        svg(os.path.join(out, "bus_motor.svg"), "Traction motor (thesis fig. 8-8)",
            [("torque (N·m)", [("torque", t, d["mot.torque"], "line")]),
             ("speed (rad/s)", [("speed", t, d["mot.w"], "line")]),
             ("electrical power (kW)", [("power", t, [p / 1e3 for p in d["mot.p_elec"]], "line")])], "time (s)")
        svg(os.path.join(out, "bus_soc.svg"), "Powers and battery SOC (thesis fig. 8-9)",
            [("power (kW)", [("engine", t, [p / 1e3 for p in d["eng.power"]], "line"),
                             ("traction (motor electrical)", t, [p / 1e3 for p in d["mot.p_elec"]], "line")]),
             ("SOC", [("soc", t, d["bat.soc"], "line")])], "time (s)")
        svg(os.path.join(out, "bus_fuel.svg"), "Fuel power, fuel and engine efficiency (thesis fig. 8-10)",
            [("fuel power (kW)", [("fuel power", t, [p / 1e3 for p in d["eng.fuel_power"]], "line")]),
             ("fuel (L)", [("cumulative", t, d["eng.fuel"], "line")]),
             ("efficiency", [("engine", t, d["eng.efficiency"], "line")])], "time (s)")
        # Acceleration (fig 8-3).
        acc = os.path.join(tmp, "acc.csv")
        run(os.path.join(ROOT, "netlists", "bus", "acceleration.cir"), acc)
        a = read(acc)
        ta = a["time"]
        k = next(i for i, v in enumerate(a["veh.speed"]) if v >= 0.95 * 8.889)
        print(f"Acceleration: 0 to 95 % of 32 km/h in {ta[k] - 1.0:.2f} s; motor at its power limit from "
              f"{next(w for w, tq, tt in zip(a['mot.w'], a['mot.torque'], ta) if tt > 3 and tq < 439):.0f} rad/s.")
        svg(os.path.join(out, "bus_acceleration.svg"), "Acceleration to 32 km/h (thesis fig. 8-3)",
            [("speed (km/h)", [("bus", ta, [v * 3.6 for v in a["veh.speed"]], "line")]),
             ("motor torque (N·m)", [("torque", ta, a["mot.torque"], "line")]),
             ("motor power (kW)", [("electrical", ta, [p / 1e3 for p in a["mot.p_elec"]], "line")])], "time (s)")
        # Slip (figs 8-4, 8-5).
        slip = os.path.join(tmp, "slip.csv")
        run(os.path.join(ROOT, "netlists", "vehicle", "slip_test.cir"), slip)
        s = read(slip)
        ts = s["time"]
        print(f"Slip: 7,000 N·m per tyre ends at slip {s['awh7.slip'][-1]:.3f}; "
              f"15,000 N·m at slip {s['awh15.slip'][-1]:.3f} (spinning).")
        svg(os.path.join(out, "bus_slip.svg"), "Wheel speed and translated vehicle speed (thesis figs 8-4, 8-5)",
            [("7,000 N·m per tyre (m/s)", [("wheel r·ω", ts, s["awh7.v_wheel"], "line"),
                                           ("vehicle", ts, s["aveh7.speed"], "line")]),
             ("15,000 N·m per tyre (m/s)", [("wheel r·ω", ts, s["awh15.v_wheel"], "line"),
                                            ("vehicle", ts, s["aveh15.speed"], "line")]),
             ("slip", [("7,000", ts, s["awh7.slip"], "line"), ("15,000", ts, s["awh15.slip"], "line")])],
            "time (s)")
        # Sensitivity.
        print()
        print("| assumption changed | km/L | against 1.91 | SOC end |\n| --- | --- | --- | --- |")
        flagship = os.path.join(ROOT, "netlists", "series_hybrid_bus.cir")
        for k, (label, params, subs) in enumerate(VARIANTS):
            deck = variant_deck(tmp, k, subs) if subs else flagship
            c = os.path.join(tmp, f"v{k}.csv")
            run(deck, c, params=params)
            _, kv, _, _, se, _, _ = economy(c)
            print(f"| {label} | {kv:.3f} | {100 * (kv / MEASURED - 1):+.1f} % | {se:.4f} |")
    print(f"\nplots in {out}")


if __name__ == "__main__":
    main()

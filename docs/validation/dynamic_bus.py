#!/usr/bin/env python3
"""The series hybrid bus with dynamic machines and power electronics against the map-based flagship.

    cargo build --release && target/venv/bin/python docs/validation/dynamic_bus.py [OUTDIR]

Runs netlists/bus/series_hybrid_bus_dynamic.cir and netlists/series_hybrid_bus.cir on CBD14 with
the energy ledger (JSON output), then the dynamic deck's first acceleration again with a 50 us
output grid for the phase currents. Prints the Markdown tables of docs/validation/dynamic-bus.md
(headline numbers, the ledger's loss split, the DC link) and writes to OUTDIR (default
docs/validation/img):

- dynamic_bus_cycle.png: the thesis's figs. 8-6 to 8-10 for both buses (speed against the
  reference, engine and generator power, motor torque and speed, SOC, fuel);
- dynamic_bus_electrical.png: the DC-link voltage, the battery current and the converter's duty,
  the inverters' losses;
- dynamic_bus_phase_currents.png: the motor's phase currents through the first acceleration,
  rebuilt from its dq currents and the electrical angle pp*integral(w dt), with the switching
  ripple the averaged model leaves out estimated at the peak-power instant (see `ripple`).
"""

import json
import math
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
RCFSIM = os.environ.get("RCFSIM", os.path.join(ROOT, "target", "release", "rcfsim"))
DYNAMIC = os.path.join(ROOT, "netlists", "bus", "series_hybrid_bus_dynamic.cir")
FLAGSHIP = os.path.join(ROOT, "netlists", "series_hybrid_bus.cir")
# The dynamic deck's values the ripple estimate needs (powertrain_dynamic.inc).
PP, C_LINK, FSW, V_LINK = 4, 2e-3, 10e3, 750.0
# The engine's fuel (its defaults: LHV J/g, density g/L).
LHV, DENSITY = 43000.0, 850.0


def run(deck, out, *args):
    """Run a deck to JSON; (columns as arrays, measures, ledger)."""
    subprocess.run([RCFSIM, "run", deck, "--format", "json", "--energy", "-o", out, *args], check=True,
                   capture_output=True, text=True)
    with open(out) as f:
        d = json.load(f)
    rows = np.array(d["rows"], dtype=float)
    cols = {c: rows[:, k] for k, c in enumerate(d["columns"])}
    return cols, d["meta"].get("measures", {}), d["meta"]["energy"]


def losses(ledger):
    """Dissipated energy per component (kJ), by component name."""
    return {c["component"]: c["dissipated_j"] / 1e3 for c in ledger["components"]}


def ripple(vd, vq, i_d, i_q, vdc, n=400_000):
    """The switching ripple of the DC link at one operating point, which the averaged inverter does
    not resolve: a carrier-level rebuild over one electrical period (one operating point held),
    space-vector duties (sine references plus the min-max zero sequence, as the inverter's
    v_dc/sqrt(3) limit assumes), a 10 kHz triangle carrier, the DC current sum(s_k*i_k). The
    capacitor takes its deviation from the mean (the converter supplies the mean); returns the
    capacitor's RMS current and its peak-to-peak voltage ripple over one carrier period's worst."""
    v, phi_v = math.hypot(vd, vq), math.atan2(vq, vd)
    i, phi_i = math.hypot(i_d, i_q), math.atan2(i_q, i_d)
    # Any electrical frequency well below fsw: the ripple per carrier period depends on the angle.
    f_e = FSW / 200.0
    t = np.linspace(0.0, 1.0 / f_e, n, endpoint=False)
    th = 2 * math.pi * f_e * t
    shifts = [0.0, -2 * math.pi / 3, 2 * math.pi / 3]
    va = [v * np.cos(th + phi_v + s) for s in shifts]
    ia = [i * np.cos(th + phi_i + s) for s in shifts]
    v0 = -(np.maximum.reduce(va) + np.minimum.reduce(va)) / 2
    carrier = np.abs(((t * FSW) % 1.0) * 2 - 1)  # triangle 1 -> 0 -> 1
    idc = sum(np.where(0.5 + (vk + v0) / vdc > carrier, 1.0, 0.0) * ik for vk, ik in zip(va, ia))
    ic = idc - idc.mean()
    dt = t[1] - t[0]
    q = np.cumsum(ic) * dt
    # Peak-to-peak within each carrier period (the slow part of q over the electrical period is
    # the averaged model's, not switching ripple).
    per = int(round(n * f_e / FSW))
    qs = q[: (n // per) * per].reshape(-1, per)
    dv = (qs.max(axis=1) - qs.min(axis=1)).max() / C_LINK
    return math.sqrt(np.mean(ic**2)), dv


def main():
    outdir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "docs", "validation", "img")
    os.makedirs(outdir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        dyn, m_dyn, e_dyn = run(DYNAMIC, os.path.join(tmp, "dyn.json"))
        fl, m_fl, e_fl = run(FLAGSHIP, os.path.join(tmp, "flag.json"))
        # The first acceleration on a 50 us output grid (the steps are the deck's own).
        acc, _, _ = run(DYNAMIC, os.path.join(tmp, "acc.json"), "--step", "50u", "--stop", "20")

    print("| | map-based flagship | dynamic |\n| --- | --- | --- |")
    for key, what, fmt in [("km_per_l", "km/L", "{:.4f}"), ("l_per_100km", "L/100 km", "{:.2f}"),
                           ("distance", "distance (m)", "{:.1f}"), ("fuel_l", "fuel (L)", "{:.4f}"),
                           ("e_bat", "battery energy out (kJ)", "{:.0f}")]:
        scale = 1e-3 if key == "e_bat" else 1.0
        print(f"| {what} | {fmt.format(m_fl[key] * scale)} | {fmt.format(m_dyn[key] * scale)} |")
    print(f"| SOC end | {fl['bat.soc'][-1]:.4f} | {dyn['bat.soc'][-1]:.4f} |")
    # SOC-corrected: the battery's net terminal energy as the fuel that made it, through the run's
    # mean engine efficiency and generator path (engine out less the generator's losses).
    corrected = []
    for m, e in [(m_fl, e_fl), (m_dyn, e_dyn)]:
        led = {c["component"]: c for c in e["components"]}
        eng_out = led["Aeng"]["supplied_j"] - led["Aeng"]["dissipated_j"]
        eta = eng_out / led["Aeng"]["supplied_j"] * (1 - led["Agen"]["dissipated_j"] / eng_out)
        fuel = m["fuel_l"] + m["e_bat"] / (eta * LHV * DENSITY)
        corrected.append((eta, m["distance"] / 1e3 / fuel))
    print(f"| engine-to-DC-link efficiency (run mean) | {corrected[0][0]:.4f} | {corrected[1][0]:.4f} |")
    print(f"| km/L, SOC-corrected | {corrected[0][1]:.4f} | {corrected[1][1]:.4f} |")
    print(f"| ledger closure | {e_fl['closure_error']:.1e} | {e_dyn['closure_error']:.1e} |")

    print("\n| component | map-based (kJ) | dynamic (kJ) |\n| --- | --- | --- |")
    lf, ld = losses(e_fl), losses(e_dyn)
    for name in sorted(set(lf) | set(ld), key=lambda n: -max(lf.get(n, 0), ld.get(n, 0))):
        a, b = lf.get(name), ld.get(name)
        print(f"| {name} | {'' if a is None else f'{a:.1f}'} | {'' if b is None else f'{b:.1f}'} |")
    print(f"| of which the motor's inverter | | {m_dyn['e_inv_mot'] / 1e3:.1f} |")
    print(f"| of which the generator's inverter | | {m_dyn['e_inv_gen'] / 1e3:.1f} |")

    k = int(np.argmax(dyn["amot.p_dc"]))
    i_rms, dv = ripple(dyn["amot.vd"][k], dyn["amot.vq"][k], dyn["amot.id"][k], dyn["amot.iq"][k], dyn["v(dc)"][k])
    print(f"\nDC link: {m_dyn['vdc_min']:.2f} .. {m_dyn['vdc_max']:.2f} V (averaged); at the motor's peak "
          f"{dyn['amot.p_dc'][k] / 1e3:.1f} kW (t = {dyn['time'][k]:.2f} s) the switching ripple: capacitor "
          f"{i_rms:.1f} A RMS, {dv:.2f} V peak-to-peak")

    # Figs. 8-6 to 8-10 for both buses.
    fig, ax = plt.subplots(5, 1, figsize=(9, 13), sharex=True)
    for c, lab, st in [(fl, "map-based", "-"), (dyn, "dynamic", "--")]:
        ax[0].plot(c["time"], c["veh.speed"], st, lw=0.8, label=f"{lab}")
        ax[1].plot(c["time"], c["eng.power"] / 1e3, st, lw=0.8, label=f"engine, {lab}")
        ax[2].plot(c["time"], c["mot.torque" if c is fl else "amot.torque"], st, lw=0.8, label=f"motor, {lab}")
        ax[3].plot(c["time"], c["bat.soc"], st, lw=0.8, label=lab)
        ax[4].plot(c["time"], c["eng.fuel"], st, lw=0.8, label=lab)
    ax[0].plot(fl["time"], fl["v(vref)"], ":", lw=0.8, color="k", label="CBD14 reference")
    ax[1].plot(dyn["time"], -dyn["agen.p_dc"] / 1e3, lw=0.6, alpha=0.6, label="generator electrical, dynamic")
    ax[1].plot(fl["time"], -fl["gen.p_elec"] / 1e3, lw=0.6, alpha=0.6, label="generator electrical, map-based")
    for a, y in zip(ax, ["speed (m/s)", "power (kW)", "torque (N m)", "SOC", "fuel (L)"]):
        a.set_ylabel(y)
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    ax[-1].set_xlabel("time (s)")
    ax[0].set_title("Series hybrid bus on CBD14: map-based machines against PMSM + FOC + averaged inverters")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "dynamic_bus_cycle.png"), dpi=110)

    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    ax[0].plot(dyn["time"], dyn["v(dc)"], lw=0.6)
    ax[0].set_ylabel("DC link (V)")
    ax[1].plot(dyn["time"], dyn["bat.current"], lw=0.6, label="battery current (A)")
    ax1 = ax[1].twinx()
    ax1.plot(dyn["time"], dyn["v(duty)"], lw=0.6, color="C1", label="converter duty")
    ax1.set_ylabel("duty")
    ax[1].set_ylabel("battery current (A)")
    ax[2].plot(dyn["time"], dyn["amot.p_inv"] / 1e3, lw=0.6, label="motor inverter")
    ax[2].plot(dyn["time"], dyn["agen.p_inv"] / 1e3, lw=0.6, label="generator inverter")
    ax[2].plot(dyn["time"], dyn["adcdc.loss"] / 1e3, lw=0.6, label="DC/DC converter")
    ax[2].set_ylabel("losses (kW)")
    ax[2].legend(fontsize=7)
    ax[-1].set_xlabel("time (s)")
    for a in ax:
        a.grid(alpha=0.3)
    ax[0].set_title("Dynamic bus on CBD14: the electrical side")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "dynamic_bus_electrical.png"), dpi=110)

    # Phase currents: theta_e = pp * integral(w dt) (trapezoids on the 50 us grid).
    t, w = acc["time"], acc["amot.w"]
    th = PP * np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))])
    i_d, i_q = acc["amot.id"], acc["amot.iq"]
    fig, ax = plt.subplots(3, 1, figsize=(9, 10))
    ax[0].plot(t, i_d, lw=0.8, label="id")
    ax[0].plot(t, i_q, lw=0.8, label="iq")
    ax[0].plot(t, np.hypot(i_d, i_q), "k", lw=0.8, label="|i_dq| (phase peak)")
    ax[0].set_title("Motor currents through the first acceleration; phase currents rebuilt from id, iq, pp*int(w dt)")
    for a, (t0, t1) in zip(ax[1:], [(4.0, 4.6), (10.0, 10.05)]):
        sel = (t >= t0) & (t <= t1)
        for k, s in enumerate([0.0, -2 * math.pi / 3, 2 * math.pi / 3]):
            a.plot(t[sel], (i_d * np.cos(th + s) - i_q * np.sin(th + s))[sel], lw=0.8, label="abc"[k])
    for a in ax:
        a.set_ylabel("current (A)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    ax[-1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "dynamic_bus_phase_currents.png"), dpi=110)


if __name__ == "__main__":
    main()

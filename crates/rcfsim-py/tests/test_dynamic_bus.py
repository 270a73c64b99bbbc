"""The series hybrid bus with dynamic machines and power electronics (issue 15, part 3;
netlists/bus/series_hybrid_bus_dynamic.cir) on CBD14, through the command line built from these
sources, against conservation of energy, against the map-based flagship it replaces the machines
of, and against the quasi-static closed form of its own traction drive.
"""

import json
import math

import numpy as np
import pytest

DYNAMIC = "netlists/bus/series_hybrid_bus_dynamic.cir"
FLAGSHIP = "netlists/series_hybrid_bus.cir"
# The traction drive's values in netlists/bus/powertrain_dynamic.inc (the motor and the
# inverter's devices), for the quasi-static closed form below.
RS, LD, LQ, PSI, PP, B = 25e-3, 0.3e-3, 0.45e-3, 0.238, 4, 0.01
VCE0, RCE, VF0, RF, FSW, E_SW, E_RR, V_REF, I_REF = 0.8, 1.5e-3, 0.9, 1.2e-3, 10e3, 0.1, 0.045, 600.0, 600.0


@pytest.fixture(scope="module")
def runs(cli, root, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("dynamic_bus")
    out = {}
    for tag, deck in [("dynamic", DYNAMIC), ("flagship", FLAGSHIP)]:
        path = tmp / f"{tag}.json"
        code, _, err = cli("run", root / deck, "--format", "json", "--energy", "-o", path)
        assert code == 0, err
        with open(path) as f:
            d = json.load(f)
        rows = np.array(d["rows"], dtype=float)
        out[tag] = ({c: rows[:, k] for k, c in enumerate(d["columns"])}, d["meta"], err)
    return out


def test_dynamic_bus_closes_its_ledger_and_holds_its_dc_link(runs):
    """The energy ledger closes to the issue's 5e-3 (fuel in; every loss, the battery, the DC
    link's capacitor and the rotors' stored energy); the converter's voltage loop (200 rad/s with
    the load current's feed-forward) holds the DC link within 1 % of its 750 V; the machines'
    design keeps both controllers off their voltage and current limits (no warning). The run
    starts from the operating point, which Newton reaches only through the limit relaxation
    (docs/formulation.md): without it the run would not start."""
    cols, meta, err = runs["dynamic"]
    closure = meta["energy"]["closure_error"]
    assert abs(closure) < 5e-3, closure
    vdc = cols["v(dc)"]
    assert np.all(np.abs(vdc / 750.0 - 1.0) < 0.01), (vdc.min(), vdc.max())
    assert "Amfoc" not in err and "Agfoc" not in err, err


def test_dynamic_bus_drives_as_the_map_based_flagship(runs):
    """The same driver, body, gear and torque limits: the motor under FOC follows the torque
    command within its 0.5 ms current loop, so the bus drives what the flagship drives. Bounds:
    distance within 1 % (the rotors' inertia, 0.06 kg m^2 through the 16.1 gear, adds 0.36 % to
    the bus's effective mass, and slows each acceleration at the torque limit); the largest speed
    shortfall within 0.1 m/s of the flagship's 3.26 m/s."""
    dyn, fl = runs["dynamic"][0], runs["flagship"][0]
    d_dyn, d_fl = dyn["veh.distance"][-1], fl["veh.distance"][-1]
    assert abs(d_dyn / d_fl - 1.0) < 0.01, (d_dyn, d_fl)
    miss_dyn, miss_fl = runs["dynamic"][1]["measures"]["max_miss"], runs["flagship"][1]["measures"]["max_miss"]
    assert abs(miss_dyn - miss_fl) < 0.1, (miss_dyn, miss_fl)


def mtpa(torque):
    """The MTPA dq currents for a torque (vectorised bisection on iq; Ld < Lq)."""
    dl = LQ - LD

    def id_of(iq):
        return (PSI - np.sqrt(PSI**2 + 8 * dl**2 * iq**2)) / (4 * dl)

    def t_of(iq):
        return 1.5 * PP * (PSI * iq + (LD - LQ) * id_of(iq) * iq)

    lo, hi = np.where(torque >= 0, 0.0, -1e4), np.where(torque >= 0, 1e4, 0.0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        above = t_of(mid) > torque
        hi, lo = np.where(above, mid, hi), np.where(above, lo, mid)
    iq = 0.5 * (lo + hi)
    return id_of(iq), iq


def inverter_loss(vd, vq, i_d, i_q, vdc):
    """Six IGBTs and six diodes under sine PWM (Semikron's application manual; Graovac and
    Puerschel, Infineon 2009): conduction with threshold and slope, switching energies linear in
    current and voltage."""
    i = np.hypot(i_d, i_q)
    mcos_i = 2 * (vd * i_d + vq * i_q) / vdc  # m*cos(phi)*I
    mcos = np.divide(mcos_i, i, out=np.zeros_like(i), where=i > 0)
    p_t = VCE0 * (i / (2 * math.pi) + mcos_i / 8) + RCE * i**2 * (1 / 8 + mcos / (3 * math.pi))
    p_d = VF0 * (i / (2 * math.pi) - mcos_i / 8) + RF * i**2 * (1 / 8 - mcos / (3 * math.pi))
    p_sw = FSW * (E_SW + E_RR) * (i / math.pi) / I_REF * (vdc / V_REF)
    return 6 * (p_t + p_d + p_sw)


def test_traction_losses_match_the_quasi_static_closed_form(runs):
    """The traction drive's losses over CBD14 against what a quasi-static (map) model of the same
    machine computes from torque and speed alone: at each 10 ms row the MTPA currents of the torque,
    the steady dq voltages, copper 1.5*Rs*I^2, friction B*w^2 and the inverter's closed form,
    integrated by trapezoids, against the ledger's Amot. Bound 1 %: what the closed form leaves
    out -- the current loops' 0.5 ms lag, the inductances' L*di/dt, the rotor's inertia torque
    (the electromagnetic torque, not the shaft's, is in the row), the 10 ms sampling of torque
    steps -- measured at 0.11 % when this was written. A wrong device parameter, a missing factor
    of the six devices or a loss outside the ledger is more."""
    cols, meta, _ = runs["dynamic"]
    t, torque, w, vdc = cols["time"], cols["amot.torque"], cols["amot.w"], cols["v(dc)"]
    i_d, i_q = mtpa(torque)
    we = PP * w
    vd = RS * i_d - we * LQ * i_q
    vq = RS * i_q + we * (LD * i_d + PSI)
    p = 1.5 * RS * (i_d**2 + i_q**2) + B * w**2 + inverter_loss(vd, vq, i_d, i_q, vdc)
    e_closed = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
    ledger = {c["component"]: c for c in meta["energy"]["components"]}
    e_model = ledger["Amot"]["dissipated_j"]
    print(f"traction drive losses: {e_model / 1e3:.1f} kJ simulated, {e_closed / 1e3:.1f} kJ closed form")
    assert abs(e_model / e_closed - 1.0) < 0.01, (e_model, e_closed)

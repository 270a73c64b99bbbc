//! The PMSM's averaged inverter losses (`vce0`, `rce`, `vf0`, `rf`, `fsw`,
//! `e_sw`, `e_rr`, `v_sw_ref`, `i_sw_ref`) against their definition: a
//! numerical quadrature over one fundamental period of the six IGBTs' and
//! six diodes' conduction and switching, independent of the closed form;
//! the space-vector modulation's deviation from the sine-PWM closed form;
//! the DC power balance, the heat port, the lossless default and the
//! energy ledger.

use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::sources::VoltageSource;
use rcfsim::lib::machines::{Foc, Pmsm};
use rcfsim::lib::rotational::{Damper, Inertia, SpeedSource};
use rcfsim::lib::signals::{Constant, Step, Transducer};
use rcfsim::lib::thermal::TemperatureSource;
use rcfsim::ColumnByName;
use std::f64::consts::PI;

/// The salient machine of `tests/machines.rs`: Rs, Ld, Lq, ψ, pole pairs, J.
const M: (f64, f64, f64, f64, f64, f64) = (0.05, 0.3e-3, 0.6e-3, 0.08, 4.0, 0.05);

/// Device and switching parameters: vce0, rce, vf0, rf (V, Ω), fsw (Hz),
/// e_sw, e_rr (J) at (v_sw_ref, i_sw_ref).
#[derive(Debug, Clone, Copy)]
struct Dev {
    vce0: f64,
    rce: f64,
    vf0: f64,
    rf: f64,
    fsw: f64,
    e_sw: f64,
    e_rr: f64,
    v_ref: f64,
    i_ref: f64,
}

/// Unequal IGBT and diode (so that the m·cosφ terms matter): a 600 A /
/// 1200 V module's order of magnitude, its test point scaled to 100 A so
/// that the smoothing ε = 1e-3·i_sw_ref = 0.1 A is small against the
/// currents here.
const DEV: Dev = Dev {
    vce0: 0.9,
    rce: 2.5e-3,
    vf0: 0.7,
    rf: 1.2e-3,
    fsw: 10e3,
    e_sw: 20e-3,
    e_rr: 6e-3,
    v_ref: 600.0,
    i_ref: 100.0,
};

fn machine(d: Option<Dev>, b: f64) -> Pmsm {
    let (rs, ld, lq, psi, pp, j) = M;
    let m = Pmsm::new("M1", rs, ld, lq, psi, pp, j, b).unwrap();
    match d {
        None => m,
        Some(d) => m
            .with_igbt(d.vce0, d.rce)
            .unwrap()
            .with_diode(d.vf0, d.rf)
            .unwrap()
            .with_switching(d.fsw, d.e_sw, d.e_rr, d.v_ref, d.i_ref)
            .unwrap(),
    }
}

/// The modulation: sine PWM, or space-vector (the zero sequence
/// `−(max + min)/2` of the three references added to each duty).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pwm {
    Sine,
    SpaceVector,
}

/// `(p_cond, p_sw)` of the bridge by the midpoint rule over one
/// fundamental period with `n` points, from the definition: phase a's
/// duty `d(θ) = ½·(1 + m·cos θ)` (+ the zero sequence), its current
/// `i(θ) = Î·cos(θ − φ)`; the upper IGBT conducts `i > 0` for the duty `d`,
/// the upper diode `i < 0` for `d`, the lower IGBT `i < 0` for `1 − d`, the
/// lower diode `i > 0` for `1 − d`, each dissipating `(V0·|i| + r·i²)` while
/// it conducts; each carrier period the leg's conducting pair switches once
/// on and once off, `(e_sw + e_rr)·|i|/i_sw_ref·v_dc/v_sw_ref`. Three legs.
/// The grid starts at `θ = φ − π/2`, so the current's zero crossings fall
/// on cell boundaries.
fn quadrature(d: &Dev, pwm: Pwm, m: f64, i_pk: f64, phi: f64, vdc: f64, n: usize) -> (f64, f64) {
    let h = 2.0 * PI / n as f64;
    let (mut cond, mut sw) = (0.0, 0.0);
    for k in 0..n {
        let th = phi - PI / 2.0 + (k as f64 + 0.5) * h;
        let mut duty = 0.5 * (1.0 + m * th.cos());
        if pwm == Pwm::SpaceVector {
            let r = [0.0, 1.0, 2.0].map(|p: f64| 0.5 * m * (th - p * 2.0 * PI / 3.0).cos());
            let (mx, mn) = (
                r.iter().cloned().fold(f64::MIN, f64::max),
                r.iter().cloned().fold(f64::MAX, f64::min),
            );
            duty -= 0.5 * (mx + mn);
        }
        let i = i_pk * (th - phi).cos();
        let a = i.abs();
        let igbt = d.vce0 * a + d.rce * a * a;
        let diode = d.vf0 * a + d.rf * a * a;
        cond += if i > 0.0 {
            igbt * duty + diode * (1.0 - duty)
        } else {
            diode * duty + igbt * (1.0 - duty)
        };
        sw += d.fsw * (d.e_sw + d.e_rr) * a / d.i_ref * vdc / d.v_ref;
    }
    (3.0 * cond / n as f64, 3.0 * sw / n as f64)
}

/// The closed form of the brief and of the component's doc comment, with
/// the exact peak current (no smoothing).
fn closed_form(d: &Dev, m: f64, i_pk: f64, cos_phi: f64, vdc: f64) -> (f64, f64) {
    let mc = m * cos_phi;
    let pt = d.vce0 * i_pk * (1.0 / (2.0 * PI) + mc / 8.0) + d.rce * i_pk * i_pk * (1.0 / 8.0 + mc / (3.0 * PI));
    let pd = d.vf0 * i_pk * (1.0 / (2.0 * PI) - mc / 8.0) + d.rf * i_pk * i_pk * (1.0 / 8.0 - mc / (3.0 * PI));
    let psw = d.fsw * (d.e_sw + d.e_rr) * (i_pk / PI) / d.i_ref * (vdc / d.v_ref);
    (6.0 * (pt + pd), 6.0 * psw)
}

/// The bound of the smoothing `Î_s = √(Î² + ε²) − ε` (`0 ≤ Î − Î_s ≤ ε`,
/// `ε = 1e-3·i_sw_ref`) on `(p_cond, p_sw)`: Î to the first power appears in
/// the threshold terms, in the slope terms' `Î·m·cosφ·Î/(3π)` and in the
/// switching loss.
fn smoothing_bound(d: &Dev, m: f64, i_pk: f64, cos_phi: f64, vdc: f64) -> (f64, f64) {
    let eps = 1e-3 * d.i_ref;
    let k = (m * cos_phi * i_pk).abs();
    let cond = 6.0 * eps * ((d.vce0 + d.vf0) / (2.0 * PI) + (d.rce - d.rf).abs() * k / (3.0 * PI));
    let sw = 6.0 * d.fsw * (d.e_sw + d.e_rr) * eps / (PI * d.i_ref) * vdc / d.v_ref;
    (cond, sw)
}

/// The steady operating point of the machine held at `w` by a speed
/// source, its dq voltages constants: those of the voltage equations'
/// steady state for `(id, iq)`; bus `vdc`. With `heat`, the heat port is
/// held at 300 K by a temperature source `Th`. Returns the last values of
/// `names`.
fn steady(d: Option<Dev>, b: f64, (id, iq, w): (f64, f64, f64), vdc: f64, heat: bool, names: &[&str]) -> Vec<f64> {
    let (rs, ld, lq, psi, pp, _) = M;
    let we = pp * w;
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("Vdc", vdc).unwrap(), &["bus", "0"]).unwrap();
    c.add(Constant::new("Cd", rs * id - we * lq * iq).unwrap(), &["vd"])
        .unwrap();
    c.add(Constant::new("Cq", rs * iq + we * (ld * id + psi)).unwrap(), &["vq"])
        .unwrap();
    let mut nodes = vec!["bus", "0", "shaft", "vd", "vq", "id", "iq"];
    if heat {
        nodes.push("hot");
        c.add(TemperatureSource::new("Th", 300.0), &["hot", "0"]).unwrap();
    }
    c.add(machine(d, b).with_heat_port(heat), &nodes).unwrap();
    c.add(SpeedSource::new("W", w), &["shaft", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols: Vec<_> = names.iter().map(|n| sim.column(n).unwrap()).collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-4, 2e-3), &cols, &mut s).unwrap();
    names.iter().map(|n| *s.column(n).unwrap().last().unwrap()).collect()
}

/// `(m, Î, φ)` of the applied voltages and currents.
fn modulation(vd: f64, vq: f64, id: f64, iq: f64, vdc: f64) -> (f64, f64, f64) {
    let phi = vq.atan2(vd) - iq.atan2(id);
    (2.0 * vd.hypot(vq) / vdc, id.hypot(iq), phi)
}

/// Quadrature points: 200 000 over the period.
const N: usize = 200_000;

/// Operating points `(id, iq, ω, m)`: motoring and generating, m from 0.2
/// to 1.0 (the bus chosen for m), one with a positive d current.
const POINTS: [(f64, f64, f64, f64); 7] = [
    (-20.0, 50.0, 100.0, 0.2),
    (-20.0, 50.0, 100.0, 1.0),
    (-60.0, 150.0, 200.0, 0.6),
    (-40.0, -80.0, 150.0, 0.4),
    (-30.0, -200.0, 250.0, 0.95),
    (10.0, 5.0, 30.0, 0.3),
    (-100.0, 20.0, 300.0, 0.8),
];

/// **The loss formula against its definition.** At each operating point
/// the component's `p_cond` and `p_sw` (from a simulation at the steady
/// state, read with the applied voltages and currents) match the
/// quadrature of the devices' conduction and switching over one period.
/// The tolerance: the smoothing's bound (the component evaluates
/// `Î_s ≤ Î`, at most ε = 1e-3·i_sw_ref below, where Î appears to the
/// first power) plus 1e-9 relative for the quadrature: the integrand is
/// continuous and piecewise smooth with its kinks (the current's zero
/// crossings) on cell boundaries, so the midpoint rule's error is
/// h²/24·(the jumps of the derivative), h = 2π/200 000 ≈ 3e-5, below 1e-10
/// relative; the sum's round-off over 2e5 terms is below 2e-11. The
/// closed form itself (exact Î) matches the quadrature to 1e-9 relative,
/// which the component's comparison alone could not show as sharply.
#[test]
fn losses_match_the_quadrature_of_their_definition() {
    let mut motoring = 0;
    let mut generating = 0;
    for (id, iq, w, m_target) in POINTS {
        let (rs, ld, lq, psi, pp, _) = M;
        let we = pp * w;
        let v = (rs * id - we * lq * iq).hypot(rs * iq + we * (ld * id + psi));
        let vdc = 2.0 * v / m_target;
        let names = ["v(id)", "v(iq)", "m1.vd", "m1.vq", "m1.p_cond", "m1.p_sw", "m1.p_inv"];
        let x = steady(Some(DEV), 0.0, (id, iq, w), vdc, false, &names);
        let [id, iq, vd, vq, p_cond, p_sw, p_inv] = x[..] else {
            unreachable!()
        };
        let (m, i_pk, phi) = modulation(vd, vq, id, iq, vdc);
        assert!((m - m_target).abs() < 1e-6, "m {m} vs {m_target}");
        if phi.cos() > 0.0 {
            motoring += 1;
        } else {
            generating += 1;
        }
        let (qc, qs) = quadrature(&DEV, Pwm::Sine, m, i_pk, phi, vdc, N);
        let (cc, cs) = closed_form(&DEV, m, i_pk, phi.cos(), vdc);
        let (bc, bs) = smoothing_bound(&DEV, m, i_pk, phi.cos(), vdc);
        println!(
            "m {m:.3} cosφ {:+.4} Î {i_pk:.2}: p_cond {p_cond:.9} quad {qc:.9} closed {cc:.9} (bound {bc:.2e}); \
             p_sw {p_sw:.9} quad {qs:.9} closed {cs:.9} (bound {bs:.2e})",
            phi.cos()
        );
        assert!((cc - qc).abs() < 1e-9 * qc, "closed form p_cond {cc} vs {qc}");
        assert!((cs - qs).abs() < 1e-9 * qs, "closed form p_sw {cs} vs {qs}");
        assert!((p_cond - qc).abs() <= bc + 1e-9 * qc, "p_cond {p_cond} vs {qc}");
        assert!((p_sw - qs).abs() <= bs + 1e-9 * qs, "p_sw {p_sw} vs {qs}");
        // The smoothing only lowers the losses (Î_s ≤ Î, with these
        // parameters every first-power term's coefficient is positive).
        assert!(p_cond <= qc * (1.0 + 1e-9) && p_sw <= qs * (1.0 + 1e-9));
        assert!((p_inv - (p_cond + p_sw)).abs() <= 1e-12 * p_inv);
    }
    assert!(
        motoring >= 3 && generating >= 2,
        "{motoring} motoring, {generating} generating"
    );
}

/// The m·cosφ terms are what the unequal devices make matter: the closed
/// form and the quadrature agree across the power factor's whole range
/// for a device pair whose IGBT and diode differ by a factor of 3 (not
/// only the machine's operating points above), and the loss moves with
/// cosφ (here by more than 10 %, which a formula without those terms
/// would miss).
#[test]
fn the_power_factor_terms_follow_the_quadrature() {
    let d = Dev {
        vce0: 1.5,
        rce: 6e-3,
        vf0: 0.5,
        rf: 2e-3,
        ..DEV
    };
    let mut range = (f64::MAX, f64::MIN);
    for m in [0.2, 0.5, 1.0] {
        for phi in [0.0, 0.6, 1.4, PI / 2.0, 2.2, 3.0, PI] {
            let (qc, qs) = quadrature(&d, Pwm::Sine, m, 150.0, phi, 600.0, N);
            let (cc, cs) = closed_form(&d, m, 150.0, phi.cos(), 600.0);
            assert!((cc - qc).abs() < 1e-9 * qc, "m {m} φ {phi}: {cc} vs {qc}");
            assert!((cs - qs).abs() < 1e-9 * qs, "m {m} φ {phi}: {cs} vs {qs}");
            if m == 1.0 {
                range = (range.0.min(qc), range.1.max(qc));
            }
        }
    }
    assert!(range.1 > 1.1 * range.0, "{range:?}");
}

/// **SVPWM against the sine-PWM closed form.** The zero sequence
/// `−(max + min)/2` of the three references, added to each duty, leaves
/// the threshold terms and the switching loss unchanged (measured: below
/// 1e-10 relative, the quadrature's own error; the zero sequence's
/// harmonics are the odd multiples of 3, the half-wave current's are the
/// fundamental and the even ones) and moves only the slope terms' IGBT −
/// diode difference: per leg `(rce − rf)·mean(i·|i|·z)`. Measured over φ
/// from 0 to π (13 steps), the three legs' deviation is
/// `Δp_cond ≈ −0.02627·(rce − rf)·m·Î²·cos 3φ` (linear in m; zero at
/// φ = π/6, π/2, 5π/6; largest at φ = 0 and π), the same constant at
/// m = 1.0 and 1.15 (the closed form extrapolated past sine PWM's m ≤ 1,
/// where the SVPWM duties still lie in [0, 1]). For the devices of [`DEV`]
/// at Î = 150 A: the total conduction loss deviates by at most 0.31 % at
/// m = 1.0 and 0.36 % at m = 1.15; the slope-resistance loss alone (no
/// thresholds) by 1.75 % and 2.15 %. Asserted: `|Δp_cond| ≤ 0.0270·|rce −
/// rf|·m·Î²` at every φ and `≥ 0.0255·…` at φ = 0 and π; the total below
/// 0.33 % / 0.39 %, the slope loss below 1.9 % / 2.3 %.
#[test]
fn space_vector_modulation_deviates_little_from_the_sine_closed_form() {
    let thresholds_only = Dev {
        rce: 0.0,
        rf: 0.0,
        ..DEV
    };
    let slopes_only = Dev {
        vce0: 0.0,
        vf0: 0.0,
        ..DEV
    };
    let i_pk = 150.0;
    for (m, total_bound, slope_bound) in [(1.0, 3.3e-3, 1.9e-2), (1.15, 3.9e-3, 2.3e-2)] {
        // Largest relative deviation: all devices, thresholds only, slopes only.
        let mut dev = [0.0f64; 3];
        for k in 0..=12 {
            let phi = PI * k as f64 / 12.0;
            for (j, d) in [&DEV, &thresholds_only, &slopes_only].into_iter().enumerate() {
                let (sc, ss) = quadrature(d, Pwm::SpaceVector, m, i_pk, phi, 600.0, N);
                let (qc, qs) = quadrature(d, Pwm::Sine, m, i_pk, phi, 600.0, N);
                let (cc, _) = closed_form(d, m, i_pk, phi.cos(), 600.0);
                // The sine-PWM quadrature is the closed form, past m = 1 too.
                assert!((qc - cc).abs() < 1e-9 * cc, "m {m} φ {phi}: {qc} vs {cc}");
                assert!((ss - qs).abs() < 1e-9 * qs, "m {m} φ {phi}: switching {ss} vs {qs}");
                dev[j] = dev[j].max((sc - cc).abs() / cc);
                let scale = (d.rce - d.rf).abs() * m * i_pk * i_pk;
                if scale > 0.0 {
                    let c = (sc - cc).abs() / scale;
                    assert!(c <= 0.0270, "m {m} φ {phi}: {c}");
                    if k == 0 || k == 12 {
                        assert!(c >= 0.0255, "m {m} φ {phi}: {c}");
                    }
                }
            }
        }
        println!(
            "m {m}: SVPWM vs the sine closed form: total {:.3e}, thresholds {:.3e}, slopes {:.3e}",
            dev[0], dev[1], dev[2]
        );
        assert!(dev[0] < total_bound, "m {m}: total {}", dev[0]);
        assert!(dev[1] < 1e-9, "m {m}: thresholds {}", dev[1]);
        assert!(dev[2] < slope_bound, "m {m}: slopes {}", dev[2]);
    }
}

/// **The DC power balance.** At a steady operating point (motoring and
/// generating, and with the voltage limit engaged) the bus delivers `v_dc·i_dc = p_ac + p_inv` (1e-9 relative:
/// the same values, the DC current computed from them), and the heat port
/// held at 300 K by a temperature source takes copper + friction + p_inv
/// (1e-9 relative, the heat flow out of the port into the source).
#[test]
fn bus_power_and_heat_port_carry_the_inverter_losses() {
    let (rs, ..) = M;
    let b = 0.02;
    // The third point's command is beyond the inverter's limit v_dc/√3:
    // the applied voltage (and the losses' partials through it) limited.
    for (id, iq, w, vdc) in [
        (-20.0, 50.0, 100.0, 200.0),
        (-40.0, -80.0, 150.0, 300.0),
        (-20.0, 50.0, 100.0, 40.0),
    ] {
        let names = [
            "v(id)",
            "v(iq)",
            "m1.vd",
            "m1.vq",
            "m1.p_inv",
            "m1.p_dc",
            "m1.losses",
            "i(vdc)",
            "th.q",
        ];
        let x = steady(Some(DEV), b, (id, iq, w), vdc, true, &names);
        let [id, iq, vd, vq, p_inv, p_dc, losses, i_bus, q_th] = x[..] else {
            unreachable!()
        };
        let p_ac = 1.5 * (vd * id + vq * iq);
        let heat = 1.5 * rs * (id * id + iq * iq) + b * w * w + p_inv;
        println!(
            "bus {:.9} W = p_ac {p_ac:.9} + p_inv {p_inv:.9}; heat port {q_th:.9} W vs {heat:.9}",
            -i_bus * vdc
        );
        assert!(p_inv > 10.0, "{p_inv}");
        if vdc < 100.0 {
            assert!(
                (vd.hypot(vq) - vdc / 3f64.sqrt()).abs() < 1e-9 * vdc,
                "not limited: {vd} {vq}"
            );
        }
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        // SPICE sign: the source current flows into its + terminal.
        assert!(rel(-i_bus * vdc, p_ac + p_inv) < 1e-9, "bus {}", -i_bus * vdc);
        assert!(rel(p_dc, p_ac + p_inv) < 1e-12, "p_dc {p_dc}");
        assert!(rel(losses, heat) < 1e-12, "losses {losses}");
        assert!(rel(q_th.abs(), heat) < 1e-9, "heat port {q_th} vs {heat}");
    }
}

/// **The lossless default.** With no loss parameters (and with them given
/// as zeros), `p_cond`, `p_sw`, `p_inv` are exactly 0 and `p_dc`, the bus
/// current, the losses and the heat port's flow are exactly those of
/// today's lossless inverter, `p_dc = 1.5·(vd·id + vq·iq)` bit for bit.
#[test]
fn without_loss_parameters_the_inverter_is_lossless() {
    let zeros = Dev {
        vce0: 0.0,
        rce: 0.0,
        vf0: 0.0,
        rf: 0.0,
        fsw: 0.0,
        e_sw: 0.0,
        e_rr: 0.0,
        v_ref: 600.0,
        i_ref: 600.0,
    };
    let names = [
        "v(id)",
        "v(iq)",
        "m1.vd",
        "m1.vq",
        "m1.p_cond",
        "m1.p_sw",
        "m1.p_inv",
        "m1.p_dc",
        "i(vdc)",
        "m1.losses",
        "th.q",
    ];
    let op = (-20.0, 50.0, 100.0);
    let a = steady(None, 0.01, op, 400.0, true, &names);
    let b = steady(Some(zeros), 0.01, op, 400.0, true, &names);
    // A switching frequency without energies is no loss either.
    let c = steady(Some(Dev { fsw: 10e3, ..zeros }), 0.01, op, 400.0, true, &names);
    for x in [&b, &c] {
        for (k, n) in names.iter().enumerate() {
            assert_eq!(a[k].to_bits(), x[k].to_bits(), "{n}: {} vs {}", a[k], x[k]);
        }
    }
    let [id, iq, vd, vq, p_cond, p_sw, p_inv, p_dc, ..] = a[..] else {
        unreachable!()
    };
    assert_eq!((p_cond, p_sw, p_inv), (0.0, 0.0, 0.0));
    assert_eq!(p_dc.to_bits(), (1.5 * (vd * id + vq * iq)).to_bits());
}

/// **The energy ledger** closes on a transient with the inverter's losses:
/// the torque step of `netlists/machines/pmsm_foc_step.cir` (field-oriented
/// control, load inertia and damper) with the devices of [`DEV`], 0.3 s at
/// 1e-5 s trapezoidal steps: ∫ bus power = ∫ (copper + friction + p_inv) +
/// Δ stored to 1e-6 relative, as the lossless drive's ledger test in
/// `tests/machines.rs` (the ledger's trapezoidal power sums against the
/// trapezoidal integration of the states); the inverter's share is real
/// (its energy over the run is above 5 % of the bus's).
#[test]
fn foc_torque_step_with_inverter_losses_closes_its_energy_balance() {
    let (rs, ld, lq, psi, pp, _) = M;
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("Vbus", 300.0).unwrap(), &["bus", "0"]).unwrap();
    c.add(Step::new("T", 10e-3, 0.0, 40.0).unwrap(), &["tref"]).unwrap();
    c.add(machine(Some(DEV), 0.0), &["bus", "0", "shaft", "vd", "vq", "id", "iq"])
        .unwrap();
    c.add(Inertia::new("Jl", 0.2, None).unwrap(), &["shaft"]).unwrap();
    c.add(Damper::new("Dl", 0.5).unwrap(), &["shaft", "0"]).unwrap();
    c.add(
        Transducer::new("Tach", Transducer::SPEED_SENSOR, 1.0).unwrap(),
        &["shaft", "w"],
    )
    .unwrap();
    c.add(
        Transducer::new("Vs", Transducer::VOLTAGE_SENSOR, 1.0).unwrap(),
        &["bus", "vdc"],
    )
    .unwrap();
    c.add(
        Foc::new("C", [rs, ld, lq, psi, pp], 1000.0, 200.0).unwrap(),
        &["tref", "id", "iq", "w", "vdc", "vd", "vq"],
    )
    .unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            method: Method::Trapezoidal,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("m1.p_inv").unwrap(), sim.column("m1.w").unwrap()];
    let mut s = MemorySink::default();
    let h = 1e-5;
    sim.tran(&TranSpec::fixed(h, 0.3), &cols, &mut s).unwrap();
    let l = sim.ledger().clone();
    let p = s.column("m1.p_inv").unwrap();
    let e_inv: f64 = p.windows(2).map(|w| 0.5 * (w[0] + w[1]) * h).sum();
    println!(
        "{l:?}, closure {:e}, inverter {e_inv:.6} J, speed {}",
        l.closure_error(),
        s.column("m1.w").unwrap().last().unwrap()
    );
    assert!(l.supplied > 100.0 && l.stored > 10.0, "{l:?}");
    assert!(e_inv > 0.05 * l.supplied, "inverter {e_inv} J of {}", l.supplied);
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

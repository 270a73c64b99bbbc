//! Solver-accuracy suite: analytic fixtures run through one harness with
//! every integration method; observed orders of accuracy, energy
//! conservation, numerical ringing, adaptive stepping.

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};
use rcfsim::core::component::Accept;
use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::sources::*;
use rcfsim::lib::electrical::switches::TimeSwitch;
use rcfsim::ColumnByName;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex};

const L: f64 = 1e-3;
const C: f64 = 1e-6;

fn rc() -> Circuit {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", 1e3).unwrap(), &["in", "out"]).unwrap();
    c.add(Capacitor::new("C1", 1e-6, Some(0.0)).unwrap(), &["out", "0"])
        .unwrap();
    c
}

fn rl() -> Circuit {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", 10.0).unwrap(), &["in", "a"]).unwrap();
    c.add(Inductor::new("L1", 1e-2, Some(0.0)).unwrap(), &["a", "0"])
        .unwrap();
    c
}

fn rlc(r: f64) -> Circuit {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", r).unwrap(), &["in", "a"]).unwrap();
    c.add(Inductor::new("L1", L, Some(0.0)).unwrap(), &["a", "b"]).unwrap();
    c.add(Capacitor::new("C1", C, Some(0.0)).unwrap(), &["b", "0"]).unwrap();
    c
}

/// Capacitor voltage of the series RLC step response (zero initial state).
fn rlc_exact(r: f64, t: f64) -> f64 {
    let a = r / (2.0 * L);
    let w0 = 1.0 / (L * C).sqrt();
    if (a - w0).abs() < 1e-9 * w0 {
        1.0 - (-a * t).exp() * (1.0 + a * t)
    } else if a < w0 {
        let wd = (w0 * w0 - a * a).sqrt();
        1.0 - (-a * t).exp() * ((wd * t).cos() + a / wd * (wd * t).sin())
    } else {
        let d = (a * a - w0 * w0).sqrt();
        let (s1, s2) = (-a + d, -a - d);
        1.0 + (s2 * (s1 * t).exp() - s1 * (s2 * t).exp()) / (s1 - s2)
    }
}

fn r_crit() -> f64 {
    2.0 * (L / C).sqrt()
}

fn lc() -> Circuit {
    let mut c = Circuit::new();
    c.add(Capacitor::new("C1", C, Some(1.0)).unwrap(), &["top", "0"])
        .unwrap();
    c.add(Inductor::new("L1", L, Some(0.0)).unwrap(), &["top", "0"])
        .unwrap();
    c
}

const SIN_F: f64 = 1e3;
const SIN_R: f64 = 1e3;
const SIN_C: f64 = 1e-7;

fn rc_sin() -> Circuit {
    let mut c = Circuit::new();
    let w = Waveform::Sin {
        vo: 0.0,
        va: 1.0,
        freq: SIN_F,
        td: 0.0,
        theta: 0.0,
        phase: 0.0,
    };
    c.add(VoltageSource::new("V1", w).unwrap(), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", SIN_R).unwrap(), &["in", "out"]).unwrap();
    c.add(Capacitor::new("C1", SIN_C, None).unwrap(), &["out", "0"])
        .unwrap();
    c
}

fn rc_sin_exact(t: f64) -> f64 {
    let (w, tau) = (2.0 * PI * SIN_F, SIN_R * SIN_C);
    let phi = (w * tau).atan();
    ((w * t - phi).sin() + phi.sin() * (-t / tau).exp()) / (1.0 + (w * tau).powi(2)).sqrt()
}

const LADDER_N: usize = 8;
const LADDER_R: f64 = 1e3;
const LADDER_C: f64 = 1e-9;

fn ladder() -> Circuit {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["n0", "0"]).unwrap();
    for k in 1..=LADDER_N {
        let (a, b) = (format!("n{}", k - 1), format!("n{k}"));
        c.add(Resistor::new(&format!("R{k}"), LADDER_R).unwrap(), &[&a, &b])
            .unwrap();
        c.add(
            Capacitor::new(&format!("C{k}"), LADDER_C, Some(0.0)).unwrap(),
            &[&b, "0"],
        )
        .unwrap();
    }
    c
}

/// Exact ladder response by the matrix exponential: v' = A v + b, v(0) = 0,
/// steady state 1 everywhere, so v(t) = 1 − e^{At}·1.
fn ladder_exact() -> Box<dyn Fn(f64) -> Vec<f64>> {
    let n = LADDER_N;
    let g = 1.0 / (LADDER_R * LADDER_C);
    let mut a = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        a[(k, k)] = if k + 1 < n { -2.0 * g } else { -g };
        if k > 0 {
            a[(k, k - 1)] = g;
        }
        if k + 1 < n {
            a[(k, k + 1)] = g;
        }
    }
    Box::new(move |t| {
        let e = (&a * t).exp() * DVector::from_element(n, 1.0);
        (0..n).map(|k| 1.0 - e[k]).collect()
    })
}

fn ladder_probes() -> Vec<&'static str> {
    vec!["v(n1)", "v(n2)", "v(n3)", "v(n4)", "v(n5)", "v(n6)", "v(n7)", "v(n8)"]
}

fn fixtures() -> Vec<Fixture> {
    let tau = 1e-3;
    vec![
        Fixture {
            name: "rc charge",
            build: rc,
            probes: vec!["v(out)"],
            exact: Box::new(move |t| vec![1.0 - (-t / tau).exp()]),
            tstop: 5e-3,
            h: 2e-5,
            uic: true,
        },
        Fixture {
            name: "rl",
            build: rl,
            probes: vec!["i(l1)"],
            exact: Box::new(|t| vec![(1.0 - (-t * 10.0 / 1e-2).exp()) / 10.0]),
            tstop: 5e-3,
            h: 2e-5,
            uic: true,
        },
        Fixture {
            name: "rlc underdamped",
            build: || rlc(10.0),
            probes: vec!["v(b)"],
            exact: Box::new(|t| vec![rlc_exact(10.0, t)]),
            tstop: 1e-3,
            h: 1e-6,
            uic: true,
        },
        Fixture {
            name: "rlc critically damped",
            build: || rlc(r_crit()),
            probes: vec!["v(b)"],
            exact: Box::new(|t| vec![rlc_exact(r_crit(), t)]),
            tstop: 5e-4,
            h: 5e-7,
            uic: true,
        },
        Fixture {
            name: "rlc overdamped",
            build: || rlc(200.0),
            probes: vec!["v(b)"],
            exact: Box::new(|t| vec![rlc_exact(200.0, t)]),
            tstop: 5e-4,
            h: 1e-7,
            uic: true,
        },
        Fixture {
            name: "lc tank",
            build: lc,
            probes: vec!["c1.v"],
            exact: Box::new(|t| vec![(t / (L * C).sqrt()).cos()]),
            tstop: 4e-4,
            h: 2.5e-7,
            uic: true,
        },
        Fixture {
            name: "rc sinusoidal",
            build: rc_sin,
            probes: vec!["v(out)"],
            exact: Box::new(|t| vec![rc_sin_exact(t)]),
            tstop: 3e-3,
            h: 2.5e-6,
            uic: false,
        },
        Fixture {
            name: "rc ladder (8 sections)",
            build: ladder,
            probes: ladder_probes(),
            exact: ladder_exact(),
            tstop: 2e-5,
            h: 1e-8,
            uic: true,
        },
    ]
}

/// Observed order from steps h, h/2, h/4: BE 1.0 ± 0.1, trapezoidal and
/// Gear-2 2.0 ± 0.1 (the bounds). The coarsest steps are chosen in
/// the asymptotic range (error ≪ 1) and far above round-off.
#[test]
fn observed_order_of_accuracy_for_every_method_and_fixture() {
    let mut failures = vec![];
    for f in fixtures() {
        for m in Method::ALL {
            let (p, errs) = observed_order(&f, m);
            let want = m.order() as f64;
            println!(
                "{:<24} {:<6} order {:.3}  errors {:.3e} {:.3e} {:.3e}",
                f.name, m, p, errs[0], errs[1], errs[2]
            );
            if (p - want).abs() > 0.1 {
                failures.push(format!("{} {}: order {p:.3}, want {want} ± 0.1", f.name, m));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Sinusoidal steady state: fit a·sin + b·cos over the last period and
/// compare amplitude and phase with 1/√(1+(ωτ)²) and −atan(ωτ). Tolerance
/// 1e-4 (amplitude, relative) and 1e-4 rad: trapezoidal at 500 points per
/// period has a phase error ≈ (ωh)²/12 ≈ 1.3e-5.
#[test]
fn sinusoidal_steady_state_amplitude_and_phase() {
    let f = &fixtures()[6];
    let period = 1.0 / SIN_F;
    let h = period / 500.0;
    let s = simulate(f, Method::Trapezoidal, h, false);
    let v = s.column("v(out)").unwrap();
    let w = 2.0 * PI * SIN_F;
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (t, y) in s.time.iter().zip(&v) {
        if *t >= f.tstop - period - 1e-12 && *t < f.tstop - 1e-12 {
            let (sn, cs) = ((w * t).sin(), (w * t).cos());
            ss += sn * sn;
            sc += sn * cs;
            cc += cs * cs;
            ys += y * sn;
            yc += y * cs;
        }
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    let amp = a.hypot(b);
    let phase = b.atan2(a);
    let wt = w * SIN_R * SIN_C;
    let (amp_ex, ph_ex) = (1.0 / (1.0 + wt * wt).sqrt(), -wt.atan());
    println!("amplitude {amp} (exact {amp_ex}), phase {phase} (exact {ph_ex})");
    assert!((amp / amp_ex - 1.0).abs() < 1e-4);
    assert!((phase - ph_ex).abs() < 1e-4);
}

fn tank_energy(s: &MemorySink) -> Vec<f64> {
    let v = s.column("c1.v").unwrap();
    let i = s.column("l1.i").unwrap();
    v.iter()
        .zip(&i)
        .map(|(v, i)| 0.5 * C * v * v + 0.5 * L * i * i)
        .collect()
}

fn run_tank(method: Method, periods: f64, per_period: f64) -> MemorySink {
    let period = 2.0 * PI * (L * C).sqrt();
    let mut sim = lc()
        .build(Options {
            method,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("c1.v").unwrap(), sim.column("l1.i").unwrap()];
    let mut sink = MemorySink::default();
    sim.tran(
        &TranSpec::fixed(period / per_period, periods * period).uic(),
        &cols,
        &mut sink,
    )
    .unwrap();
    sink
}

/// LC tank over 1,000 periods. The trapezoidal rule conserves the quadratic
/// energy of a linear lossless system exactly (its step is a Cayley
/// transform), so the only drift is round-off: bound 1e-9 relative. The run
/// starts from initial conditions with one backward-Euler step (the
/// start-up step of every transient), so energy is compared with its value
/// after that step. Backward Euler must lose energy at every step.
#[test]
fn lc_tank_energy_trapezoidal_conserves_backward_euler_loses() {
    let s = run_tank(Method::Trapezoidal, 1000.0, 50.0);
    let e = tank_energy(&s);
    let e1 = e[1];
    let drift = e[1..].iter().map(|x| (x / e1 - 1.0).abs()).fold(0.0, f64::max);
    println!(
        "trapezoidal: max relative energy drift over 1000 periods = {drift:e} (first BE step lost {:e})",
        1.0 - e1 / e[0]
    );
    assert!(drift < 1e-9, "drift {drift:e}");

    let s = run_tank(Method::BackwardEuler, 20.0, 50.0);
    let e = tank_energy(&s);
    assert!(
        e.windows(2).all(|w| w[1] < w[0]),
        "backward Euler energy must decrease monotonically"
    );
    println!(
        "backward Euler: energy after 20 periods = {:.3e} of the initial",
        e.last().unwrap() / e[0]
    );
    assert!(e.last().unwrap() / e[0] < 0.5);
}

/// Numerical ringing: 1 V – 1 Ω – 1 mH – switch; the switch opens at 1 ms
/// (its off resistance 1 MΩ makes L/R = 1 ns ≪ h = 10 µs). Afterwards the
/// inductor voltage must be ≈ 0. Trapezoidal carries the inductor voltage
/// of the interrupting step into an undamped ±alternation; Gear-2 and the
/// damping option (two half steps of BE) do not.
#[test]
fn switch_interrupting_an_inductor_rings_only_with_trapezoidal() {
    let run = |method: Method, damping: bool| -> Vec<f64> {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["in", "0"]).unwrap();
        c.add(Resistor::new("R1", 1.0).unwrap(), &["in", "a"]).unwrap();
        c.add(Inductor::new("L1", 1e-3, None).unwrap(), &["a", "b"]).unwrap();
        c.add(TimeSwitch::new("S1", 1e-3, 1e6, None, Some(1e-3)).unwrap(), &["b", "0"])
            .unwrap();
        let mut sim = c
            .build(Options {
                method,
                damping,
                ..Options::default()
            })
            .unwrap();
        let cols = vec![sim.column("l1.v").unwrap()];
        let mut sink = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-5, 2e-3), &cols, &mut sink).unwrap();
        // v_L from the 5th to the 50th step after the switch opened.
        sink.time
            .iter()
            .zip(sink.column("l1.v").unwrap())
            .filter(|(t, _)| **t > 1.045e-3 && **t < 1.5e-3)
            .map(|(_, v)| v)
            .collect()
    };
    let trap = run(Method::Trapezoidal, false);
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let alternates = trap.windows(2).all(|w| w[0] * w[1] < 0.0);
    let (pt, pg, pd) = (
        peak(&trap),
        peak(&run(Method::Gear2, false)),
        peak(&run(Method::Trapezoidal, true)),
    );
    println!("late |v_L| peak: trapezoidal {pt:.3e} V, Gear-2 {pg:.3e} V, trapezoidal + damping {pd:.3e} V");
    // Measured: trapezoidal 99.7 V (≈ L·i/h with i = 1 A, h = 10 µs),
    // alternating and not decaying; Gear-2 1.2e-6 V; damping 4.0e-2 V: the
    // two BE half steps leave the residual (2L/h)/R_off·(2L/h)·i ≈ 0.04 V,
    // which trapezoidal then carries on, 2,500 times below the undamped case.
    assert!(alternates, "trapezoidal should alternate in sign");
    assert!(pt > 10.0, "trapezoidal ringing should stay large: {pt}");
    assert!(
        (trap[trap.len() - 1].abs() / trap[0].abs()) > 0.9,
        "trapezoidal ringing should not decay"
    );
    assert!(pg < 1e-6 * pt, "Gear-2 must not ring: {pg}");
    assert!(pd < 1e-3 * pt, "damping must cut the ringing by 1000x at least: {pd}");
}

/// Adaptive stepping meets its tolerance. The controller keeps each step's
/// local truncation error below reltol (relative to the state); the global
/// error (including the interpolation onto the output grid) of the
/// second-order methods must then stay within 10·reltol of the signal's
/// range for the RC charge, and within 10·reltol per simulated period for
/// the underdamped RLC, whose phase and amplitude errors add up period
/// after period. Backward Euler's per-step control lets its global error
/// grow like reltol/(h·λ), so for every method the test also asserts
/// convergence: 10× tighter reltol must cut the error at least 2×.
#[test]
fn adaptive_stepping_meets_tolerance_on_rc_and_rlc() {
    let fx = fixtures();
    let wd = ((1.0 / (L * C)) - (10.0 / (2.0 * L)).powi(2)).sqrt();
    let rlc_periods = fx[2].tstop * wd / (2.0 * PI);
    for (f, out, periods) in [(&fx[0], 1e-5, 1.0), (&fx[2], 1e-6, rlc_periods)] {
        for m in Method::ALL {
            let mut errs = vec![];
            for reltol in [1e-3, 1e-4] {
                let (s, st) = simulate_adaptive(f, m, reltol, out, f.tstop / 10.0);
                let err = max_error(f, &s);
                println!(
                    "{:<18} {:<6} reltol {reltol:e}: error {err:.2e} = {:.1}·reltol, {} steps ({} rejected)",
                    f.name,
                    m,
                    err / reltol,
                    st.accepted,
                    st.rejected_lte
                );
                if m != Method::BackwardEuler {
                    let bound = 10.0 * reltol * periods;
                    assert!(err < bound, "{} {m} reltol {reltol}: error {err} > {bound}", f.name);
                }
                errs.push(err);
            }
            assert!(
                errs[1] < errs[0] / 2.0,
                "{} {m}: error must fall with reltol: {errs:?}",
                f.name
            );
        }
    }
}

/// An observer component written against the public API: it records the
/// time of every accepted step.
struct StepLog {
    times: Arc<Mutex<Vec<f64>>>,
}

impl StepLog {
    const DESCRIPTOR: &'static Descriptor = &Descriptor {
        type_name: "steplog",
        ..Descriptor::EMPTY
    };
    fn accept_step(&mut self, _w: &(), a: &mut Accept<'_>) {
        self.times.lock().unwrap().push(a.view().time());
    }
}

impl Component for StepLog {
    type Wiring = ();
    const HOOKS: Hooks<Self> = Hooks {
        accept: Some(Self::accept_step),
        ..Hooks::NONE
    };
    fn descriptor(&self) -> &'static Descriptor {
        Self::DESCRIPTOR
    }
    fn name(&self) -> &str {
        "steplog"
    }
    fn setup(&self, _s: &mut Setup<'_>) -> Result<(), BuildError> {
        Ok(())
    }
    fn load(&mut self, _w: &(), _l: &mut Load<'_>) -> Result<(), ComponentError> {
        Ok(())
    }
}

/// Both stepping modes land exactly on every PWL corner (to 1e-12 of the
/// step: the corner times are used as given), including corners between
/// grid points.
#[test]
fn steps_land_on_every_pwl_corner() {
    let corners = [0.0, 1.13e-4, 3.77e-4, 5.0e-4, 7.31e-4, 9.99e-4];
    let values = [0.0, 0.0, 1.0, 1.0, -0.5, 0.2];
    for stepping in ["fixed", "adaptive"] {
        let times = Arc::new(Mutex::new(vec![]));
        let mut c = Circuit::new();
        let pts: Vec<(f64, f64)> = corners.iter().copied().zip(values).collect();
        c.add(VoltageSource::new("V1", Waveform::Pwl(pts)).unwrap(), &["in", "0"])
            .unwrap();
        c.add(Resistor::new("R1", 1e3).unwrap(), &["in", "out"]).unwrap();
        c.add(Capacitor::new("C1", 1e-7, None).unwrap(), &["out", "0"]).unwrap();
        c.add(StepLog { times: times.clone() }, &[]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        let cols = vec![sim.column("v(out)").unwrap()];
        let spec = if stepping == "fixed" {
            TranSpec::fixed(2e-5, 1.2e-3)
        } else {
            TranSpec::adaptive(2e-5, 1.2e-3, 1e-4)
        };
        sim.tran(&spec, &cols, &mut MemorySink::default()).unwrap();
        let times = times.lock().unwrap();
        for &bp in &corners[1..] {
            let hit = times.iter().any(|t| (t - bp).abs() <= 1e-12 * 2e-5);
            assert!(hit, "{stepping}: no step ends on the PWL corner at {bp:e}");
        }
        // Fixed stepping returns to its grid after a corner.
        if stepping == "fixed" {
            assert!(times.iter().any(|t| (t - 1.2e-4).abs() < 1e-15));
        }
    }
}

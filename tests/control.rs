//! The automatic driver against a vehicle reduced to its mass.

use rcfsim::core::param::ParamValues;
use rcfsim::core::prelude::*;
use rcfsim::lib::driver::Driver;
use rcfsim::lib::signals::{Step, Transducer};
use rcfsim::lib::translational::{Mass, TDamper};

const M: f64 = 19500.0;
const R: f64 = 0.47;
const TF: f64 = 0.5;

fn driver(kp: f64, ki: f64) -> Driver {
    let p = ParamValues::resolve_with_text(
        Driver::INFO.params,
        "D1",
        &[("m", M), ("r", R), ("kp", kp), ("ki", ki), ("tf", TF)],
        &[],
    )
    .unwrap();
    Driver::from_params("D1", &p).unwrap()
}

/// A trapezoidal speed reference: +1 m/s² from 1 s to 6 s, hold 5 m/s,
/// −1 m/s² from 10 s to 15 s. As four ramps `a_k·max(0, t − t_k)`.
const RAMPS: [(f64, f64); 4] = [(1.0, 1.0), (6.0, -1.0), (10.0, -1.0), (15.0, 1.0)];

/// The bus as a mass, driven by the driver's wheel torques through the
/// wheel radius (traction forward, brake backward), with an optional
/// resistance the driver does not know (a linear damper `c`).
fn bus(kp: f64, ki: f64, c: f64) -> Circuit {
    let mut k = Circuit::new();
    for (i, (t0, a)) in RAMPS.iter().enumerate() {
        k.add(
            Step::ramp(&format!("R{i}"), *t0, 100.0, 0.0, a * 100.0),
            &[&format!("r{i}")],
        )
        .unwrap();
    }
    k.add(rcfsim::lib::signals::Linear::sum("S01", 1.0, 1.0), &["r0", "r1", "s01"])
        .unwrap();
    k.add(rcfsim::lib::signals::Linear::sum("S23", 1.0, 1.0), &["r2", "r3", "s23"])
        .unwrap();
    k.add(
        rcfsim::lib::signals::Linear::sum("Vref", 1.0, 1.0),
        &["s01", "s23", "vref"],
    )
    .unwrap();
    k.add(driver(kp, ki), &["vref", "v", "trac", "brk"]).unwrap();
    k.add(
        Transducer::new("Ft", &Transducer::FORCE_ACTUATOR, 1.0 / R),
        &["trac", "0", "body"],
    )
    .unwrap();
    k.add(
        Transducer::new("Fb", &Transducer::FORCE_ACTUATOR, 1.0 / R),
        &["brk", "body", "0"],
    )
    .unwrap();
    k.add(Mass::new("Bus", M, None).unwrap(), &["body"]).unwrap();
    if c > 0.0 {
        k.add(TDamper::new("Loss", c).unwrap(), &["body", "0"]).unwrap();
    }
    k.add(Transducer::new("Vs", &Transducer::VELOCITY_SENSOR, 1.0), &["body", "v"])
        .unwrap();
    k
}

/// The filtered reference `w` (tf·dw/dt = vref − w) of the four ramps:
/// each contributes `a·(τ − tf·(1 − e^{−τ/tf}))`, τ = t − t_k > 0.
fn filtered(t: f64) -> f64 {
    RAMPS
        .iter()
        .map(|(t0, a)| {
            let tau = t - t0;
            if tau > 0.0 {
                a * (tau - TF * (1.0 - (-tau / TF).exp()))
            } else {
                0.0
            }
        })
        .sum()
}

/// With the PI off, the feed-forward `m·(vref − w)/tf` is exactly `m·dw/dt`:
/// a mass with no resistance then moves at `v = w − w(t_s)`, the filtered
/// reference less what it gained while the bus still stood (until `vref`
/// passes `v_stop` at `t_s` = 1.05 s), through the traction phase, the hold
/// and the braking phase (the split between traction and brake torque is
/// an event where the torque crosses zero). Every method; 1e-4 m/s (the
/// integration error at 1 ms steps: 1e-3 for BE, 1e-5 for the second-order
/// methods).
#[test]
fn feedforward_alone_moves_the_mass_along_the_filtered_reference() {
    for m in Method::ALL {
        let mut sim = bus(0.0, 0.0, 0.0)
            .build(Options {
                method: m,
                ..Options::default()
            })
            .unwrap();
        let cols: Vec<_> = ["v(v)", "v(trac)", "v(brk)"]
            .iter()
            .map(|n| sim.column(n).unwrap())
            .collect();
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-3, 14.9), &cols, &mut s).unwrap();
        let (v, tr, br) = (
            s.column("v(v)").unwrap(),
            s.column("v(trac)").unwrap(),
            s.column("v(brk)").unwrap(),
        );
        let ts = 1.05;
        let exact = |t: f64| if t <= ts { 0.0 } else { filtered(t) - filtered(ts) };
        let worst = s
            .time
            .iter()
            .zip(&v)
            .map(|(&t, v)| (v - exact(t)).abs())
            .fold(0.0, f64::max);
        println!("{m}: worst speed error {worst:.2e} m/s");
        // BE is first order: its lag of the filter is h/2 per m/s² of
        // reference acceleration.
        let tol = if m == Method::BackwardEuler { 1e-3 } else { 1e-5 };
        assert!(worst < tol, "{m}: {worst}");
        // Never both, never negative.
        for k in 0..tr.len() {
            assert!(tr[k] >= 0.0 && br[k] >= 0.0 && tr[k] * br[k] == 0.0, "at {}", s.time[k]);
        }
        assert!(
            br.iter().cloned().fold(0.0, f64::max) > 0.9 * M * R,
            "it brakes at ~1 m/s²"
        );
    }
}

/// A resistance unknown to the driver (a 400 N·s/m damper): the PI takes
/// it over, so at the end of the 5 m/s hold the PI's torque `x + kp·e` is
/// `r·c·v` (to 1e-3: with kp = 4e4, ki = 1e5 the loop's poles decay at
/// 2.2/s, leaving e^{−8.7} of the step after the 4 s hold) and the speed error is below 1 mm/s. While the
/// bus stands (before 1 s) the integrator is held at zero and no torque
/// is asked for.
#[test]
fn the_pi_takes_over_an_unknown_resistance_and_resets_at_standstill() {
    let c = 400.0;
    let mut sim = bus(4e4, 1e5, c).build(Options::default()).unwrap();
    let cols: Vec<_> = ["d1.x", "d1.error", "v(trac)", "d1.stopped"]
        .iter()
        .map(|n| sim.column(n).unwrap())
        .collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-3, 10.0), &cols, &mut s).unwrap();
    let (x, e, tr, st) = (
        s.column("d1.x").unwrap(),
        s.column("d1.error").unwrap(),
        s.column("v(trac)").unwrap(),
        s.column("d1.stopped").unwrap(),
    );
    let last = x.len() - 1;
    let expect = R * c * (5.0 - e[last]);
    let pi = x[last] + 4e4 * e[last];
    println!("PI torque {pi} vs r·c·v {expect}, error {}", e[last]);
    assert!((pi - expect).abs() < 1e-3 * expect, "{pi} vs {expect}");
    assert!(e[last].abs() < 1e-3);
    for k in 0..s.time.len() {
        if s.time[k] < 1.0 {
            assert!(st[k] == 1.0 && x[k] == 0.0 && tr[k] == 0.0, "standing at {}", s.time[k]);
        }
    }
}

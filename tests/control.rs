//! The automatic driver against a vehicle reduced to its mass.

use rcfsim::core::param::ParamValues;
use rcfsim::core::prelude::*;
use rcfsim::lib::driver::Driver;
use rcfsim::lib::signals::{Ramp, Sum, Transducer};
use rcfsim::lib::translational::{Mass, TDamper};
use rcfsim::ColumnByName;

const M: f64 = 19500.0;
const R: f64 = 0.47;
const TF: f64 = 0.5;

fn driver(kp: f64, ki: f64) -> Driver {
    let p = ParamValues::resolve_with_text(
        Driver::DESCRIPTOR.params,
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
            Ramp::new(&format!("R{i}"), *t0, 100.0, 0.0, a * 100.0).unwrap(),
            &[&format!("r{i}")],
        )
        .unwrap();
    }
    k.add(Sum::new("S01", 1.0, 1.0).unwrap(), &["r0", "r1", "s01"]).unwrap();
    k.add(Sum::new("S23", 1.0, 1.0).unwrap(), &["r2", "r3", "s23"]).unwrap();
    k.add(Sum::new("Vref", 1.0, 1.0).unwrap(), &["s01", "s23", "vref"])
        .unwrap();
    k.add(driver(kp, ki), &["vref", "v", "trac", "brk"]).unwrap();
    k.add(
        Transducer::new("Ft", Transducer::FORCE_ACTUATOR, 1.0 / R).unwrap(),
        &["trac", "0", "body"],
    )
    .unwrap();
    k.add(
        Transducer::new("Fb", Transducer::FORCE_ACTUATOR, 1.0 / R).unwrap(),
        &["brk", "body", "0"],
    )
    .unwrap();
    k.add(Mass::new("Bus", M, None).unwrap(), &["body"]).unwrap();
    if c > 0.0 {
        k.add(TDamper::new("Loss", c).unwrap(), &["body", "0"]).unwrap();
    }
    k.add(
        Transducer::new("Vs", Transducer::VELOCITY_SENSOR, 1.0).unwrap(),
        &["body", "v"],
    )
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

fn ems(extra: &[(&str, f64)], strategy: &str) -> rcfsim::lib::energy_management::Ems {
    use rcfsim::lib::energy_management::Ems;
    let mut nums = vec![
        ("p_max", 150e3),
        ("w_on", 167.55),
        ("w_idle", 87.96),
        ("p_on", 10e3),
        ("p_off", 5e3),
    ];
    nums.extend_from_slice(extra);
    let p = ParamValues::resolve_with_text(
        Ems::DESCRIPTOR.params,
        "E",
        &nums,
        &[("strategy", strategy.to_string())],
    )
    .unwrap();
    Ems::from_params("E", &p).unwrap()
}

/// Power follower: the traction power ramps from −20 kW to 200 kW over
/// 10 s and back, the SOC sits 5 % under its target (k_soc = 100 kW per
/// unit: +5 kW of charging). The engine switches on exactly where
/// `p_trac + 5 kW` crosses p_on = 10 kW (t = 1.136… s, located), asks for
/// that power within [0, 150 kW] as torque at its speed (`p/ω`), and goes
/// back to idle where the sum falls below p_off = 5 kW on the way down
/// (hysteresis). Exact to 1e-9 at the output points (algebraic).
#[test]
fn power_follower_references() {
    use rcfsim::lib::signals::Constant;
    let mut c = Circuit::new();
    c.add(Ramp::new("Up", 0.0, 10.0, -20e3, 220e3).unwrap(), &["up"])
        .unwrap();
    c.add(Ramp::new("Down", 10.0, 10.0, 0.0, -220e3).unwrap(), &["down"])
        .unwrap();
    c.add(Sum::new("P", 1.0, 1.0).unwrap(), &["up", "down", "p"]).unwrap();
    c.add(Constant::new("Soc", 0.60).unwrap(), &["soc"]).unwrap();
    c.add(Constant::new("W", 160.0).unwrap(), &["w"]).unwrap();
    c.add(ems(&[("k_soc", 100e3)], "follower"), &["p", "soc", "w", "wref", "tref"])
        .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols: Vec<_> = ["v(p)", "v(wref)", "v(tref)", "e.on"]
        .iter()
        .map(|n| sim.column(n).unwrap())
        .collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.01, 20.0), &cols, &mut s).unwrap();
    let (p, wr, tr) = (
        s.column("v(p)").unwrap(),
        s.column("v(wref)").unwrap(),
        s.column("v(tref)").unwrap(),
    );
    let charge = 100e3 * 0.05;
    let t_on = (10e3 - charge + 20e3) / 22e3;
    let t_off = 10.0 + (200e3 + charge - 5e3) / 22e3;
    for (k, &t) in s.time.iter().enumerate() {
        let on = t > t_on + 1e-6 && t <= t_off - 1e-6;
        let off = t < t_on - 1e-6 || t > t_off + 1e-6;
        let want = (p[k] + charge).clamp(0.0, 150e3);
        if on {
            assert!((wr[k] - 167.55).abs() < 1e-12, "speed at {t}");
            assert!(
                (tr[k] - want / 160.0).abs() < 1e-9 * want.max(1.0),
                "torque at {t}: {}",
                tr[k]
            );
        } else if off {
            assert!(
                (wr[k] - 87.96).abs() < 1e-12 && tr[k] == 0.0,
                "idle at {t}: {} {}",
                wr[k],
                tr[k]
            );
        }
    }
    let stats = sim.stats();
    assert!(stats.events >= 2, "two located switchings: {stats:?}");
}

/// Thermostat: with the SOC ramping down from 0.65 to 0.55 and back, the
/// engine delivers p_set = 60 kW from SOC 0.6 down until SOC 0.7 up (on
/// the way back), so between t = 5 s and the end of the run (SOC reaches
/// only 0.65 again).
#[test]
fn thermostat_references() {
    use rcfsim::lib::signals::Constant;
    let mut c = Circuit::new();
    c.add(Ramp::new("S1", 0.0, 10.0, 0.65, -0.1).unwrap(), &["s1"]).unwrap();
    c.add(Ramp::new("S2", 10.0, 10.0, 0.0, 0.1).unwrap(), &["s2"]).unwrap();
    c.add(Sum::new("Soc", 1.0, 1.0).unwrap(), &["s1", "s2", "soc"]).unwrap();
    c.add(Constant::new("P", 0.0).unwrap(), &["p"]).unwrap();
    c.add(Constant::new("W", 150.0).unwrap(), &["w"]).unwrap();
    c.add(
        ems(&[("p_set", 60e3)], "thermostat"),
        &["p", "soc", "w", "wref", "tref"],
    )
    .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols: Vec<_> = ["v(tref)"].iter().map(|n| sim.column(n).unwrap()).collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.01, 20.0), &cols, &mut s).unwrap();
    let tr = s.column("v(tref)").unwrap();
    for (k, &t) in s.time.iter().enumerate() {
        if t < 5.0 - 1e-6 {
            assert_eq!(tr[k], 0.0, "off at {t}");
        } else if t > 5.0 + 1e-6 {
            assert!((tr[k] - 60e3 / 150.0).abs() < 1e-9, "on at {t}: {}", tr[k]);
        }
    }
}

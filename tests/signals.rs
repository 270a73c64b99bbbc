//! Control blocks solved with the physics, against analytic results.

mod common;

use common::*;
use rcfsim::core::prelude::*;
use rcfsim::lib::machines::DcMachine;
use rcfsim::lib::signals::{Constant, Dynamic, Linear, Pi, Step, Transducer};
use std::path::Path;

fn lag() -> Circuit {
    let mut c = Circuit::new();
    c.add(Step::new("S1", 0.1, 0.0, 2.0), &["u"]).unwrap();
    c.add(Dynamic::first_order("F1", 3.0, 0.5), &["u", "y"]).unwrap();
    c
}

/// First-order lag step response `y = 6·(1 − e^{−(t−0.1)/0.5})` with every
/// method, at its order (the step is a breakpoint, landed on exactly).
#[test]
fn first_order_lag_step_response() {
    let f = Fixture {
        name: "first-order lag",
        build: lag,
        probes: vec!["v(y)"],
        exact: Box::new(|t| {
            vec![if t <= 0.1 {
                0.0
            } else {
                6.0 * (1.0 - (-(t - 0.1) / 0.5).exp())
            }]
        }),
        tstop: 3.0,
        h: 2e-3,
        uic: false,
    };
    for m in Method::ALL {
        let (p, errs) = observed_order(&f, m);
        println!(
            "{m}: order {p:.3}, errors {:.2e} {:.2e} {:.2e}",
            errs[0], errs[1], errs[2]
        );
        assert!((p - m.order() as f64).abs() < 0.1, "{m}: order {p}");
    }
}

/// An integrator of a constant is a ramp, which every method integrates
/// exactly: `y = y0 + k·c·t` to round-off.
#[test]
fn integrator_of_a_constant_is_an_exact_ramp() {
    for m in Method::ALL {
        let mut c = Circuit::new();
        c.add(Constant::new("C1", 0.5), &["u"]).unwrap();
        c.add(Dynamic::integrator("I1", 4.0, 1.0), &["u", "y"]).unwrap();
        let mut sim = c
            .build(Options {
                method: m,
                ..Options::default()
            })
            .unwrap();
        let cols = vec![sim.column("v(y)").unwrap()];
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(0.01, 2.0), &cols, &mut s).unwrap();
        let y = s.column("v(y)").unwrap();
        for (t, v) in s.time.iter().zip(&y) {
            assert!((v - (1.0 + 2.0 * t)).abs() < 1e-12, "{m} at {t}: {v}");
        }
    }
}

/// Motor speed loop: a speed reference ramping at 50 rad/s², the error
/// through a PI with a ±24 V limit, a voltage actuator on a DC motor, and
/// a speed sensor closing the loop. With the PI on this type-0 plant the
/// loop is of type 1, so the ramp is tracked with a constant lag
/// `e∞ = rate / (ki·G(0))`, `G(0) = k/(k² + R·B)` (the motor's static
/// speed per volt); the limit holds and the integral does not wind up.
#[test]
fn pi_speed_loop_tracks_a_ramp() {
    let (r, l, k, j, b) = (1.0, 5e-3, 0.1, 1e-4, 1e-5);
    let (kp, ki, rate) = (0.5, 20.0, 50.0);
    let mut c = Circuit::new();
    c.add(Constant::new("Rate", rate), &["rate"]).unwrap();
    c.add(Dynamic::integrator("Ref", 1.0, 0.0), &["rate", "ref"]).unwrap();
    c.add(Linear::sum("Err", 1.0, -1.0), &["ref", "meas", "e"]).unwrap();
    c.add(Pi::new("Pi1", kp, ki, -24.0, 24.0), &["e", "cmd"]).unwrap();
    c.add(
        Transducer::new("Drive", &Transducer::VOLTAGE_ACTUATOR, 1.0),
        &["cmd", "a", "0"],
    )
    .unwrap();
    c.add(DcMachine::new("M1", r, l, k, j, b), &["a", "0", "shaft"])
        .unwrap();
    c.add(
        Transducer::new("Tach", &Transducer::SPEED_SENSOR, 1.0),
        &["shaft", "meas"],
    )
    .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("v(e)").unwrap(), sim.column("v(cmd)").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-4, 3.0), &cols, &mut s).unwrap();
    let e = s.column("v(e)").unwrap();
    let cmd = s.column("v(cmd)").unwrap();
    let g0 = k / (k * k + r * b);
    let e_inf = rate / (ki * g0);
    let last = *e.last().unwrap();
    println!("tracking error at 3 s: {last:.6} rad/s, analytic {e_inf:.6}");
    // The loop's slowest pole decays within a second: 1e-4 relative at 3 s.
    assert!((last - e_inf).abs() < 1e-4 * e_inf.abs().max(1e-3), "{last} vs {e_inf}");
    assert!(cmd.iter().all(|v| v.abs() <= 24.0 + 1e-9), "the output limit holds");
}

/// Gain and sum at the operating point: y = 2·(3·u1 − u2).
#[test]
fn gain_and_sum_algebra() {
    let mut c = Circuit::new();
    c.add(Constant::new("A", 1.5), &["u1"]).unwrap();
    c.add(Constant::new("B", 0.25), &["u2"]).unwrap();
    c.add(Linear::sum("S", 3.0, -1.0), &["u1", "u2", "s"]).unwrap();
    c.add(Linear::gain("G", 2.0), &["s", "y"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    sim.op().unwrap();
    assert!((sim.node_value("y").unwrap() - 2.0 * (4.5 - 0.25)).abs() < 1e-12);
}

/// A 1-D table driven by a ramp returns the piecewise-linear interpolant,
/// held beyond its ends; a 2-D table of the ADVISOR Li-ion OCV returns the
/// data at its grid points and their bilinear blend between.
#[test]
fn lookup_tables_from_csv_files() {
    use rcfsim::core::table::CsvData;
    use rcfsim::lib::signals::Lookup;
    let dir = std::env::temp_dir().join(format!("rcfsim-lut-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("curve.csv");
    std::fs::write(&f, "u,y\n0,1\n1,3\n3,2\n").unwrap();
    let t = CsvData::read(&f).unwrap().table1(None, None).unwrap();
    let mut c = Circuit::new();
    c.add(Constant::new("R", 1.0), &["r"]).unwrap();
    c.add(Dynamic::integrator("I", 1.0, -1.0), &["r", "u"]).unwrap();
    c.add(Lookup::one("L", t), &["u", "y"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("v(u)").unwrap(), sim.column("v(y)").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.05, 5.0), &cols, &mut s).unwrap();
    let (u, y) = (s.column("v(u)").unwrap(), s.column("v(y)").unwrap());
    let want = |u: f64| {
        if u <= 0.0 {
            1.0
        } else if u <= 1.0 {
            1.0 + 2.0 * u
        } else if u <= 3.0 {
            3.0 - 0.5 * (u - 1.0)
        } else {
            2.0
        }
    };
    for (a, b) in u.iter().zip(&y) {
        assert!((b - want(*a)).abs() < 1e-9, "y({a}) = {b}, want {}", want(*a));
    }
    let ocv = Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/data/li_cell_voc.csv");
    let t2 = CsvData::read(&ocv).unwrap().table2("soc", "temp_c", "voc_v").unwrap();
    let mut c = Circuit::new();
    c.add(Constant::new("S", 0.55), &["soc"]).unwrap();
    c.add(Constant::new("T", 25.0), &["temp"]).unwrap();
    c.add(Lookup::two("OCV", t2.clone()), &["soc", "temp", "v"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    sim.op().unwrap();
    let got = sim.node_value("v").unwrap();
    assert!((got - t2.eval(0.55, 25.0).0).abs() < 1e-12);
    assert!(got > 3.4 && got < 4.2, "a Li-ion cell's OCV: {got}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Saturation clips a sine exactly; a product squares it.
#[test]
fn saturation_and_product() {
    use rcfsim::core::param::ParamValues;
    use rcfsim::lib::signals::Nonlinear;
    let sat = ParamValues::resolve(Nonlinear::SATURATION.params, "S", &[("min", -0.5), ("max", 0.8)]).unwrap();
    let none = ParamValues::resolve(Nonlinear::PRODUCT.params, "P", &[]).unwrap();
    let mut c = Circuit::new();
    c.add(Constant::new("W", 2.0 * std::f64::consts::PI), &["w"]).unwrap();
    // u = sin(2πt) as the output of a harmonic oscillator made of two integrators.
    c.add(Dynamic::integrator("I1", 1.0, 0.0), &["cw", "s"]).unwrap();
    c.add(Dynamic::integrator("I2", 1.0, 1.0), &["ms", "c"]).unwrap();
    c.add(
        Nonlinear::from_params("P1", &Nonlinear::PRODUCT, &none).unwrap(),
        &["c", "w", "cw"],
    )
    .unwrap();
    c.add(Linear::gain("Neg", -1.0), &["sw", "ms"]).unwrap();
    c.add(
        Nonlinear::from_params("P2", &Nonlinear::PRODUCT, &none).unwrap(),
        &["s", "w", "sw"],
    )
    .unwrap();
    c.add(
        Nonlinear::from_params("S1", &Nonlinear::SATURATION, &sat).unwrap(),
        &["s", "clipped"],
    )
    .unwrap();
    c.add(
        Nonlinear::from_params("Sq", &Nonlinear::PRODUCT, &none).unwrap(),
        &["s", "s", "sq"],
    )
    .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![
        sim.column("v(s)").unwrap(),
        sim.column("v(clipped)").unwrap(),
        sim.column("v(sq)").unwrap(),
    ];
    let mut out = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-3, 2.0), &cols, &mut out).unwrap();
    let (s, cl, sq) = (
        out.column("v(s)").unwrap(),
        out.column("v(clipped)").unwrap(),
        out.column("v(sq)").unwrap(),
    );
    for (t, &x) in out.time.iter().zip(&s) {
        // Trapezoidal phase error at 1000 steps per period: ~(ωh)²/12·ωt ≈ 4e-5.
        assert!(
            (x - (2.0 * std::f64::consts::PI * t).sin()).abs() < 2e-4,
            "sin at {t}: {x}"
        );
    }
    for k in 0..s.len() {
        assert!((cl[k] - s[k].clamp(-0.5, 0.8)).abs() < 1e-9, "clip at {k}");
        assert!((sq[k] - s[k] * s[k]).abs() < 1e-9, "square at {k}");
    }
}

/// A thermostat: a relay switches a 200 W heater on when the block falls
/// 2 K below 313.15 K and off 2 K above it. The switching instants are
/// located events, so once in the band the temperature stays within it to
/// the event tolerance.
#[test]
fn relay_thermostat_holds_the_band() {
    use rcfsim::core::param::ParamValues;
    use rcfsim::lib::signals::Nonlinear;
    use rcfsim::lib::thermal::{Convection, HeatCapacitor, TemperatureSource};
    let relay = ParamValues::resolve(
        Nonlinear::RELAY.params,
        "R",
        &[("on", 2.0), ("off", -2.0), ("high", 200.0), ("low", 0.0)],
    )
    .unwrap();
    let mut c = Circuit::new();
    c.add(HeatCapacitor::new("C1", 1000.0, Some(293.15)).unwrap(), &["block"])
        .unwrap();
    c.add(Convection::new("H1", 2.0).unwrap(), &["block", "amb"]).unwrap();
    c.add(TemperatureSource::new("Ta", 293.15), &["amb", "0"]).unwrap();
    c.add(Constant::new("Set", 313.15), &["set"]).unwrap();
    c.add(
        Transducer::new("Ts", &Transducer::TEMPERATURE_SENSOR, 1.0),
        &["block", "meas"],
    )
    .unwrap();
    c.add(Linear::sum("E", 1.0, -1.0), &["set", "meas", "e"]).unwrap();
    c.add(
        Nonlinear::from_params("Relay", &Nonlinear::RELAY, &relay).unwrap(),
        &["e", "p"],
    )
    .unwrap();
    c.add(
        Transducer::new("Heater", &Transducer::HEAT_FLOW_ACTUATOR, 1.0),
        &["p", "0", "block"],
    )
    .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("v(block)").unwrap(), sim.column("v(p)").unwrap()];
    let mut s = MemorySink::default();
    let st = sim.tran(&TranSpec::fixed(1.0, 20_000.0).uic(), &cols, &mut s).unwrap();
    let t = s.column("v(block)").unwrap();
    let first = t.iter().position(|&x| x >= 315.15 - 1e-3).expect("reaches the band");
    let (lo, hi) = t[first..]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    println!("band [{lo:.4}, {hi:.4}] K, {} switching events", st.events);
    assert!(st.events > 10, "{st:?}");
    assert!(lo > 311.15 - 1e-3 && hi < 315.15 + 1e-3, "[{lo}, {hi}]");
}

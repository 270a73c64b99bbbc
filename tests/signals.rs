//! Control blocks solved with the physics, against analytic results.

mod common;

use common::*;
use rcfsim::core::prelude::*;
use rcfsim::lib::machines::DcMachine;
use rcfsim::lib::signals::{Constant, FirstOrder, Gain, Integrator, Pi, Pid, Ramp, Step, Sum, Transducer};
use rcfsim::ColumnByName;
use std::path::Path;

fn lag() -> Circuit {
    let mut c = Circuit::new();
    c.add(Step::new("S1", 0.1, 0.0, 2.0).unwrap(), &["u"]).unwrap();
    c.add(FirstOrder::new("F1", 3.0, 0.5).unwrap(), &["u", "y"]).unwrap();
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
    assert_order_for_every_method(&f);
}

/// An integrator of a constant is a ramp, which every method integrates
/// exactly: `y = y0 + k·c·t` to round-off.
#[test]
fn integrator_of_a_constant_is_an_exact_ramp() {
    for m in Method::ALL {
        let mut c = Circuit::new();
        c.add(Constant::new("C1", 0.5).unwrap(), &["u"]).unwrap();
        c.add(Integrator::new("I1", 4.0, 1.0).unwrap(), &["u", "y"]).unwrap();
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
    c.add(Constant::new("Rate", rate).unwrap(), &["rate"]).unwrap();
    c.add(Integrator::new("Ref", 1.0, 0.0).unwrap(), &["rate", "ref"])
        .unwrap();
    c.add(Sum::new("Err", 1.0, -1.0).unwrap(), &["ref", "meas", "e"])
        .unwrap();
    c.add(Pi::new("Pi1", kp, ki, -24.0, 24.0).unwrap(), &["e", "cmd"])
        .unwrap();
    c.add(
        Transducer::new("Drive", Transducer::VOLTAGE_ACTUATOR, 1.0).unwrap(),
        &["cmd", "a", "0"],
    )
    .unwrap();
    c.add(DcMachine::new("M1", r, l, k, j, b).unwrap(), &["a", "0", "shaft"])
        .unwrap();
    c.add(
        Transducer::new("Tach", Transducer::SPEED_SENSOR, 1.0).unwrap(),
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
    c.add(Constant::new("A", 1.5).unwrap(), &["u1"]).unwrap();
    c.add(Constant::new("B", 0.25).unwrap(), &["u2"]).unwrap();
    c.add(Sum::new("S", 3.0, -1.0).unwrap(), &["u1", "u2", "s"]).unwrap();
    c.add(Gain::new("G", 2.0).unwrap(), &["s", "y"]).unwrap();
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
    use rcfsim::lib::signals::{Lookup1d, Lookup2d};
    let dir = std::env::temp_dir().join(format!("rcfsim-lut-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("curve.csv");
    std::fs::write(&f, "u,y\n0,1\n1,3\n3,2\n").unwrap();
    let t = CsvData::read(&f).unwrap().table1(None, None).unwrap();
    let mut c = Circuit::new();
    c.add(Constant::new("R", 1.0).unwrap(), &["r"]).unwrap();
    c.add(Integrator::new("I", 1.0, -1.0).unwrap(), &["r", "u"]).unwrap();
    c.add(Lookup1d::new("L", t), &["u", "y"]).unwrap();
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
    c.add(Constant::new("S", 0.55).unwrap(), &["soc"]).unwrap();
    c.add(Constant::new("T", 25.0).unwrap(), &["temp"]).unwrap();
    c.add(Lookup2d::new("OCV", t2.clone()), &["soc", "temp", "v"]).unwrap();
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
    use rcfsim::lib::signals::{Product, Saturation};
    let sat = ParamValues::resolve(Saturation::DESCRIPTOR.params, "S", &[("min", -0.5), ("max", 0.8)]).unwrap();
    let mut c = Circuit::new();
    c.add(Constant::new("W", 2.0 * std::f64::consts::PI).unwrap(), &["w"])
        .unwrap();
    // u = sin(2πt) as the output of a harmonic oscillator made of two integrators.
    c.add(Integrator::new("I1", 1.0, 0.0).unwrap(), &["cw", "s"]).unwrap();
    c.add(Integrator::new("I2", 1.0, 1.0).unwrap(), &["ms", "c"]).unwrap();
    c.add(Product::new("P1"), &["c", "w", "cw"]).unwrap();
    c.add(Gain::new("Neg", -1.0).unwrap(), &["sw", "ms"]).unwrap();
    c.add(Product::new("P2"), &["s", "w", "sw"]).unwrap();
    c.add(Saturation::from_params("S1", &sat).unwrap(), &["s", "clipped"])
        .unwrap();
    c.add(Product::new("Sq"), &["s", "s", "sq"]).unwrap();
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
    use rcfsim::lib::signals::Relay;
    use rcfsim::lib::thermal::{Convection, HeatCapacitor, TemperatureSource};
    let relay = ParamValues::resolve(
        Relay::DESCRIPTOR.params,
        "R",
        &[("on", 2.0), ("off", -2.0), ("high", 200.0), ("low", 0.0)],
    )
    .unwrap();
    let mut c = Circuit::new();
    c.add(HeatCapacitor::new("C1", 1000.0, Some(293.15)).unwrap(), &["block"])
        .unwrap();
    c.add(Convection::new("H1", 2.0).unwrap(), &["block", "amb"]).unwrap();
    c.add(TemperatureSource::new("Ta", 293.15), &["amb", "0"]).unwrap();
    c.add(Constant::new("Set", 313.15).unwrap(), &["set"]).unwrap();
    c.add(
        Transducer::new("Ts", Transducer::TEMPERATURE_SENSOR, 1.0).unwrap(),
        &["block", "meas"],
    )
    .unwrap();
    c.add(Sum::new("E", 1.0, -1.0).unwrap(), &["set", "meas", "e"]).unwrap();
    c.add(Relay::from_params("Relay", &relay).unwrap(), &["e", "p"])
        .unwrap();
    c.add(
        Transducer::new("Heater", Transducer::HEAT_FLOW_ACTUATOR, 1.0).unwrap(),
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

fn pid_on_a_ramp() -> Circuit {
    let mut c = Circuit::new();
    c.add(Constant::new("A", 3.0).unwrap(), &["a"]).unwrap();
    c.add(Integrator::new("E", 1.0, 0.0).unwrap(), &["a", "e"]).unwrap();
    c.add(
        Pid::new("C1", 2.0, 5.0, 0.4, 0.05, f64::NEG_INFINITY, f64::INFINITY).unwrap(),
        &["e", "y"],
    )
    .unwrap();
    c
}

/// PID on a ramp error `e = a·t`: `y = kp·a·t + ki·a·t²/2 + kd·a·(1 − e^{−t/tf})`
/// (the filtered derivative of a ramp), with every method at its order.
#[test]
fn pid_response_to_a_ramp_error() {
    let (a, kp, ki, kd, tf) = (3.0, 2.0, 5.0, 0.4, 0.05);
    let f = Fixture {
        name: "PID on a ramp",
        build: pid_on_a_ramp,
        probes: vec!["v(y)"],
        exact: Box::new(move |t| vec![kp * a * t + ki * a * t * t / 2.0 + kd * a * (1.0 - (-t / tf).exp())]),
        tstop: 0.5,
        h: 1e-3,
        uic: false,
    };
    assert_order_for_every_method(&f);
}

/// Anti-windup. A constant error `E` drives a PI into its upper limit `M`
/// at `t₁ = (M − kp·E)/(ki·E)`. With clamping the integral then holds at
/// `M − kp·E`; with back-calculation it relaxes to `M − kp·E + ki·E/kt` as
/// `e^{−kt·(t − t₁)}`. At `t₂` the error reverses to `−E` and the output
/// leaves the limit at once, from `−kp·E + x(t₂)`. The limit crossing is a
/// located event, so both laws hold to the integration error of a linear
/// ODE (1e-6 at h = 1e-4 with Gear-2, exact for the clamped ramp).
#[test]
fn pi_anti_windup_clamping_and_back_calculation() {
    let (e0, kp, ki, m, t2) = (2.0, 0.5, 4.0, 3.0, 1.0);
    let t1 = (m - kp * e0) / (ki * e0);
    for kt in [0.0, 5.0] {
        let mut c = Circuit::new();
        c.add(Step::new("E", t2, e0, -e0).unwrap(), &["e"]).unwrap();
        c.add(
            Pi::new("C1", kp, ki, -10.0, m).unwrap().with_tracking(kt).unwrap(),
            &["e", "y"],
        )
        .unwrap();
        let mut sim = c
            .build(Options {
                method: Method::Gear2,
                ..Options::default()
            })
            .unwrap();
        let cols = vec![sim.column("v(y)").unwrap(), sim.column("C1.x").unwrap()];
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-4, 1.2), &cols, &mut s).unwrap();
        let (y, x) = (s.column("v(y)").unwrap(), s.column("c1.x").unwrap());
        let x_at = |t: f64| {
            if t <= t1 {
                ki * e0 * t
            } else if kt == 0.0 {
                m - kp * e0
            } else {
                let xinf = m - kp * e0 + ki * e0 / kt;
                xinf + (m - kp * e0 - xinf) * (-kt * (t - t1)).exp()
            }
        };
        let mut worst: f64 = 0.0;
        for (k, &t) in s.time.iter().enumerate() {
            if t > t2 + 1e-12 {
                // After the reversal: inside the limits, x falls at ki·E.
                let xe = x_at(t2) - ki * e0 * (t - t2);
                worst = worst.max((x[k] - xe).abs()).max((y[k] - (-kp * e0 + xe)).abs());
            } else {
                let xe = x_at(t);
                worst = worst.max((x[k] - xe).abs()).max((y[k] - (kp * e0 + xe).min(m)).abs());
            }
        }
        println!("kt = {kt}: worst error {worst:.2e}");
        assert!(worst < 1e-6, "kt = {kt}: {worst}");
    }
}

/// Slew-rate limiter on a unit step at 0.1 s (rising 2/s, td = 10 ms): the
/// output ramps at 2/s until the tracking error `1 − y` falls to
/// `rising·td`, then approaches 1 as `e^{−(t − t*)/td}`. Tolerance 1e-4: the
/// first-order error of BE on the tail (h/td = 1e-2 of an amplitude 0.02);
/// the output never rises faster than `rising`.
#[test]
fn rate_limiter_ramps_then_tracks() {
    use rcfsim::lib::signals::RateLimiter;
    let (rise, td) = (2.0, 0.01);
    let ts = 0.1 + (1.0 - rise * td) / rise;
    for m in Method::ALL {
        let mut c = Circuit::new();
        c.add(Step::new("U", 0.1, 0.0, 1.0).unwrap(), &["u"]).unwrap();
        c.add(RateLimiter::new("L1", rise, -rise, td).unwrap(), &["u", "y"])
            .unwrap();
        let mut sim = c
            .build(Options {
                method: m,
                ..Options::default()
            })
            .unwrap();
        let cols = vec![sim.column("v(y)").unwrap()];
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-4, 0.8), &cols, &mut s).unwrap();
        let y = s.column("v(y)").unwrap();
        let exact = |t: f64| {
            if t <= 0.1 {
                0.0
            } else if t <= ts {
                rise * (t - 0.1)
            } else {
                1.0 - rise * td * (-(t - ts) / td).exp()
            }
        };
        let worst = s
            .time
            .iter()
            .zip(&y)
            .map(|(&t, v)| (v - exact(t)).abs())
            .fold(0.0, f64::max);
        let steepest = s
            .time
            .windows(2)
            .zip(y.windows(2))
            .map(|(t, y)| (y[1] - y[0]) / (t[1] - t[0]))
            .fold(f64::NEG_INFINITY, f64::max);
        println!("{m}: worst {worst:.2e}, steepest {steepest:.6}");
        assert!(worst < 1e-4, "{m}: {worst}");
        // The crossing into the limit is located by interpolating the rate
        // between the left limit of the input's jump (rate 0) and the step's
        // end; the sliver of tracking before it adds < 1e-3 to one slope.
        assert!(steepest <= rise * (1.0 + 1e-3), "{m}: rises at {steepest}");
    }
}

/// Power sensors: a shaft held at ω by a speed source turns a damper
/// through a shaft power sensor (`P = d·ω²`), a sinusoidal voltage feeds a
/// resistor through an electrical power sensor (`P = v²/R` at every step,
/// the Newton solution of a bilinear row, to 1e-9 relative).
#[test]
fn power_sensors_measure_through_times_across() {
    use rcfsim::lib::electrical::basic::Resistor;
    use rcfsim::lib::electrical::sources::{VoltageSource, Waveform};
    use rcfsim::lib::rotational::{Damper, SpeedSource};
    let mut c = Circuit::new();
    c.add(SpeedSource::new("W", 10.0), &["a", "0"]).unwrap();
    c.add(
        Transducer::new("P1", Transducer::SHAFT_POWER_SENSOR, 1.0).unwrap(),
        &["a", "b", "pm"],
    )
    .unwrap();
    c.add(Damper::new("D", 2.0).unwrap(), &["b", "0"]).unwrap();
    let wave = Waveform::Sin {
        vo: 1.0,
        va: 10.0,
        freq: 50.0,
        td: 0.0,
        theta: 0.0,
        phase: 0.0,
    };
    c.add(VoltageSource::new("V1", wave).unwrap(), &["p", "0"]).unwrap();
    c.add(
        Transducer::new("P2", Transducer::POWER_SENSOR, 1.0).unwrap(),
        &["p", "q", "q", "0", "pe"],
    )
    .unwrap();
    c.add(Resistor::new("R1", 5.0).unwrap(), &["q", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols: Vec<_> = ["v(pm)", "v(pe)", "v(p)"]
        .iter()
        .map(|p| sim.column(p).unwrap())
        .collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-4, 0.04), &cols, &mut s).unwrap();
    let (pm, pe, v) = (
        s.column("v(pm)").unwrap(),
        s.column("v(pe)").unwrap(),
        s.column("v(p)").unwrap(),
    );
    for k in 0..s.time.len() {
        assert!((pm[k] - 200.0).abs() < 1e-9 * 200.0, "shaft power {}", pm[k]);
        let p = v[k] * v[k] / 5.0;
        assert!(
            (pe[k] - p).abs() <= 1e-9 * p.max(1.0),
            "at {}: {} vs {p}",
            s.time[k],
            pe[k]
        );
    }
}

/// A ramp (0.3 s to 0.8 s, from 1 rising by 2) is exact at every output
/// time, and its corners are breakpoints (0.07 s steps divide neither).
/// The trapezoidal integral of a piecewise-linear signal is exact except
/// for the short backward-Euler restart step after each corner
/// (`0.01·h`), which errs by `(0.01·h)²·|slope change|/2 ≈ 1e-6`:
/// tolerance 1e-5 (without the corners landed on, the error is 1e-3).
#[test]
fn ramp_source_and_its_exact_integral() {
    let (t0, dur, off, h) = (0.3, 0.5, 1.0, 2.0);
    let r = |t: f64| off + h * ((t - t0) / dur).clamp(0.0, 1.0);
    // ∫₀ᵗ r: off·t + h·(ramp area)
    let area = |t: f64| {
        let a = ((t - t0).clamp(0.0, dur)).powi(2) / (2.0 * dur);
        let b = (t - t0 - dur).max(0.0);
        off * t + h * (a + b)
    };
    let mut c = Circuit::new();
    c.add(Ramp::new("R", t0, dur, off, h).unwrap(), &["u"]).unwrap();
    c.add(Integrator::new("I", 1.0, 0.0).unwrap(), &["u", "y"]).unwrap();
    let mut sim = c
        .build(Options {
            method: Method::Trapezoidal,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("v(u)").unwrap(), sim.column("v(y)").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.07, 1.4), &cols, &mut s).unwrap();
    let (u, y) = (s.column("v(u)").unwrap(), s.column("v(y)").unwrap());
    for (k, &t) in s.time.iter().enumerate() {
        assert!((u[k] - r(t)).abs() < 1e-12, "ramp at {t}: {}", u[k]);
        assert!(
            (y[k] - area(t)).abs() < 1e-5,
            "integral at {t}: {} vs {}",
            y[k],
            area(t)
        );
    }
}

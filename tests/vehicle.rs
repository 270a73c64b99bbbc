//! The vehicle components (body, wheel with tyre slip, rolling wheel)
//! against closed forms, an independent integration of the road load over
//! CBD14, the energy ledger and the thesis's slip experiment.

mod common;

use common::run_deck;
use rcfsim::core::param::ParamValues;
use rcfsim::core::prelude::*;
use rcfsim::lib::rotational::{SpeedSource, TorqueSource};
use rcfsim::lib::signals::{Constant, Transducer};
use rcfsim::lib::translational::{ForceSource, VelocitySource};
use rcfsim::lib::vehicle::{Pacejka, RollingWheel, SlipWheel, VehicleBody};
use rcfsim::ColumnByName;

/// Table 8-1: the bus.
const M: f64 = 19_500.0;
const R_WHEEL: f64 = 0.47;
const CD: f64 = 0.65;
const CR: f64 = 0.012;
const AREA: f64 = 7.4;
const RHO: f64 = 1.29;
/// Standard gravity, the body's default.
const G: f64 = 9.80665;

fn body(name: &str, extra: &[(&str, f64)]) -> VehicleBody {
    let mut given = vec![("m", M), ("cd", CD), ("area", AREA), ("rho", RHO), ("cr", CR)];
    given.extend_from_slice(extra);
    let p = ParamValues::resolve(VehicleBody::DESCRIPTOR.params, name, &given).unwrap();
    VehicleBody::from_params(name, &p).unwrap()
}

fn last(s: &MemorySink, col: &str) -> f64 {
    *s.column(col)
        .unwrap_or_else(|| panic!("no column {col}"))
        .last()
        .unwrap()
}

/// (time, speed) rows of the CBD14 file, read here without rcfsim.
fn cbd14() -> Vec<(f64, f64)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/netlists/data/cbd14_0p1s.csv");
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap().trim(), "time_s,speed_mps");
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split(',').map(|x| x.trim().parse::<f64>().unwrap());
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect()
}

/// The road-load energy at the wheels (traction, braking) in kWh,
/// integrated independently: the speed is linear between the rows, so the
/// acceleration is constant in each segment; the power
/// `(M·a + M·g·Cr + ½ρACd·v²)·v` (rolling only while moving) is
/// integrated over each segment by the midpoint rule on 50 sub-intervals,
/// and each segment's work counts as traction or braking by its sign.
fn road_load_reference() -> (f64, f64) {
    let rows = cbd14();
    let ka = 0.5 * RHO * AREA * CD;
    let (mut trac, mut brake) = (0.0, 0.0);
    for w in rows.windows(2) {
        let ((t0, v0), (t1, v1)) = (w[0], w[1]);
        let h = t1 - t0;
        let a = (v1 - v0) / h;
        let n = 50;
        let mut work = 0.0;
        for k in 0..n {
            let v = v0 + (v1 - v0) * (k as f64 + 0.5) / n as f64;
            let roll = if v > 0.0 { M * G * CR } else { 0.0 };
            work += (M * a + roll + ka * v * v) * v * h / n as f64;
        }
        if work > 0.0 {
            trac += work;
        } else {
            brake += work;
        }
    }
    (trac / 3.6e6, brake / 3.6e6)
}

/// Issue 6 item 10. The independent integration reproduces the issue's
/// +5.105 / −2.850 kWh to their last quoted digit (±0.0005 kWh), and the
/// vehicle body driven by the cycle (netlists/vehicle/road_load_cbd14.cir:
/// the cycle speed imposed on the body's node by a velocity actuator)
/// agrees with it within the issue's 0.5 %. The run steps on every row of
/// the cycle (breakpoints), so its inertial work is exact and only the
/// trapezoidal rule on the drag and rolling power differs (O(h²)): it
/// must also agree within 1e-4.
#[test]
fn road_load_over_cbd14_matches_the_independent_integration() {
    let (trac_ref, brake_ref) = road_load_reference();
    println!("independent: traction {trac_ref:.5} kWh, braking {brake_ref:.5} kWh");
    assert!((trac_ref - 5.105).abs() <= 5e-4, "traction reference {trac_ref}");
    assert!((brake_ref + 2.850).abs() <= 5e-4, "braking reference {brake_ref}");

    let s = run_deck("netlists/vehicle/road_load_cbd14.cir");
    let trac = last(&s, "aveh.e_traction") / 3.6e6;
    let brake = last(&s, "aveh.e_braking") / 3.6e6;
    let (et, eb) = ((trac - trac_ref) / trac_ref, (brake - brake_ref) / brake_ref);
    println!("rcfsim: traction {trac:.5} kWh ({et:+.2e}), braking {brake:.5} kWh ({eb:+.2e})");
    assert!(et.abs() < 5e-3 && eb.abs() < 5e-3);
    assert!(et.abs() < 1e-4 && eb.abs() < 1e-4);

    // The distance is the integral of the piecewise-linear speed: exact
    // up to round-off (1e-9 relative).
    let rows = cbd14();
    let dist: f64 = rows
        .windows(2)
        .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
        .sum();
    let d = last(&s, "aveh.distance");
    assert!((d - dist).abs() < 1e-9 * dist, "distance {d} against {dist}");
}

/// Coast-down from 20 m/s on a flat road: `M·dv/dt = −k·v² − R` (drag and
/// constant rolling resistance) has `v(t) = a·tan(θ₀ − b·t)` with
/// `a = √(R/k)`, `b = √(k·R)/M`, `θ₀ = atan(v₀/a)`, and distance
/// `x(t) = (M/k)·ln(cos(θ₀ − b·t)/cos θ₀)`. Compared while v > 1 m/s, where
/// the rolling resistance's tanh regularisation (v_reg = 0.01 m/s) is 1 to
/// round-off. Trapezoidal at 10 ms: a global error of order h²·v''' —
/// 1e-6 relative is the bound (observed ~1e-8).
#[test]
fn coast_down_follows_the_closed_form() {
    let v0 = 20.0;
    let mut c = Circuit::new();
    c.add(body("veh", &[("ic", v0)]), &["v"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("veh.speed").unwrap(), sim.column("veh.distance").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.01, 300.0).uic(), &cols, &mut s).unwrap();
    let k = 0.5 * RHO * AREA * CD;
    let r = M * G * CR;
    let (a, b) = ((r / k).sqrt(), (k * r).sqrt() / M);
    let th0 = (v0 / a).atan();
    let (v, x) = (s.column("veh.speed").unwrap(), s.column("veh.distance").unwrap());
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for (i, &t) in s.time.iter().enumerate() {
        let ve = a * (th0 - b * t).tan();
        if ve < 1.0 {
            break;
        }
        let xe = M / k * ((th0 - b * t).cos() / th0.cos()).ln();
        worst = worst
            .max(((v[i] - ve) / ve).abs())
            .max(if t > 0.0 { ((x[i] - xe) / xe).abs() } else { 0.0 });
        checked += 1;
    }
    println!("coast-down: {checked} points, worst relative error {worst:e}");
    assert!(checked > 10_000, "{checked}");
    assert!(worst < 1e-6, "{worst}");
}

/// The bus accelerated by a constant motor torque through the lossy gear
/// (ratio 16.1, η 0.9: `T = 16.1·0.9·440 N·m` at the wheels, eq. 4-18) and
/// a rolling wheel (netlists/vehicle/acceleration.cir): `M_e·dv/dt = F₀ − k·v²`
/// with `F₀ = T/r − M·g·Cr` (4-19), `M_e = M + J/r²`, so
/// `v(t) = v∞·tanh(t·√(F₀·k)/M_e)`, `v∞ = √(F₀/k)`. The tanh regularisation
/// of the rolling resistance at the start (below ~0.03 m/s) shifts the
/// speed by about `g·Cr·v_reg/a` ≈ 2e-3 m/s; 1e-3 relative from 10 s on
/// bounds it and the O(h²) integration error.
#[test]
fn acceleration_test_follows_the_closed_form() {
    let s = run_deck("netlists/vehicle/acceleration.cir");
    let (tw, j) = (440.0 * 16.1 * 0.9, 27.0);
    let k = 0.5 * RHO * AREA * CD;
    let f0 = tw / R_WHEEL - M * G * CR;
    let me = M + j / (R_WHEEL * R_WHEEL);
    let vinf = (f0 / k).sqrt();
    let v = s.column("aveh.speed").unwrap();
    let w = s.column("awh.w").unwrap();
    let wm = s.column("v(motor)").unwrap();
    let mut worst: f64 = 0.0;
    for (i, &t) in s.time.iter().enumerate().filter(|(_, &t)| t >= 10.0) {
        let ve = vinf * (t * (f0 * k).sqrt() / me).tanh();
        worst = worst.max(((v[i] - ve) / ve).abs());
        // No slip: the wheel speed is v/r to round-off.
        assert!((w[i] * R_WHEEL - v[i]).abs() < 1e-9 * v[i].max(1.0));
        // Eq. 4-20: v = ω_motor·r/16.1, to round-off.
        assert!((wm[i] * R_WHEEL / 16.1 - v[i]).abs() < 1e-9 * v[i].max(1.0));
    }
    println!("acceleration: worst relative error {worst:e}");
    assert!(worst < 1e-3, "{worst}");
    // Load transfer: the rear axle gains M·a·hg/L + the drag's and the
    // rolling resistance's moments (4-13); front + rear = M·g (flat road).
    let (wf, wr) = (last(&s, "aveh.load_front"), last(&s, "aveh.load_rear"));
    assert!((wf + wr - M * G).abs() < 1e-6 * M * G, "{wf} + {wr}");
    let l = 4.3 + 2.9;
    let acc = last(&s, "aveh.a");
    let vl = *v.last().unwrap();
    let transfer = (1.2 * (M * acc + k * vl * vl) + R_WHEEL * M * G * CR) / l;
    assert!((wr - (4.3 / l * M * G + transfer)).abs() < 1e-6 * M * G, "rear {wr}");
}

/// A constant grade (0.05 rad) and head wind (3 m/s) from signal inputs,
/// at a speed imposed by a velocity actuator (10 m/s, from rest at UIC):
/// the tractive force at constant speed is `k·(v+w)² + M·g·(Cr(v)·cos α +
/// sin α)` with the speed-dependent rolling resistance of eq. 4-4
/// (`cr = 0.01, cr_v = 3.6e-4 s/m`); the potential energy is
/// `M·g·sin α·distance`. Algebraic and exactly integrated quantities:
/// 1e-9 relative (round-off and Newton's tolerance).
#[test]
fn grade_wind_and_speed_dependent_rolling() {
    let (alpha, wind, v) = (0.05, 3.0, 10.0);
    let mut c = Circuit::new();
    c.add(Constant::new("Cg", alpha).unwrap(), &["alpha"]).unwrap();
    c.add(Constant::new("Cw", wind).unwrap(), &["wind"]).unwrap();
    c.add(Constant::new("Cv", v).unwrap(), &["vref"]).unwrap();
    c.add(
        Transducer::new("Av", Transducer::VELOCITY_ACTUATOR, 1.0).unwrap(),
        &["vref", "v", "0"],
    )
    .unwrap();
    c.add(
        body("veh", &[("cr", 0.01), ("cr_v", 3.6e-4)]).with_inputs(2),
        &["v", "alpha", "wind"],
    )
    .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let names = ["veh.f_tract", "veh.distance", "veh.e_pot", "veh.f_roll", "veh.f_aero"];
    let cols: Vec<Column> = names.iter().map(|n| sim.column(n).unwrap()).collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.1, 10.0), &cols, &mut s).unwrap();
    let k = 0.5 * RHO * AREA * CD;
    let roll = M * G * (0.01 + 3.6e-4 * v) * alpha.cos();
    let expect = k * (v + wind).powi(2) + roll + M * G * alpha.sin();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert!(close(last(&s, "veh.f_roll"), roll), "{}", last(&s, "veh.f_roll"));
    assert!(close(last(&s, "veh.f_aero"), k * (v + wind).powi(2)));
    assert!(
        close(last(&s, "veh.f_tract"), expect),
        "{} vs {expect}",
        last(&s, "veh.f_tract")
    );
    assert!(close(last(&s, "veh.distance"), v * 10.0));
    assert!(close(last(&s, "veh.e_pot"), M * G * alpha.sin() * v * 10.0));
}

/// The energy ledger closes to 1e-6 (the issue's bar): the bus on a 3 %
/// grade with a head wind, driven by a torque at the hub of a rolling
/// wheel with inertia and viscous friction, trapezoidal at 1 ms for 20 s.
/// Supplied: the torque source; dissipated: drag, rolling, hub friction;
/// stored: kinetic energy of body and wheel, potential energy.
#[test]
fn energy_ledger_closes_with_rolling_wheel() {
    let mut c = Circuit::new();
    c.add(TorqueSource::new("T1", 8000.0), &["0", "hub"]).unwrap();
    c.add(RollingWheel::new("W1", R_WHEEL, 27.0, 2.0).unwrap(), &["hub", "v"])
        .unwrap();
    c.add(body("veh", &[("grade", 0.03), ("wind", 2.0)]), &["v"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("veh.speed").unwrap()];
    sim.tran(&TranSpec::fixed(1e-3, 20.0).uic(), &cols, &mut NullSink)
        .unwrap();
    let l = sim.ledger().clone();
    println!("{l:?}, closure {:e}", l.closure_error());
    assert!(l.supplied > 1e5 && l.stored > 1e5 && l.dissipated > 1e4, "{l:?}");
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

/// The same with the slip wheel (7,000 N·m per tyre of the slip deck, below
/// the friction peak) in place of the rolling wheel: the slip losses
/// `F_x·(r·ω − v)` join the dissipated power. Trapezoidal at 1 ms from a
/// standing start, for 10 s: 1e-6.
#[test]
fn energy_ledger_closes_with_slip_wheel() {
    let mut c = Circuit::new();
    c.add(TorqueSource::new("T1", 4.0 * 7000.0), &["0", "hub"]).unwrap();
    let w = SlipWheel::new(
        "W1",
        R_WHEEL,
        27.0,
        1.0,
        0.6 * M * G,
        Pacejka::road("dry").unwrap(),
        0.5,
    )
    .unwrap();
    c.add(w, &["hub", "v"]).unwrap();
    c.add(body("veh", &[]), &["v"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("w1.p_slip").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-3, 10.0).uic(), &cols, &mut s).unwrap();
    let l = sim.ledger().clone();
    println!("{l:?}, closure {:e}", l.closure_error());
    assert!(*s.column("w1.p_slip").unwrap().last().unwrap() > 0.0);
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

/// Pacejka's magic formula peaks at `C·atan(φ) = π/2`, where `μ = D`: for
/// every road preset of table 4-3 the peak found by bisection gives D to
/// 1e-12, a scan of 100,000 slips never exceeds it, and a wheel held at
/// that slip by two speed sources (operating point) pushes the body with
/// `D·F_z` — checked on the force the body's speed source delivers, to
/// 1e-9 (Newton's tolerance on an algebraic system).
#[test]
fn pacejka_peak_force_is_d_times_the_load() {
    let fz = 50_000.0;
    for (road, p) in Pacejka::PRESETS {
        let (s_peak, mu_peak) = p.peak();
        assert!((mu_peak - p.d).abs() < 1e-12, "{road}: {mu_peak}");
        assert!(s_peak > 0.0 && s_peak < 1.0, "{road}: {s_peak}");
        let scan = (0..=100_000).map(|k| p.mu(k as f64 * 1e-5).0).fold(0.0, f64::max);
        assert!(scan <= p.d + 1e-12 && scan > p.d - 1e-6, "{road}: {scan}");
        // Hub speed for slip s_peak at v = 10 m/s with the floor v_min:
        // (a − v)² = s²·(a² + v_min²), a = r·ω.
        let (v, vmin, s) = (10.0, 0.5, s_peak);
        let a = (v + (v * v - (1.0 - s * s) * (v * v - s * s * vmin * vmin)).sqrt()) / (1.0 - s * s);
        let mut c = Circuit::new();
        c.add(SpeedSource::new("Sw", a / R_WHEEL), &["hub", "0"]).unwrap();
        let w = SlipWheel::new("W1", R_WHEEL, 0.0, 0.0, fz, p, vmin).unwrap();
        c.add(w, &["hub", "body"]).unwrap();
        c.add(VelocitySource::new("Sv", v), &["body", "0"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        sim.op().unwrap();
        let slip = sim.probe(&sim.column("w1.slip").unwrap());
        // The source's force into its first terminal: the wheel pushes
        // the body node with F_x, so the source takes F_x from it.
        let f = sim.probe(&sim.column("sv.f").unwrap());
        println!("{road}: s_peak {s_peak:.5}, slip {slip:.5}, force {f:.3} N");
        assert!((slip - s_peak).abs() < 1e-9, "{road}: slip {slip}");
        assert!((f.abs() - p.d * fz).abs() < 1e-9 * fz, "{road}: force {f}");
    }
}

/// The thesis's slip experiment (section 8.3, figure 8-5;
/// netlists/vehicle/slip_test.cir): 7,000 N·m per tyre stays below the
/// dry-tarmac traction limit, so the slip settles below the friction
/// peak and the wheel rolls a few per cent faster than the vehicle;
/// 15,000 N·m exceeds it, the slip passes the peak and the wheel spins
/// (slip → 1, wheel speed many times the vehicle's), while the force stays
/// bounded by the peak D·F_z. The deck's traction limit lies between the
/// two torques (checked first, so the test cannot pass vacuously).
#[test]
fn slip_experiment_low_torque_grips_high_torque_spins() {
    let s = run_deck("netlists/vehicle/slip_test.cir");
    let fx_max = last(&s, "awh7.fx_max");
    let t_limit_per_tyre = fx_max * R_WHEEL / 4.0;
    println!("traction limit per tyre: {t_limit_per_tyre:.0} N*m");
    assert!(7000.0 < t_limit_per_tyre && t_limit_per_tyre < 15000.0);
    let (s_peak, _) = Pacejka::road("dry").unwrap().peak();

    // 7,000 N·m: after the start (0.1 s), slip below the peak, never spinning.
    let slip7 = s.column("awh7.slip").unwrap();
    for (i, &t) in s.time.iter().enumerate().filter(|(_, &t)| t >= 0.1) {
        assert!(slip7[i] > 0.0 && slip7[i] < s_peak, "t = {t}: slip {}", slip7[i]);
    }
    let (v7, vw7) = (last(&s, "aveh7.speed"), last(&s, "awh7.v_wheel"));
    println!(
        "7,000 N*m: v {v7:.3} m/s, wheel {vw7:.3} m/s, slip {:.4}",
        slip7.last().unwrap()
    );
    assert!(vw7 > v7 && vw7 < 1.1 * v7);
    assert!(last(&s, "awh7.fx") < fx_max);

    // 15,000 N·m: past the peak and spinning.
    let slip15 = last(&s, "awh15.slip");
    let (v15, vw15) = (last(&s, "aveh15.speed"), last(&s, "awh15.v_wheel"));
    println!("15,000 N*m: v {v15:.3} m/s, wheel {vw15:.3} m/s, slip {slip15:.4}");
    assert!(slip15 > 0.9, "slip {slip15}");
    assert!(vw15 > 10.0 * v15);
    assert_eq!(last(&s, "awh15.spinning"), 1.0);
    let fx15 = s.column("awh15.fx").unwrap();
    assert!(fx15.iter().all(|f| *f <= fx_max * (1.0 + 1e-9)));
}

/// Bad input is an error, never a panic: an unknown road, a custom E
/// above 1, a zero mass, a negative wheel inertia.
#[test]
fn bad_vehicle_parameters_are_errors() {
    let p = ParamValues::resolve_with_text(
        SlipWheel::DESCRIPTOR.params,
        "w1",
        &[("r", 0.47), ("j", 1.0), ("fz", 1e4)],
        &[("road", "gravel".to_string())],
    )
    .unwrap();
    let e = SlipWheel::from_params("w1", &p).unwrap_err().to_string();
    assert!(e.contains("road") && e.contains("gravel"), "{e}");
    assert!(ParamValues::resolve(
        SlipWheel::DESCRIPTOR.params,
        "w1",
        &[("r", 0.47), ("j", 1.0), ("fz", 1e4), ("pac_e", 1.5)]
    )
    .is_err());
    assert!(ParamValues::resolve(VehicleBody::DESCRIPTOR.params, "veh", &[("m", 0.0)]).is_err());
    assert!(ParamValues::resolve(RollingWheel::DESCRIPTOR.params, "rw", &[("r", 0.47), ("j", -1.0)]).is_err());
    assert!(RollingWheel::new("rw", 0.0, 0.0, 0.0).is_err());
    assert!(SlipWheel::new("w", 0.47, 1.0, 0.0, f64::NAN, Pacejka::road("ice").unwrap(), 0.5).is_err());
    // A custom coefficient overrides the preset.
    let p = ParamValues::resolve_with_text(
        SlipWheel::DESCRIPTOR.params,
        "w2",
        &[("r", 0.47), ("j", 1.0), ("fz", 1e4), ("pac_d", 0.7)],
        &[("road", "WET".to_string())],
    )
    .unwrap();
    let t = SlipWheel::from_params("w2", &p).unwrap().tyre();
    assert_eq!((t.b, t.c, t.d, t.e), (12.0, 2.3, 0.7, 1.0));
}

/// A force source against a body with only a mass (no resistances): the
/// acceleration is F/M exactly, whatever the method (a linear momentum
/// state); and a body that is not moving, with nothing driving it, stays
/// at rest on a flat road (the rolling resistance's regularisation gives
/// no force at zero speed).
#[test]
fn plain_mass_and_rest() {
    let p = ParamValues::resolve(VehicleBody::DESCRIPTOR.params, "b1", &[("m", 1000.0)]).unwrap();
    let mut c = Circuit::new();
    c.add(ForceSource::new("F1", 500.0), &["0", "v"]).unwrap();
    c.add(VehicleBody::from_params("b1", &p).unwrap(), &["v"]).unwrap();
    c.add(body("b2", &[]), &["rest"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("b1.speed").unwrap(), sim.column("b2.speed").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.1, 10.0).uic(), &cols, &mut s).unwrap();
    // 1e-12 relative: exact integration of a constant force.
    assert!((last(&s, "b1.speed") - 5.0).abs() < 1e-12 * 5.0);
    assert_eq!(last(&s, "b2.speed"), 0.0);
}

/// Braking to standstill with the slip wheel (Gear-2, 1 ms), from 10 m/s:
/// a friction brake on the hub at full command. Moderate braking
/// (20 kN·m on the axle, below the 54 kN·m friction limit) keeps the slip
/// small and negative; hard braking (80 kN·m) locks the wheel, the slip goes
/// to −1 and the bus slides on the locked tyre's friction μ(−1)·F_z. Both
/// come to rest and stay there without chatter: this checks that the slip
/// regularisation makes standstill well posed.
#[test]
fn braking_to_standstill_grips_or_locks() {
    use rcfsim::lib::rotational::Brake;
    let fz = 0.6 * M * G;
    let tyre = Pacejka::road("dry").unwrap();
    for (tau, locks) in [(20_000.0, false), (80_000.0, true)] {
        let mut c = Circuit::new();
        c.add(Constant::new("Cu", 1.0).unwrap(), &["u"]).unwrap();
        c.add(Brake::new("B1", tau, 0.1).unwrap(), &["hub", "u"]).unwrap();
        let w = SlipWheel::from_params(
            "W1",
            &ParamValues::resolve(
                SlipWheel::DESCRIPTOR.params,
                "W1",
                &[("r", R_WHEEL), ("j", 27.0), ("fz", fz), ("wic", 10.0 / R_WHEEL)],
            )
            .unwrap(),
        )
        .unwrap();
        // The default road is dry tarmac.
        assert_eq!(w.tyre(), tyre);
        c.add(w, &["hub", "v"]).unwrap();
        c.add(body("veh", &[("ic", 10.0)]), &["v"]).unwrap();
        let mut sim = c
            .build(Options {
                method: Method::Gear2,
                ..Options::default()
            })
            .unwrap();
        let names = ["veh.speed", "w1.slip", "w1.w", "veh.a"];
        let cols: Vec<Column> = names.iter().map(|n| sim.column(n).unwrap()).collect();
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-3, 12.0).uic(), &cols, &mut s).unwrap();
        let (v, slip, wv, a) = (
            s.column("veh.speed").unwrap(),
            s.column("w1.slip").unwrap(),
            s.column("w1.w").unwrap(),
            s.column("veh.a").unwrap(),
        );
        // Mid-stop (5 m/s): the slip and the deceleration.
        let i = v.iter().position(|&x| x < 5.0).expect("slows below 5 m/s");
        println!(
            "brake {tau}: at 5 m/s slip {:.4}, a {:.3} m/s², stops at {:?} s",
            slip[i],
            a[i],
            v.iter().position(|&x| x < 1e-3).map(|k| s.time[k])
        );
        if locks {
            // Sliding: |slip| near 1 and the deceleration of the sliding
            // friction plus drag and rolling, to 2 % (the wheel is not
            // quite stopped: the brake's tanh lets it creep).
            assert!(slip[i] < -0.95, "slip {}", slip[i]);
            let k = 0.5 * RHO * AREA * CD;
            let expect = -(tyre.mu(1.0).0 * fz + M * G * CR + k * 25.0) / M;
            assert!((a[i] - expect).abs() < 0.02 * expect.abs(), "a {} vs {expect}", a[i]);
        } else {
            assert!(slip[i] < 0.0 && slip[i] > -0.05, "slip {}", slip[i]);
        }
        // At rest for the last 2 s: speeds below 1 mm/s, no sign chatter.
        for (k, &t) in s.time.iter().enumerate().filter(|(_, &t)| t >= 10.0) {
            assert!(
                v[k].abs() < 1e-3 && (wv[k] * R_WHEEL).abs() < 1e-3,
                "t {t}: v {} ω {}",
                v[k],
                wv[k]
            );
        }
    }
}

/// Grade against distance (netlists/vehicle/hill.cir): the body's distance,
/// integrated by a signal integrator from a speed sensor, looks the grade
/// up in a distance table; at a constant 10 m/s with a 3 m/s head wind the
/// potential energy at the top is `M·g·∫sin α(x) dx` (the table's linear
/// interpolation integrated here by the midpoint rule on 1 cm) and returns
/// to zero after the descent. 1e-5 relative: the trapezoidal sum of
/// `F_grade·v` over 0.1 s steps across the 50 m transitions (O(h²)).
/// On the flat the tractive force is `k·13² + M·g·Cr` to 1e-9.
#[test]
fn hill_by_distance_table_stores_and_returns_potential_energy() {
    let s = run_deck("netlists/vehicle/hill.cir");
    let profile = [
        (0.0, 0.0),
        (200.0, 0.0),
        (250.0, 0.04),
        (550.0, 0.04),
        (600.0, 0.0),
        (800.0, 0.0),
    ];
    let grade = |x: f64| {
        let k = profile.windows(2).position(|w| x <= w[1].0).unwrap();
        let ((x0, a0), (x1, a1)) = (profile[k], profile[k + 1]);
        a0 + (a1 - a0) * (x - x0) / (x1 - x0)
    };
    let n = 60_000;
    let height: f64 = (0..n).map(|i| grade((i as f64 + 0.5) * 0.01).sin() * 0.01).sum();
    let e_pot = s.column("aveh.e_pot").unwrap();
    let top = e_pot.iter().cloned().fold(f64::MIN, f64::max);
    println!(
        "top: {top:.1} J against {:.1} J; end {:e} J",
        M * G * height,
        e_pot.last().unwrap()
    );
    assert!((top - M * G * height).abs() < 1e-5 * top, "{top}");
    assert!(e_pot.last().unwrap().abs() < 1e-6 * top);
    let k = 0.5 * RHO * AREA * CD;
    let flat = k * 13.0 * 13.0 + M * G * CR;
    assert!((last(&s, "aveh.f_tract") - flat).abs() < 1e-9 * flat);
}

//! The mechanical and thermal basic elements against analytic solutions,
//! with every integration method (the harness of the accuracy suite).

mod common;

use common::*;
use nalgebra::{Matrix2, Vector2};
use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::sources::VoltageSource;
use rcfsim::lib::machines::DcMachine;
use rcfsim::lib::{rotational, thermal, translational};
use rcfsim::ColumnByName;

fn spin_down() -> Circuit {
    let mut c = Circuit::new();
    c.add(rotational::Inertia::new("J1", 0.5, Some(100.0)).unwrap(), &["shaft"])
        .unwrap();
    c.add(rotational::Damper::new("D1", 0.1).unwrap(), &["shaft", "0"])
        .unwrap();
    c
}

fn spring_mass() -> Circuit {
    let mut c = Circuit::new();
    c.add(translational::Mass::new("M1", 2.0, Some(1.0)).unwrap(), &["body"])
        .unwrap();
    c.add(
        translational::TSpring::new("K1", 50.0, Some(0.0)).unwrap(),
        &["body", "0"],
    )
    .unwrap();
    c
}

fn thermal_rc() -> Circuit {
    let mut c = Circuit::new();
    c.add(
        thermal::HeatCapacitor::new("C1", 1000.0, Some(300.0)).unwrap(),
        &["cell"],
    )
    .unwrap();
    c.add(thermal::ThermalConductor::new("G1", 2.0).unwrap(), &["cell", "amb"])
        .unwrap();
    c.add(thermal::TemperatureSource::new("Tamb", 300.0), &["amb", "0"])
        .unwrap();
    c.add(thermal::HeatFlowSource::new("P1", 100.0), &["0", "cell"])
        .unwrap();
    c
}

const MR: f64 = 1.0;
const ML: f64 = 5e-3;
const MK: f64 = 0.1;
const MJ: f64 = 1e-4;
const MB: f64 = 1e-5;

fn dc_motor() -> Circuit {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 12.0).unwrap(), &["a", "0"]).unwrap();
    c.add(DcMachine::new("M1", MR, ML, MK, MJ, MB).unwrap(), &["a", "0", "shaft"])
        .unwrap();
    c
}

/// The closed-form step response of the unloaded DC motor from rest:
/// `s = [i, ω]`, `s' = A·s + b`, `s(t) = s∞ + e^{At}·(s(0) − s∞)`.
fn dc_motor_exact(t: f64) -> Vec<f64> {
    let a = Matrix2::new(-MR / ML, -MK / ML, MK / MJ, -MB / MJ);
    let b = Vector2::new(12.0 / ML, 0.0);
    let s_inf = -a.try_inverse().unwrap() * b;
    let s = s_inf + (a * t).exp() * (Vector2::zeros() - s_inf);
    vec![s[0], s[1]]
}

fn fixtures() -> Vec<Fixture> {
    vec![
        Fixture {
            name: "inertia-damper spin-down",
            build: spin_down,
            probes: vec!["j1.w"],
            exact: Box::new(|t| vec![100.0 * (-0.2 * t).exp()]),
            tstop: 10.0,
            h: 0.02,
            uic: true,
        },
        Fixture {
            name: "spring-mass oscillation",
            build: spring_mass,
            probes: vec!["m1.v", "k1.f"],
            // v = cos(5t); the spring force into the body's flange is the
            // integral of k·v: 50·sin(5t)/5.
            exact: Box::new(|t| vec![(5.0 * t).cos(), 10.0 * (5.0 * t).sin()]),
            tstop: 4.0,
            h: 2e-3,
            uic: true,
        },
        Fixture {
            name: "DC motor step response",
            build: dc_motor,
            probes: vec!["m1.i", "m1.w"],
            exact: Box::new(dc_motor_exact),
            tstop: 0.05,
            h: 2e-5,
            uic: true,
        },
        Fixture {
            name: "thermal RC step",
            build: thermal_rc,
            probes: vec!["c1.t"],
            exact: Box::new(|t| vec![300.0 + 50.0 * (1.0 - (-t / 500.0).exp())]),
            tstop: 2000.0,
            h: 5.0,
            uic: true,
        },
    ]
}

/// Observed order from h, h/2, h/4 as for the electrical fixtures: BE
/// 1.0 ± 0.1, trapezoidal and Gear-2 2.0 ± 0.1.
#[test]
fn mechanical_and_thermal_fixtures_converge_at_each_methods_order() {
    let mut failures = vec![];
    for f in fixtures() {
        for m in Method::ALL {
            let (p, errs) = observed_order(&f, m);
            println!(
                "{:<26} {:<6} order {p:.3}  errors {:.3e} {:.3e} {:.3e}",
                f.name, m, errs[0], errs[1], errs[2]
            );
            if (p - m.order() as f64).abs() > 0.1 {
                failures.push(format!("{} {m}: order {p:.3}", f.name));
            }
            // And the finest run of a second-order method is accurate in
            // absolute terms (BE's error on the undamped oscillator is its
            // numerical damping, ω²·h·t/2 ≈ 2e-2 here: the order test covers it).
            if m != Method::BackwardEuler && errs[2] > 1e-3 {
                failures.push(format!("{} {m}: error {:.2e} at h/4", f.name, errs[2]));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Spring and mass exchange energy without loss under the trapezoidal rule
/// (1e-9 relative over 100 periods, after the start-up BE step).
#[test]
fn spring_mass_keeps_its_energy_with_trapezoidal() {
    let mut sim = spring_mass().build(Options::default()).unwrap();
    let cols = vec![sim.column("m1.energy").unwrap(), sim.column("k1.p").unwrap()];
    let mut s = MemorySink::default();
    let period = 2.0 * std::f64::consts::PI / 5.0;
    sim.tran(&TranSpec::fixed(period / 50.0, 100.0 * period).uic(), &cols, &mut s)
        .unwrap();
    let (ek, ep) = (s.column("m1.energy").unwrap(), s.column("k1.p").unwrap());
    let e: Vec<f64> = ek.iter().zip(&ep).map(|(a, b)| a + b).collect();
    let drift = e[1..].iter().map(|x| (x / e[1] - 1.0).abs()).fold(0.0, f64::max);
    println!("kinetic + spring energy drift over 100 periods: {drift:e}");
    assert!((e[0] - 1.0).abs() < 1e-12, "½·m·v² = 1 J at the start: {}", e[0]);
    assert!(drift < 1e-9, "{drift:e}");
}

/// The steady temperature rise equals P/G: 100 W over 2 W/K = 50 K, to
/// 1e-9 relative after 40 time constants.
#[test]
fn thermal_steady_state_rise_is_power_over_conductance() {
    let mut sim = thermal_rc().build(Options::default()).unwrap();
    let cols = vec![sim.column("c1.t").unwrap(), sim.column("g1.q").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(50.0, 20_000.0).uic(), &cols, &mut s).unwrap();
    let t = *s.column("c1.t").unwrap().last().unwrap();
    let q = *s.column("g1.q").unwrap().last().unwrap();
    assert!((t - 350.0).abs() < 350.0 * 1e-9, "{t}");
    assert!((q - 100.0).abs() < 1e-6, "the conductor carries the whole 100 W: {q}");
}

/// Ideal gear, ratio 4, η = 0.9: driven at flange_a the load receives η of
/// the power; driven at flange_b, flange_a receives η of it (the
/// efficiency is lost in the direction the power flows).
#[test]
fn gear_loses_power_in_the_direction_it_flows() {
    use rcfsim::lib::rotational::{Damper, Gear, SpeedSource, TorqueSource};
    // Forward: 100 rad/s imposed at a, damper 0.5 at b.
    let mut c = Circuit::new();
    c.add(SpeedSource::new("W1", 100.0), &["a", "0"]).unwrap();
    c.add(Gear::new("G1", 4.0, 0.9).unwrap(), &["a", "b"]).unwrap();
    c.add(Damper::new("D1", 0.5).unwrap(), &["b", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    sim.op().unwrap();
    let p_in = sim.probe(&sim.column("g1.p").unwrap());
    let p_load = sim.probe(&sim.column("d1.p").unwrap());
    assert!((p_load - 312.5).abs() < 1e-9, "{p_load}");
    // 1e-9: the operating point's gmin (1e-12 per node) perturbs at 1e-12.
    assert!((p_load / p_in - 0.9).abs() < 1e-9, "forward: {p_load} / {p_in}");
    // Reverse: 10 N·m into b, damper 0.01 at a.
    let mut c = Circuit::new();
    c.add(TorqueSource::new("T1", 10.0), &["0", "b"]).unwrap();
    c.add(Gear::new("G1", 4.0, 0.9).unwrap(), &["a", "b"]).unwrap();
    c.add(Damper::new("D1", 0.01).unwrap(), &["a", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    sim.op().unwrap();
    let wb = sim.node_value("b").unwrap();
    assert!((wb - 56.25).abs() < 1e-6, "ω_b = 10·η/(ratio²·d) = 56.25: {wb}");
    let p_a = sim.probe(&sim.column("d1.p").unwrap());
    assert!((p_a / (10.0 * wb) - 0.9).abs() < 1e-9, "reverse: {p_a}");
}

/// A spin-up through a lossy gear, then a coast-down that reverses the
/// power flow (the load inertia drives the input): the direction changes
/// at a located event and the energy balance still closes to 1e-6.
#[test]
fn gear_power_reversal_closes_the_energy_balance() {
    use rcfsim::lib::rotational::{Damper, Gear, Inertia};
    use rcfsim::lib::signals::{Step, Transducer};
    let mut c = Circuit::new();
    c.add(Step::new("S1", 0.5, 5.0, 0.0).unwrap(), &["u"]).unwrap();
    c.add(
        Transducer::new("T1", Transducer::TORQUE_ACTUATOR, 1.0).unwrap(),
        &["u", "0", "a"],
    )
    .unwrap();
    c.add(Inertia::new("Ja", 0.01, None).unwrap(), &["a"]).unwrap();
    c.add(Damper::new("Da", 0.02).unwrap(), &["a", "0"]).unwrap();
    c.add(Gear::new("G1", 3.0, 0.85).unwrap(), &["a", "b"]).unwrap();
    c.add(Inertia::new("Jb", 0.5, None).unwrap(), &["b"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("g1.p").unwrap()];
    let mut s = rcfsim::core::record::MemorySink::default();
    let st = sim.tran(&TranSpec::fixed(1e-4, 1.5).uic(), &cols, &mut s).unwrap();
    let p = s.column("g1.p").unwrap();
    assert!(
        p.iter().any(|&x| x > 1.0) && p.iter().any(|&x| x < -0.1),
        "the power must reverse"
    );
    assert!(st.events >= 1, "{st:?}");
    let l = sim.ledger().clone();
    println!("{l:?} closure {:e}", l.closure_error());
    // The actuator is a through source: its supplied power is in the ledger.
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

/// Electro-thermal coupling: 10 V across a heating resistor (10 Ω at
/// 293.15 K, α = 0.004/K) whose heat leaves by convection (0.5 W/K) to
/// 293.15 K. Steady state: ΔT·(1 + α·ΔT) = V²/(hA·r) = 20 K, so
/// ΔT = (√(1 + 4α·20) − 1)/(2α). The operating point and the end of a long
/// transient both give it (1e-9 relative: Newton's tolerance is far finer
/// at these magnitudes once converged).
#[test]
fn heating_resistor_reaches_the_electro_thermal_steady_state() {
    use rcfsim::lib::electrical::basic::HeatingResistor;
    use rcfsim::lib::thermal::{Convection, HeatCapacitor, TemperatureSource};
    let alpha = 0.004;
    let dt = ((1.0 + 4.0 * alpha * 20.0f64).sqrt() - 1.0) / (2.0 * alpha);
    let build = || {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("V1", 10.0).unwrap(), &["a", "0"]).unwrap();
        c.add(
            HeatingResistor::new("R1", 10.0, alpha, 293.15).unwrap(),
            &["a", "0", "hot"],
        )
        .unwrap();
        c.add(HeatCapacitor::new("C1", 50.0, Some(293.15)).unwrap(), &["hot"])
            .unwrap();
        c.add(Convection::new("H1", 0.5).unwrap(), &["hot", "amb"]).unwrap();
        c.add(TemperatureSource::new("Ta", 293.15), &["amb", "0"]).unwrap();
        c
    };
    let mut sim = build().build(Options::default()).unwrap();
    sim.op().unwrap();
    let t_op = sim.node_value("hot").unwrap();
    assert!(
        (t_op - 293.15 - dt).abs() < 1e-9 * t_op,
        "operating point {t_op} vs {}",
        293.15 + dt
    );
    let mut sim = build().build(Options::default()).unwrap();
    let cols = vec![sim.column("v(hot)").unwrap(), sim.column("r1.p").unwrap()];
    let mut s = rcfsim::core::record::MemorySink::default();
    sim.tran(&TranSpec::fixed(1.0, 4000.0).uic(), &cols, &mut s).unwrap();
    let t_end = *s.column("v(hot)").unwrap().last().unwrap();
    let p_end = *s.column("r1.p").unwrap().last().unwrap();
    assert!((t_end - 293.15 - dt).abs() < 1e-6, "transient end {t_end}");
    assert!(
        (p_end - 0.5 * dt).abs() < 1e-6,
        "heat out = heat in: {p_end} vs {}",
        0.5 * dt
    );
}

/// A full brake (τmax = 10 N·m) stops a 2 kg·m² inertia from 50 rad/s at
/// 5 rad/s² (tanh(ω/ω_reg) = 1 while ω ≫ ω_reg), then holds it near rest;
/// the kinetic energy ends up dissipated (the ledger closes to 1e-6).
#[test]
fn friction_brake_stops_an_inertia() {
    use rcfsim::lib::rotational::{Brake, Inertia};
    use rcfsim::lib::signals::Constant;
    let mut c = Circuit::new();
    c.add(Inertia::new("J1", 2.0, Some(50.0)).unwrap(), &["w"]).unwrap();
    c.add(Constant::new("Cmd", 1.0).unwrap(), &["u"]).unwrap();
    c.add(Brake::new("B1", 10.0, 0.1).unwrap(), &["w", "u"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("v(w)").unwrap()];
    let mut s = rcfsim::core::record::MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-3, 15.0).uic(), &cols, &mut s).unwrap();
    let w = s.column("v(w)").unwrap();
    let at = |t: f64| w[(t / 1e-3).round() as usize];
    assert!((at(5.0) - 25.0).abs() < 1e-6, "ω(5 s) = {}", at(5.0));
    assert!(at(15.0).abs() < 1e-3, "held near rest: {}", at(15.0));
    let l = sim.ledger().clone();
    assert!((l.dissipated - 2500.0).abs() < 1.0, "{l:?}");
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

/// A time-table signal source follows the CBD14 drive cycle exactly at its
/// rows (every row is a breakpoint).
#[test]
fn timetable_follows_the_drive_cycle() {
    use rcfsim::core::table::CsvData;
    use rcfsim::lib::signals::TimeTable;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/data/cbd14_0p1s.csv");
    let t = CsvData::read(&path)
        .unwrap()
        .table1(Some("time_s"), Some("speed_mps"))
        .unwrap();
    let mut c = Circuit::new();
    c.add(TimeTable::new("Cyc", t.clone()), &["ref"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("v(ref)").unwrap()];
    let mut s = rcfsim::core::record::MemorySink::default();
    sim.tran(&TranSpec::fixed(0.05, 200.0), &cols, &mut s).unwrap();
    let y = s.column("v(ref)").unwrap();
    for (tt, v) in s.time.iter().zip(&y) {
        assert!((v - t.eval(*tt).0).abs() < 1e-9, "at {tt}: {v} vs {}", t.eval(*tt).0);
    }
    assert!(y.iter().cloned().fold(0.0, f64::max) > 8.0, "the cycle reaches ~9 m/s");
}

/// Efficiency-map machine on a 300 V bus with its shaft held at 100 rad/s:
/// motoring draws P_m/η, generating returns P_m·η, the torque limit falls
/// as P_max/ω above base speed, and with the ADVISOR MC_AC75 map the bus
/// power is P_m over the map's efficiency at that point.
#[test]
fn map_machine_power_balance_and_limits() {
    use rcfsim::core::table::CsvData;
    use rcfsim::lib::electrical::sources::VoltageSource;
    use rcfsim::lib::machines::MapMachine;
    use rcfsim::lib::rotational::SpeedSource;
    use rcfsim::lib::signals::Constant;
    let run = |m: MapMachine, cmd: f64| -> (f64, f64, f64) {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("V1", 300.0).unwrap(), &["bus", "0"]).unwrap();
        c.add(SpeedSource::new("W1", 100.0), &["shaft", "0"]).unwrap();
        c.add(Constant::new("Cmd", cmd).unwrap(), &["cmd"]).unwrap();
        c.add(m, &["bus", "0", "shaft", "cmd"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        sim.op().unwrap();
        let q = |n: &str| sim.probe(&sim.column(n).unwrap());
        (q("m1.torque"), q("m1.p_elec"), q("i(v1)"))
    };
    let m = || MapMachine::new("M1", 200.0, 50e3, 0.9).unwrap();
    let (tau, pe, iv) = run(m(), 50.0);
    assert!(
        (tau - 50.0).abs() < 1e-9 && (pe - 5000.0 / 0.9).abs() < 1e-6,
        "motoring: {tau} {pe}"
    );
    assert!((iv + pe / 300.0).abs() < 1e-6, "the source delivers P_e: {iv}");
    let (tau, pe, _) = run(m(), -50.0);
    assert!(
        (tau + 50.0).abs() < 1e-9 && (pe + 5000.0 * 0.9).abs() < 1e-6,
        "generating: {tau} {pe}"
    );
    let (tau, _, _) = run(MapMachine::new("M1", 200.0, 10e3, 0.9).unwrap(), 150.0);
    assert!(
        (tau - 100.0).abs() < 1e-9,
        "field weakening: limit p_max/ω = 100 N·m, got {tau}"
    );
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("netlists/data/motor_map_MC_AC75.csv");
    let map = CsvData::read(&path)
        .unwrap()
        .table2("speed_rad_s", "torque_nm", "efficiency")
        .unwrap();
    let eta = map.eval(100.0, 50.0).0;
    let (_, pe, _) = run(MapMachine::new("M1", 200.0, 50e3, 0.9).unwrap().with_map(map), 50.0);
    assert!(eta > 0.7 && eta < 1.0, "{eta}");
    assert!((pe - 5000.0 / eta).abs() < 1e-6, "map: {pe} vs {}", 5000.0 / eta);
}

/// Ideal DC/DC (k = 0.5, η = 0.98): forward the load gets η of the input
/// power; reverse (the source on the output side) the input-side load gets
/// η of what the source delivers.
#[test]
fn ideal_dcdc_balances_power_with_its_efficiency() {
    use rcfsim::lib::electrical::basic::Resistor;
    use rcfsim::lib::electrical::converters::IdealDcDc;
    use rcfsim::lib::electrical::sources::VoltageSource;
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 400.0).unwrap(), &["hv", "0"]).unwrap();
    c.add(IdealDcDc::new("K1", 0.5, 0.98).unwrap(), &["hv", "0", "lv", "0"])
        .unwrap();
    c.add(Resistor::new("R1", 10.0).unwrap(), &["lv", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    sim.op().unwrap();
    let q = |s: &Simulator, n: &str| s.probe(&s.column(n).unwrap());
    assert!((sim.node_value("lv").unwrap() - 200.0).abs() < 1e-9);
    assert!((q(&sim, "r1.p") - 4000.0).abs() < 1e-6);
    assert!(
        (q(&sim, "k1.p_in") - 4000.0 / 0.98).abs() < 1e-6,
        "{}",
        q(&sim, "k1.p_in")
    );
    assert!(
        (-q(&sim, "v1.p") - 4000.0 / 0.98).abs() < 1e-6,
        "the source delivers P_in"
    );
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 200.0).unwrap(), &["lv", "0"]).unwrap();
    c.add(IdealDcDc::new("K1", 0.5, 0.98).unwrap(), &["hv", "0", "lv", "0"])
        .unwrap();
    c.add(Resistor::new("R1", 20.0).unwrap(), &["hv", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    sim.op().unwrap();
    let p_load = q(&sim, "r1.p");
    assert!((p_load - 8000.0).abs() < 1e-6, "{p_load}");
    assert!(
        (-q(&sim, "v1.p") - 8000.0 / 0.98).abs() < 1e-6,
        "reverse: the source delivers P/η"
    );
}

//! The map-based engine against its own data files (read independently
//! here), closed-form lag responses and the energy balance.

mod common;

use common::*;
use rcfsim::core::param::ParamValues;
use rcfsim::core::prelude::*;
use rcfsim::lib::engine::Engine;
use rcfsim::lib::rotational::{Damper, Inertia, SpeedSource};
use rcfsim::lib::signals::{Constant, Ramp, Step};
use rcfsim::ColumnByName;

fn data(f: &str) -> String {
    format!("{}/netlists/data/{f}", env!("CARGO_MANIFEST_DIR"))
}

/// The CI171 engine built through its parameter table, as a deck would.
fn ci171(extra: &[(&str, f64)]) -> Engine {
    use rcfsim::core::param::ParamValues;
    let mut nums: Vec<(&str, f64)> = vec![("t", 1.5)];
    nums.extend_from_slice(extra);
    let texts = vec![
        ("fuel_map", data("engine_map_FC_CI171.csv")),
        ("wot", data("engine_max_torque_FC_CI171.csv")),
    ];
    let p = ParamValues::resolve_with_text(Engine::DESCRIPTOR.params, "E1", &nums, &texts).unwrap();
    Engine::from_params("E1", &p).unwrap()
}

/// Rows of a CSV file as numbers, by column name.
fn csv(f: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(data(f)).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (head, rows)
}

fn col(head: &[String], name: &str) -> usize {
    head.iter().position(|h| h == name).unwrap()
}

const W1600: f64 = 167.55161; // 1600 rpm, a grid speed of the CI171 tables

fn lag_circuit() -> Circuit {
    let mut c = Circuit::new();
    c.add(SpeedSource::new("W", W1600), &["shaft", "0"]).unwrap();
    c.add(Step::new("Cmd", 0.5, 100.0, 500.0).unwrap(), &["cmd"]).unwrap();
    c.add(ci171(&[]), &["shaft", "cmd"]).unwrap();
    c
}

/// A torque command stepping from 100 to 500 N·m (inside the WOT curve) at
/// 0.5 s: the torque follows `500 − 400·e^{−(t − 0.5)/1.5}`, the 1.5 s lag
/// of section 6.2, with every method at its order.
#[test]
fn torque_follows_the_command_through_the_lag() {
    let f = Fixture {
        name: "engine lag",
        build: lag_circuit,
        probes: vec!["e1.torque"],
        exact: Box::new(|t| {
            vec![if t <= 0.5 {
                100.0
            } else {
                500.0 - 400.0 * (-(t - 0.5) / 1.5).exp()
            }]
        }),
        tstop: 5.0,
        h: 0.02,
        uic: false,
    };
    assert_order_for_every_method(&f);
}

/// Held at a grid speed with a command far above the curve, the steady
/// torque is the WOT value of the data file times `trq_scale` (1.0875,
/// the scaling to table 8-1's 895.4 N·m); with a 120 kW power limit it is
/// 120 kW/ω. With a command far below, the closed-throttle (motoring)
/// torque. Exact to 1e-9 (an operating point).
#[test]
fn wot_closed_throttle_and_power_limits() {
    let (head, rows) = csv("engine_max_torque_FC_CI171.csv");
    let row = rows.iter().find(|r| (r[0] - W1600).abs() < 1e-4).unwrap();
    let (wot, ct) = (
        row[col(&head, "torque_max_nm")],
        row[col(&head, "closed_throttle_torque_nm")],
    );
    let s = 895.4 / 823.35527;
    for (cmd, p_max, expect) in [
        (5000.0, f64::INFINITY, wot * s),
        (5000.0, 120e3, 120e3 / W1600),
        (-5000.0, f64::INFINITY, ct * s),
    ] {
        let mut c = Circuit::new();
        c.add(SpeedSource::new("W", W1600), &["shaft", "0"]).unwrap();
        c.add(Constant::new("Cmd", cmd).unwrap(), &["cmd"]).unwrap();
        let mut extra = vec![("trq_scale", s)];
        if p_max.is_finite() {
            extra.push(("p_max", p_max));
        }
        c.add(ci171(&extra), &["shaft", "cmd"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        let cols = vec![sim.column("e1.torque").unwrap()];
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-6, 1e-6), &cols, &mut s).unwrap();
        // The t = 0 row is the operating point.
        let tau = s.data[0];
        assert!(
            (tau - expect).abs() < 1e-9 * expect.abs(),
            "cmd {cmd}, p_max {p_max}: {tau} vs {expect}"
        );
    }
}

/// At a grid point of the fuel map (1600 rpm, 672.18 N·m) held for 100 s
/// from its operating point, the cumulative fuel is the file's rate × 100 s
/// / 850 g/L, and the efficiency is the file's `eff_lhv`; between grid
/// points (1610 rpm, 700 N·m) the rate is the bilinear blend of the four
/// neighbours, computed here from the file. The BSFC form of the same map
/// gives the same rate at the grid point. To 1e-9 relative (the rate is
/// constant: the trapezoidal sum is exact), 1e-6 for BSFC (the file's 8
/// significant digits).
#[test]
fn fuel_rate_and_cumulative_fuel_from_the_map() {
    let (head, rows) = csv("engine_map_FC_CI171.csv");
    let (iw, it, ifu, ie) = (
        col(&head, "speed_rad_s"),
        col(&head, "torque_nm"),
        col(&head, "fuel_g_per_s"),
        col(&head, "eff_lhv"),
    );
    let at = |w: f64, t: f64| {
        rows.iter()
            .find(|r| (r[iw] - w).abs() < 1e-4 && (r[it] - t).abs() < 1e-3)
            .unwrap()
    };
    let grid_t = 8.0 * 84.02246;
    let g = at(W1600, grid_t);
    // Bilinear blend at (1610 rpm, 700 N·m) from the file's neighbours.
    let (w0, w1) = (W1600, 169.646);
    let (t0, t1) = (grid_t, 9.0 * 84.02246);
    let (w, t) = (1610.0 * std::f64::consts::PI / 30.0, 700.0);
    let (fx, fy) = ((w - w0) / (w1 - w0), (t - t0) / (t1 - t0));
    let blend = at(w0, t0)[ifu] * (1.0 - fx) * (1.0 - fy)
        + at(w1, t0)[ifu] * fx * (1.0 - fy)
        + at(w0, t1)[ifu] * (1.0 - fx) * fy
        + at(w1, t1)[ifu] * fx * fy;
    for (w, t, rate, eff) in [(W1600, grid_t, g[ifu], Some(g[ie])), (w, t, blend, None)] {
        let mut c = Circuit::new();
        c.add(SpeedSource::new("W", w), &["shaft", "0"]).unwrap();
        c.add(Constant::new("Cmd", t).unwrap(), &["cmd"]).unwrap();
        c.add(ci171(&[]), &["shaft", "cmd"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        let cols: Vec<_> = ["e1.fuel", "e1.fuel_rate", "e1.efficiency"]
            .iter()
            .map(|n| sim.column(n).unwrap())
            .collect();
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(0.5, 100.0), &cols, &mut s).unwrap();
        let last = |n: &str| *s.column(n).unwrap().last().unwrap();
        let litres = rate * 100.0 / 850.0;
        println!("{w} rad/s {t} N·m: {} L (expected {litres})", last("e1.fuel"));
        assert!((last("e1.fuel_rate") - rate).abs() < 1e-9 * rate);
        assert!((last("e1.fuel") - litres).abs() < 1e-9 * litres);
        if let Some(e) = eff {
            // The file's efficiency uses the same LHV, 43 kJ/g.
            assert!(
                (last("e1.efficiency") - e).abs() < 1e-6,
                "{} vs {e}",
                last("e1.efficiency")
            );
        }
    }
    // The BSFC column describes the same map.
    let e = {
        let texts = vec![
            ("fuel_map", data("engine_map_FC_CI171.csv")),
            ("wot", data("engine_max_torque_FC_CI171.csv")),
            ("z_unit", "g/kWh".to_string()),
        ];
        let p = ParamValues::resolve_with_text(Engine::DESCRIPTOR.params, "E2", &[], &texts).unwrap();
        Engine::from_params("E2", &p).unwrap()
    };
    let r = e.fuel_rate(W1600, grid_t);
    assert!((r - g[ifu]).abs() < 1e-6 * g[ifu], "BSFC form {r} vs {}", g[ifu]);
}

/// An engine with its rotor inertia spins up a load inertia against a
/// damper from its operating point (50 N·m against the damper) under a
/// ramped command: fuel energy in = losses +
/// damper work + kinetic energy, to 1e-6 relative (the ledger's trapezoidal
/// sums against the trapezoidal integration).
#[test]
fn engine_energy_balance_closes() {
    let mut c = Circuit::new();
    c.add(Ramp::new("Cmd", 0.0, 5.0, 50.0, 400.0).unwrap(), &["cmd"])
        .unwrap();
    c.add(ci171(&[("j", 2.251), ("t", 0.5)]), &["shaft", "cmd"]).unwrap();
    c.add(Inertia::new("Jl", 3.0, None).unwrap(), &["shaft"]).unwrap();
    c.add(Damper::new("D", 2.0).unwrap(), &["shaft", "0"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            method: Method::Trapezoidal,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("e1.speed").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(2e-3, 10.0), &cols, &mut s).unwrap();
    let l = sim.ledger().clone();
    println!("{l:?}, closure {:e}", l.closure_error());
    assert!(l.supplied > 1e5, "{l:?}");
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

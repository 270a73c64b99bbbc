//! Every table-driven model says so, once, when an accepted point looks a
//! table up beyond its axis (issue 11, item 7): the warning names the
//! table (its file), the input, the extreme value seen, the axis and the
//! first time, and what the model does there. The axes are read from the
//! data files here, independently of the models; a run within the tables
//! warns about nothing.

use rcfsim::core::record::MemorySink;
use rcfsim::core::sim::Warning;
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};
use std::path::PathBuf;

fn data(f: &str) -> String {
    format!("{}/netlists/data/{f}", env!("CARGO_MANIFEST_DIR"))
}

/// The distinct values of column `col` of data file `f`, sorted: the axis
/// a table of the file has along that column.
fn axis(f: &str, col: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(data(f)).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head.iter().position(|h| *h == col).unwrap();
    let mut v: Vec<f64> = lines.map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

fn ends(v: &[f64]) -> (f64, f64) {
    (v[0], v[v.len() - 1])
}

/// Write `deck` (its data files named `DATA/…`) to a temporary file, run
/// its `.tran` through the command line's preparation, and return the
/// components' warnings and the rows.
fn run(name: &str, deck: &str) -> (Vec<Warning>, MemorySink) {
    let dir = std::env::temp_dir().join(format!("rcfsim-table-warnings-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join(format!("{name}.cir"));
    std::fs::write(&path, deck.replace("DATA/", &data(""))).unwrap();
    let ov = Overrides {
        quiet: true,
        ..Overrides::default()
    };
    let mut p = prepare(&path, &ov, &Registry::builtin()).unwrap_or_else(|f| panic!("{name}: {}", f.message()));
    let (spec, _) = p.deck.analyses.tran.clone().unwrap();
    let mut s = MemorySink::default();
    p.sim
        .tran(&spec, &p.columns, &mut s)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (p.sim.warnings(), s)
}

/// A warning's numbers: the values seen beyond the axis, the axis's ends,
/// the first time; and what the table did there.
#[derive(Debug)]
struct Said {
    seen: Vec<f64>,
    lo: f64,
    hi: f64,
    first: f64,
    beyond: String,
}

fn between<'a>(s: &'a str, a: &str, b: &str) -> &'a str {
    let i = s.find(a).unwrap_or_else(|| panic!("no '{a}' in: {s}")) + a.len();
    let j = s[i..].find(b).unwrap_or_else(|| panic!("no '{b}' after '{a}' in: {s}"));
    &s[i..i + j]
}

fn numbers(s: &str) -> Vec<f64> {
    s.split([' ', '–']).filter_map(|w| w.parse().ok()).collect()
}

/// The one warning of `component` about `table` and `input`: exactly one,
/// parsed.
fn said(ws: &[Warning], component: &str, table: &str, input: &str) -> Said {
    let m: Vec<&Warning> = ws
        .iter()
        .filter(|w| w.component == component && w.message.starts_with(table))
        .filter(|w| w.message.contains(&format!(" lookup at {input} ")))
        .collect();
    assert_eq!(
        m.len(),
        1,
        "one warning of '{component}' on {table} at {input}: {ws:#?}"
    );
    let s = &m[0].message;
    let range = numbers(between(s, "the table's ", " (first"));
    Said {
        seen: numbers(between(s, &format!(" lookup at {input} "), " outside")),
        lo: range[0],
        hi: range[1],
        first: between(s, "first at t = ", " s;").parse().unwrap(),
        beyond: between(s, " s; ", ")").to_string(),
    }
}

/// Six significant digits: a warning's numbers against the exact ones.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 5e-6 * b.abs().max(1e-300)
}

#[track_caller]
fn assert_range(s: &Said, lo: f64, hi: f64) {
    assert!(
        close(s.lo, lo) && close(s.hi, hi),
        "{s:?}: the table's axis is {lo}–{hi}"
    );
}

/// A ramp of the input from 0 to 1200 rad/s over 1 s through `lookup1d`
/// over the MC_AC75 motor's torque curve (speeds to 1047.2 rad/s): one
/// warning, the worst value 1200, the first time the first accepted point
/// past the last speed (steps of 10 ms); with `extrapolate=1` it says so.
/// A ramp to 1000 rad/s stays inside and warns about nothing.
#[test]
fn lookup1d_beyond_its_axis() {
    let (lo, hi) = ends(&axis("motor_max_torque_MC_AC75.csv", "speed_rad_s"));
    let deck = |top: f64, extra: &str| {
        format!(
            "lookup1d\nAu u ramp duration=1 height={top}\n\
             At u y lookup1d file=\"DATA/motor_max_torque_MC_AC75.csv\" x=speed_rad_s y=torque_max_motoring_nm \
             {extra}\n.tran 10m 1.5\n.print tran v(y)\n.end\n"
        )
    };
    let (ws, _) = run("lookup1d_out", &deck(1200.0, ""));
    assert_eq!(ws.len(), 1, "{ws:#?}");
    let s = said(&ws, "At", "table (motor_max_torque_MC_AC75.csv)", "speed_rad_s");
    assert_range(&s, lo, hi);
    assert_eq!(s.seen.len(), 1);
    assert!(close(s.seen[0], 1200.0), "{s:?}");
    let t_cross = hi / 1200.0;
    assert!(
        s.first > t_cross && s.first <= t_cross + 0.01 + 1e-9,
        "{s:?}: crosses at {t_cross}"
    );
    assert_eq!(s.beyond, "clamped to the edge");
    let (ws, _) = run("lookup1d_extrapolated", &deck(1200.0, "extrapolate=1"));
    let s = said(&ws, "At", "table (motor_max_torque_MC_AC75.csv)", "speed_rad_s");
    assert_eq!(s.beyond, "extrapolated linearly");
    let (ws, _) = run("lookup1d_in", &deck(1000.0, ""));
    assert!(ws.is_empty(), "{ws:#?}");
}

/// `lookup2d` over the Li cell's OCV map (SOC 0–1, 0–41 °C): the SOC held
/// at 0.5 and the temperature ramped to 50 °C warns once, about the
/// temperature only; to 40 °C, not at all.
#[test]
fn lookup2d_beyond_one_axis() {
    let (tlo, thi) = ends(&axis("li_cell_voc.csv", "temp_c"));
    let deck = |top: f64| {
        format!(
            "lookup2d\nAs s constant value=0.5\nAt t ramp duration=1 height={top}\n\
             Av s t v lookup2d file=\"DATA/li_cell_voc.csv\" x=soc y=temp_c z=voc_v\n.tran 10m 1\n.print tran v(v)\n\
             .end\n"
        )
    };
    let (ws, _) = run("lookup2d_out", &deck(50.0));
    assert_eq!(ws.len(), 1, "{ws:#?}");
    let s = said(&ws, "Av", "table (li_cell_voc.csv)", "temp_c");
    assert_range(&s, tlo, thi);
    assert!(close(s.seen[0], 50.0), "{s:?}");
    assert!(s.first > thi / 50.0 && s.first <= thi / 50.0 + 0.01 + 1e-9, "{s:?}");
    let (ws, _) = run("lookup2d_in", &deck(40.0));
    assert!(ws.is_empty(), "{ws:#?}");
}

/// The CBD14 drive cycle (to 569.9 s) as a time table: a run to 575 s
/// passes its end, once (the worst time 575, first at the first step
/// after it); a run to its end does not.
#[test]
fn timetable_past_its_end() {
    let (lo, hi) = ends(&axis("cbd14_0p1s.csv", "time_s"));
    let deck = |stop: f64| {
        format!(
            "timetable\nAc v timetable file=\"DATA/cbd14_0p1s.csv\" x=time_s y=speed_mps\n.tran 0.1 {stop}\n\
             .print tran v(v)\n.end\n"
        )
    };
    let (ws, _) = run("timetable_out", &deck(575.0));
    assert_eq!(ws.len(), 1, "{ws:#?}");
    let s = said(&ws, "Ac", "time table (cbd14_0p1s.csv)", "time");
    assert_range(&s, lo, hi);
    assert!(close(s.seen[0], 575.0), "{s:?}");
    assert!(s.first > hi && s.first <= hi + 0.1 + 1e-9, "{s:?}");
    let (ws, _) = run("timetable_in", &deck(hi));
    assert!(ws.is_empty(), "{ws:#?}");
}

/// The MC_AC75 map on a 300 V bus, its speed axis scaled by 0.5 (to
/// 523.6 rad/s) and its torque axis by 1: the shaft driven to 600 rad/s
/// under a 300 N·m command (the map's torques end at 271.1 N·m) warns
/// about both inputs, once each, with the scaled axes; at 400 rad/s and
/// 100 N·m about nothing.
#[test]
fn map_machine_beyond_its_efficiency_map() {
    let (wlo, whi) = ends(&axis("motor_map_MC_AC75.csv", "speed_rad_s"));
    let (tlo, thi) = ends(&axis("motor_map_MC_AC75.csv", "torque_nm"));
    let deck = |top: f64, cmd: f64| {
        format!(
            "map machine\nVb bus 0 300\nAw u ramp duration=1 height={top}\nAs u shaft 0 speed_actuator\n\
             Ac cmd constant value={cmd}\nAm bus 0 shaft cmd map_machine tau_max=400 p_max=1e6 \
             map=\"DATA/motor_map_MC_AC75.csv\" spd_scale=0.5\n.tran 10m 1\n.print tran am.p_elec\n.end\n"
        )
    };
    let (ws, _) = run("map_out", &deck(600.0, 300.0));
    assert_eq!(ws.len(), 2, "{ws:#?}");
    let s = said(&ws, "Am", "efficiency map (motor_map_MC_AC75.csv)", "speed");
    assert_range(&s, 0.5 * wlo, 0.5 * whi);
    assert!(close(s.seen[0], 600.0), "{s:?}");
    let t_cross = 0.5 * whi / 600.0;
    assert!(s.first > t_cross && s.first <= t_cross + 0.01 + 1e-9, "{s:?}");
    let s = said(&ws, "Am", "efficiency map (motor_map_MC_AC75.csv)", "torque");
    assert_range(&s, tlo, thi);
    assert!(close(s.seen[0], 300.0) && s.first == 0.0, "{s:?}");
    assert_eq!(s.beyond, "clamped to the edge");
    let (ws, _) = run("map_in", &deck(400.0, 100.0));
    assert!(ws.is_empty(), "{ws:#?}");
}

/// The CI171 engine held by a speed ramp from 100 to 300 rad/s under a
/// 200 N·m command: its fuel map, WOT and closed-throttle curves end at
/// 240.9 rad/s, and each warns once (the fuel map extrapolates, the curves
/// clamp). At 150 rad/s with no torque the fuel map's torque axis (from
/// 84 N·m: the map has no zero-torque column) warns, extrapolated. From
/// 100 to 200 rad/s at 200 N·m, nothing.
#[test]
fn engine_beyond_its_maps() {
    let map = "engine_map_FC_CI171.csv";
    let (wlo, whi) = ends(&axis(map, "speed_rad_s"));
    let (tlo, thi) = ends(&axis(map, "torque_nm"));
    let (clo, chi) = ends(&axis("engine_max_torque_FC_CI171.csv", "speed_rad_s"));
    let deck = |w0: f64, top: f64, cmd: f64| {
        format!(
            "engine\nAw u ramp offset={w0} duration=1 height={}\nAs u shaft 0 speed_actuator\n\
             Ac cmd constant value={cmd}\nAe shaft cmd engine fuel_map=\"DATA/{map}\" \
             wot=\"DATA/engine_max_torque_FC_CI171.csv\" w_max=400\n.tran 10m 1\n.print tran ae.fuel_rate\n.end\n",
            top - w0
        )
    };
    let (ws, _) = run("engine_out", &deck(100.0, 300.0, 200.0));
    assert_eq!(ws.len(), 3, "{ws:#?}");
    let t_cross = (whi - 100.0) / 200.0;
    for (table, lo, hi, beyond) in [
        (format!("fuel map ({map})"), wlo, whi, "extrapolated linearly"),
        (
            "WOT curve (engine_max_torque_FC_CI171.csv)".into(),
            clo,
            chi,
            "clamped to the edge",
        ),
        (
            "closed-throttle curve (engine_max_torque_FC_CI171.csv)".into(),
            clo,
            chi,
            "clamped to the edge",
        ),
    ] {
        let s = said(&ws, "Ae", &table, "speed");
        assert_range(&s, lo, hi);
        assert!(close(s.seen[0], 300.0), "{s:?}");
        assert!(s.first > t_cross && s.first <= t_cross + 0.01 + 1e-9, "{s:?}");
        assert_eq!(s.beyond, beyond);
    }
    let (ws, _) = run("engine_idle", &deck(150.0, 150.0, 0.0));
    assert_eq!(ws.len(), 1, "{ws:#?}");
    let s = said(&ws, "Ae", &format!("fuel map ({map})"), "torque");
    assert_range(&s, tlo, thi);
    assert!(s.seen[0].abs() < 1e-9 && s.first == 0.0, "{s:?}");
    assert_eq!(s.beyond, "extrapolated linearly");
    let (ws, _) = run("engine_in", &deck(100.0, 200.0, 200.0));
    assert!(ws.is_empty(), "{ws:#?}");
}

/// The Li cell's tables end at 41 °C. A cell at 45 °C (its ambient too)
/// discharged warns once each about the OCV map, the discharge resistance
/// and the capacity over temperature, from t = 0; charged, about the OCV,
/// the charge resistance, the capacity and the coulombic efficiency. At
/// 25 °C, about nothing.
#[test]
fn battery_beyond_its_temperature_tables() {
    let (tlo, thi) = ends(&axis("li_cell_voc.csv", "temp_c"));
    let (rlo, rhi) = ends(&axis("li_cell_r.csv", "temp_c"));
    let (clo, chi) = ends(&axis("li_cell_capacity.csv", "temp_c"));
    let deck = |tc: f64, amps: f64| {
        let tk = tc + 273.15;
        format!(
            "battery\nAb p 0 amb battery ocv_file=\"DATA/li_cell_voc.csv\" r_file=\"DATA/li_cell_r.csv\" \
             cap_file=\"DATA/li_cell_capacity.csv\" mcp=100 ha=1 soc0=0.5 t0={tk}\n\
             Aa amb 0 temperature_source value={tk}\nI1 p 0 {amps}\n.tran 1 60\n.print tran ab.soc\n.end\n"
        )
    };
    let check = |ws: &[Warning], tables: &[(&str, f64, f64)]| {
        assert_eq!(ws.len(), tables.len(), "{ws:#?}");
        for &(table, lo, hi) in tables {
            let s = said(ws, "Ab", table, "temperature");
            assert_range(&s, lo, hi);
            assert!((s.seen[0] - 45.0).abs() < 0.01 && s.first == 0.0, "{s:?}");
            assert_eq!(s.beyond, "clamped to the edge");
        }
    };
    let (ws, _) = run("battery_hot_discharge", &deck(45.0, 1.0));
    check(
        &ws,
        &[
            ("open-circuit voltage map (li_cell_voc.csv)", tlo, thi),
            ("discharge resistance map (li_cell_r.csv)", rlo, rhi),
            ("capacity curve (li_cell_capacity.csv)", clo, chi),
        ],
    );
    let (ws, _) = run("battery_hot_charge", &deck(45.0, -1.0));
    check(
        &ws,
        &[
            ("open-circuit voltage map (li_cell_voc.csv)", tlo, thi),
            ("charge resistance map (li_cell_r.csv)", rlo, rhi),
            ("capacity curve (li_cell_capacity.csv)", clo, chi),
            ("coulombic efficiency curve (li_cell_capacity.csv)", clo, chi),
        ],
    );
    let (ws, _) = run("battery_in", &deck(25.0, 1.0));
    assert!(ws.is_empty(), "{ws:#?}");
}

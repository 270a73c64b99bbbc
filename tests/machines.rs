//! The PMSM with its averaged inverter and the averaged DC/DC converters,
//! against analytic steady states, conservation of energy and switched
//! references.

mod common;

use common::run_deck;
use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::Resistor;
use rcfsim::lib::electrical::sources::VoltageSource;
use rcfsim::lib::machines::Pmsm;
use rcfsim::lib::rotational::{Damper, Inertia, SpeedSource};
use rcfsim::lib::signals::{Constant, Step};
use rcfsim::ColumnByName;

/// A salient machine (Ld < Lq): Rs, Ld, Lq, ψ, pole pairs, J.
const M: (f64, f64, f64, f64, f64, f64) = (0.05, 0.3e-3, 0.6e-3, 0.08, 4.0, 0.05);

fn pmsm() -> Pmsm {
    let (rs, ld, lq, psi, pp, j) = M;
    Pmsm::new("M1", rs, ld, lq, psi, pp, j, 0.0).unwrap()
}

/// Held at ω by a speed source (from its operating point with no voltage
/// applied) and, from 1 ms on, fed the dq voltages that the steady
/// state of the voltage equations needs for (id, iq) = (−20, 50) A, the
/// machine settles to those currents (its electrical time constants are
/// 6 and 12 ms; at 0.3 s they are gone to 1e-9), and the torque the speed
/// source takes is the reluctance-plus-magnet torque
/// `1.5·p·(ψ·iq + (Ld − Lq)·id·iq)`; the DC bus delivers
/// `τ·ω + 1.5·Rs·(id² + iq²)` (the inverter is lossless). Every method;
/// 1e-7 relative (the decayed transient and Newton's tolerance).
#[test]
fn pmsm_steady_state_torque_and_dc_power() {
    let (rs, ld, lq, psi, pp, _) = M;
    let (id, iq, w, vdc) = (-20.0, 50.0, 100.0, 400.0);
    let we = pp * w;
    let vd = rs * id - we * lq * iq;
    let vq = rs * iq + we * (ld * id + psi);
    let torque = 1.5 * pp * (psi * iq + (ld - lq) * id * iq);
    for m in Method::ALL {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("Vdc", vdc).unwrap(), &["bus", "0"]).unwrap();
        c.add(Step::new("Cd", 1e-3, 0.0, vd).unwrap(), &["vd"]).unwrap();
        c.add(Step::new("Cq", 1e-3, 0.0, vq).unwrap(), &["vq"]).unwrap();
        c.add(pmsm(), &["bus", "0", "shaft", "vd", "vq", "id", "iq"]).unwrap();
        c.add(SpeedSource::new("W", w), &["shaft", "0"]).unwrap();
        let mut sim = c
            .build(Options {
                method: m,
                ..Options::default()
            })
            .unwrap();
        let names = ["v(id)", "v(iq)", "w.tau", "m1.torque", "m1.p_dc", "i(vdc)"];
        let cols: Vec<_> = names.iter().map(|n| sim.column(n).unwrap()).collect();
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-4, 0.3), &cols, &mut s).unwrap();
        let last = |n: &str| *s.column(n).unwrap().last().unwrap();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        println!(
            "{m}: id {:.9} iq {:.9} source torque {:.9} (analytic {torque:.9})",
            last("v(id)"),
            last("v(iq)"),
            last("w.tau")
        );
        assert!(rel(last("v(id)"), id) < 1e-7, "{m}: id {}", last("v(id)"));
        assert!(rel(last("v(iq)"), iq) < 1e-7, "{m}: iq {}", last("v(iq)"));
        // The speed source holds the shaft: the machine's torque flows into it.
        assert!(rel(last("w.tau").abs(), torque) < 1e-7, "{m}: {}", last("w.tau"));
        assert!(rel(last("m1.torque"), torque) < 1e-7);
        let p_dc = torque * w + 1.5 * rs * (id * id + iq * iq);
        assert!(rel(last("m1.p_dc"), p_dc) < 1e-7, "{m}: p_dc {}", last("m1.p_dc"));
        // SPICE sign: the source current flows into its + terminal.
        assert!(rel(-last("i(vdc)") * vdc, p_dc) < 1e-7, "{m}: bus {}", last("i(vdc)"));
    }
}

/// A command beyond the inverter's linear range is scaled onto
/// `|v| = v_dc/√3` along its own direction; with the limit off it passes.
#[test]
fn pmsm_inverter_limits_the_voltage_vector() {
    for limit in [true, false] {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("Vdc", 100.0).unwrap(), &["bus", "0"]).unwrap();
        c.add(Constant::new("Cd", -30.0).unwrap(), &["vd"]).unwrap();
        c.add(Constant::new("Cq", 90.0).unwrap(), &["vq"]).unwrap();
        c.add(
            pmsm().with_voltage_limit(limit),
            &["bus", "0", "shaft", "vd", "vq", "id", "iq"],
        )
        .unwrap();
        c.add(SpeedSource::new("W", 50.0), &["shaft", "0"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        sim.op().unwrap();
        let mut s = MemorySink::default();
        let cols = vec![sim.column("m1.vd").unwrap(), sim.column("m1.vq").unwrap()];
        sim.tran(&TranSpec::fixed(1e-4, 1e-3), &cols, &mut s).unwrap();
        let (vd, vq) = (s.column("m1.vd").unwrap()[0], s.column("m1.vq").unwrap()[0]);
        let (md, mq) = if limit {
            let k = 100.0 / 3f64.sqrt() / 30f64.hypot(90.0);
            (-30.0 * k, 90.0 * k)
        } else {
            (-30.0, 90.0)
        };
        assert!(
            (vd - md).abs() < 1e-12 && (vq - mq).abs() < 1e-12,
            "limit {limit}: {vd} {vq}"
        );
    }
}

/// A PMSM started from rest on a 300 V bus behind 0.1 Ω, with a constant
/// q-axis voltage, spins up an inertia against a damper: the bus, copper,
/// friction, magnetic and kinetic energies close the whole-circuit balance
/// to 1e-6 relative (the ledger's trapezoidal power sums against the
/// trapezoidal integration of the states, 1e-5 s steps).
#[test]
fn pmsm_drive_closes_its_energy_balance() {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 300.0).unwrap(), &["bat", "0"]).unwrap();
    c.add(Resistor::new("Rb", 0.1).unwrap(), &["bat", "bus"]).unwrap();
    c.add(Constant::new("Cd", 0.0).unwrap(), &["vd"]).unwrap();
    c.add(Constant::new("Cq", 60.0).unwrap(), &["vq"]).unwrap();
    c.add(pmsm(), &["bus", "0", "shaft", "vd", "vq", "id", "iq"]).unwrap();
    c.add(Inertia::new("Jl", 0.2, None).unwrap(), &["shaft"]).unwrap();
    c.add(Damper::new("Dl", 0.05).unwrap(), &["shaft", "0"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            method: Method::Trapezoidal,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("m1.w").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(1e-5, 0.5).uic(), &cols, &mut s).unwrap();
    let l = sim.ledger().clone();
    println!(
        "{l:?}, closure {:e}, speed {}",
        l.closure_error(),
        s.column("m1.w").unwrap().last().unwrap()
    );
    assert!(l.supplied > 100.0 && l.stored > 10.0, "{l:?}");
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

/// Mean of `v(out)` over the last millisecond.
fn mean_last_ms(s: &MemorySink) -> f64 {
    let v = s.column("v(out)").unwrap();
    let t_end = *s.time.last().unwrap();
    let (sum, n) = s
        .time
        .iter()
        .zip(&v)
        .filter(|(t, _)| **t >= t_end - 1e-3 - 1e-12)
        .fold((0.0, 0usize), |(a, n), (_, v)| (a + v, n + 1));
    sum / n as f64
}

/// The averaged buck and boost (netlists/power/*_averaged.cir) against the
/// same converters built from a PWM-driven switch and a diode
/// (netlists/power/*_switched.cir, 100 kHz, 50 ns steps): the mean output
/// over the last millisecond, after the LC transient has decayed, agrees
/// within 1 % (the issue's bound; the difference left is the ripple's
/// second-order effect on the conduction losses, 1e-4 to 1e-3 here).
#[test]
fn averaged_converters_match_their_switched_circuits() {
    for (sw, avg) in [
        ("netlists/power/buck_switched.cir", "netlists/power/buck_averaged.cir"),
        ("netlists/power/boost_switched.cir", "netlists/power/boost_averaged.cir"),
    ] {
        let (ms, ma) = (mean_last_ms(&run_deck(sw)), mean_last_ms(&run_deck(avg)));
        let rel = (ms - ma).abs() / ms;
        println!("{sw}: switched mean {ms:.6} V, averaged {ma:.6} V, {rel:.2e}");
        assert!(rel < 0.01, "{sw}: {ms} vs {ma}");
    }
}

/// Operating points of the averaged models against their closed forms
/// with the inductor's resistance: buck `v = d·V·R/(R + rl)`, boost
/// `v = (1 − d)·V/((1 − d)² + rl/R)`, half bridge `v_lo = d·v_hi` less the
/// drop; the power through the switches is conserved (p_in = p_out + rl·i²).
/// To 1e-12 relative (one Newton solve of a smooth system).
#[test]
fn averaged_converters_steady_state() {
    use rcfsim::lib::electrical::converters::AveragedConverter;
    let (vin, d, r, rl) = (24.0, 0.4, 6.0, 0.05);
    for kind in ["buck", "boost"] {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("V1", vin).unwrap(), &["in", "0"]).unwrap();
        c.add(Constant::new("D", d).unwrap(), &["d"]).unwrap();
        let conv = if kind == "buck" {
            AveragedConverter::buck("X", 1e-4, rl).unwrap()
        } else {
            AveragedConverter::boost("X", 1e-4, rl).unwrap()
        };
        c.add(conv, &["in", "0", "out", "0", "d"]).unwrap();
        c.add(Resistor::new("R", r).unwrap(), &["out", "0"]).unwrap();
        let mut sim = c.build(Options::default()).unwrap();
        sim.op().unwrap();
        let v = sim.node_value("out").unwrap();
        let exact = if kind == "buck" {
            d * vin * r / (r + rl)
        } else {
            (1.0 - d) * vin / ((1.0 - d).powi(2) + rl / r)
        };
        assert!((v - exact).abs() < 1e-12 * exact, "{kind}: {v} vs {exact}");
        let cols: Vec<_> = ["x.p_in", "x.p_out", "x.loss"]
            .iter()
            .map(|n| sim.column(n).unwrap())
            .collect();
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(1e-6, 1e-6), &cols, &mut s).unwrap();
        let (p_in, p_out, loss) = (s.data[0], s.data[1], s.data[2]);
        assert!(
            (p_in - p_out - loss).abs() < 1e-9 * p_in,
            "{kind}: {p_in} {p_out} {loss}"
        );
        assert!((p_out - v * v / r).abs() < 1e-9 * p_out, "{kind}: {p_out}");
    }
}

/// The buck's diode blocks a reverse current and the half bridge passes
/// it. The duty falls from 0.5 to 0.1 with a charged output capacitor and
/// a light load: the half bridge's inductor current reverses (energy flows
/// back to the input), the buck's stops at zero and stays there (blocking)
/// while the capacitor discharges into the load. Both circuits close their
/// energy balance to 1e-6 relative (the ledger's trapezoidal sums across
/// the duty step and the blocking event err by O(h·Δp): 2e-7 s steps).
#[test]
fn buck_diode_blocks_while_the_half_bridge_reverses() {
    use rcfsim::lib::electrical::basic::Capacitor;
    use rcfsim::lib::electrical::converters::AveragedConverter;
    for bidir in [false, true] {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("V1", 24.0).unwrap(), &["in", "0"]).unwrap();
        c.add(Step::new("D", 1e-3, 0.5, 0.1).unwrap(), &["d"]).unwrap();
        let conv = if bidir {
            // terminals lo_p lo_n hi_p hi_n d
            c.add(
                AveragedConverter::bidirectional("X", 1e-4, 0.01).unwrap(),
                &["out", "0", "in", "0", "d"],
            )
        } else {
            c.add(
                AveragedConverter::buck("X", 1e-4, 0.01).unwrap(),
                &["in", "0", "out", "0", "d"],
            )
        };
        conv.unwrap();
        c.add(Capacitor::new("C", 470e-6, None).unwrap(), &["out", "0"])
            .unwrap();
        c.add(Resistor::new("R", 50.0).unwrap(), &["out", "0"]).unwrap();
        let mut sim = c
            .build(Options {
                energy: true,
                ..Options::default()
            })
            .unwrap();
        let cols = vec![sim.column("x.i_l").unwrap(), sim.column("x.blocking").unwrap()];
        let mut s = MemorySink::default();
        sim.tran(&TranSpec::fixed(2e-7, 3e-3), &cols, &mut s).unwrap();
        let (il, blk) = (s.column("x.i_l").unwrap(), s.column("x.blocking").unwrap());
        let low = il.iter().cloned().fold(f64::INFINITY, f64::min);
        let l = sim.ledger().clone();
        println!(
            "bidirectional {bidir}: lowest inductor current {low:.4} A, closure {:.2e}",
            l.closure_error()
        );
        if bidir {
            // The bidirectional current is counted low → high: reversing the
            // buck's direction is positive here.
            let high = il.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            assert!(high > 1.0, "the half bridge returns energy: {high}");
        } else {
            assert!(low > -1e-9, "the diode blocks: {low}");
            assert!(blk.contains(&1.0), "it blocked");
        }
        assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
    }
}

/// Heat ports: the losses of a stalled DC machine (`R·i²`), of a PMSM at a
/// steady operating point (`1.5·Rs·(id² + iq²)`) and of an averaged buck
/// (`rl·i²`) flow into a thermal node held to 300 K through a conductance
/// G: the node settles at `300 + loss/G` (to 1e-9 relative: one Newton
/// solve of the coupled electro-thermal operating point).
#[test]
fn heat_ports_carry_the_losses_into_the_thermal_node() {
    use rcfsim::lib::electrical::converters::AveragedConverter;
    use rcfsim::lib::machines::DcMachine;
    use rcfsim::lib::thermal::{TemperatureSource, ThermalConductor};
    let g = 4.0;
    let thermal = |c: &mut Circuit| {
        c.add(TemperatureSource::new("Tamb", 300.0), &["amb", "0"]).unwrap();
        c.add(ThermalConductor::new("G", g).unwrap(), &["hot", "amb"]).unwrap();
    };
    let mut cases: Vec<(&str, Circuit, f64)> = Vec::new();
    // Stalled DC machine: i = V/R.
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 12.0).unwrap(), &["a", "0"]).unwrap();
    c.add(
        DcMachine::new("M", 0.5, 1e-3, 0.1, 1e-3, 0.0)
            .unwrap()
            .with_heat_port(true),
        &["a", "0", "shaft", "hot"],
    )
    .unwrap();
    c.add(SpeedSource::new("W", 0.0), &["shaft", "0"]).unwrap();
    thermal(&mut c);
    cases.push(("dc machine", c, 0.5 * 24.0 * 24.0));
    // PMSM at the operating point of the steady-state test.
    let (rs, ld, lq, psi, pp, _) = M;
    let (id, iq, w) = (-20.0, 50.0, 100.0);
    let we = pp * w;
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("Vdc", 400.0).unwrap(), &["bus", "0"]).unwrap();
    c.add(Constant::new("Cd", rs * id - we * lq * iq).unwrap(), &["vd"])
        .unwrap();
    c.add(Constant::new("Cq", rs * iq + we * (ld * id + psi)).unwrap(), &["vq"])
        .unwrap();
    c.add(
        pmsm().with_heat_port(true),
        &["bus", "0", "shaft", "vd", "vq", "id", "iq", "hot"],
    )
    .unwrap();
    c.add(SpeedSource::new("W", w), &["shaft", "0"]).unwrap();
    thermal(&mut c);
    cases.push(("pmsm", c, 1.5 * rs * (id * id + iq * iq)));
    // Averaged buck into 6 Ohm: i = d·V/(R + rl).
    let (d, rl, r) = (0.4, 0.05, 6.0);
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 24.0).unwrap(), &["in", "0"]).unwrap();
    c.add(Constant::new("D", d).unwrap(), &["d"]).unwrap();
    c.add(
        AveragedConverter::buck("X", 1e-4, rl).unwrap().with_heat_port(true),
        &["in", "0", "out", "0", "d", "hot"],
    )
    .unwrap();
    c.add(Resistor::new("R", r).unwrap(), &["out", "0"]).unwrap();
    thermal(&mut c);
    let i = d * 24.0 / (r + rl);
    cases.push(("buck", c, rl * i * i));
    for (what, c, loss) in cases {
        let mut sim = c.build(Options::default()).unwrap();
        sim.op().unwrap();
        let t = sim.node_value("hot").unwrap();
        let exact = 300.0 + loss / g;
        println!("{what}: {t:.9} K, analytic {exact:.9} K");
        assert!((t - exact).abs() < 1e-9 * exact, "{what}: {t} vs {exact}");
    }
}

/// The ADVISOR GC_PM63 generator map through the map machine's table,
/// scaled as ADVISOR scales it (speed ×0.5, torque ×2) and read with the
/// generator's sign (its torque axis is the torque absorbed): held at half
/// of 4500 rpm and absorbing twice 80 N·m, the bus receives the shaft power
/// times the file's efficiency at (4500 rpm, 80 N·m), 0.8811 — the
/// `elec_output_power_w` column scaled by 0.5·2 = 1. Exact to 1e-9 at a grid
/// point.
#[test]
fn generator_map_with_advisor_scaling_and_sign() {
    use rcfsim::core::param::ParamValues;
    use rcfsim::lib::machines::MapMachine;
    let texts = vec![
        (
            "map",
            format!("{}/netlists/data/generator_map_GC_PM63.csv", env!("CARGO_MANIFEST_DIR")),
        ),
        ("y", "torque_in_nm".to_string()),
    ];
    let nums = [
        ("tau_max", 400.0),
        ("p_max", 100e3),
        ("spd_scale", 0.5),
        ("trq_scale", 2.0),
        ("map_sign", -1.0),
    ];
    let p = ParamValues::resolve_with_text(MapMachine::DESCRIPTOR.params, "G", &nums, &texts).unwrap();
    let g = MapMachine::from_params("G", &p).unwrap();
    let (w, tau) = (471.2389 * 0.5, 160.0);
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 600.0).unwrap(), &["bus", "0"]).unwrap();
    c.add(SpeedSource::new("W", w), &["shaft", "0"]).unwrap();
    c.add(Constant::new("Cmd", -tau).unwrap(), &["cmd"]).unwrap();
    c.add(g, &["bus", "0", "shaft", "cmd"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    sim.op().unwrap();
    let pe = sim.probe(&sim.column("g.p_elec").unwrap());
    let expect = -(w * tau) * 0.8811;
    assert!((pe - expect).abs() < 1e-9 * expect.abs(), "{pe} vs {expect}");
    // The file's own electrical output at the unscaled point, × 0.5 × 2.
    assert!((-pe - 33216.687).abs() < 1e-3, "{pe}");
}

/// A map machine drawing `p_watts` (100 rad/s held by a speed source, the
/// torque command ramped to P·η/ω over 1 s, constant η = 0.9) from 12 V
/// behind 0.1 Ω, `cap` across the bus (or none), run by the command line
/// with `options`: the CSV's rows and standard error.
fn cpl_run(p_watts: f64, cap: Option<&str>, options: &str) -> (Vec<Vec<f64>>, String) {
    let torque = p_watts * 0.9 / 100.0;
    cpl_deck(
        &format!("Acmd cmd ramp duration=1 height={torque}\n"),
        cap,
        options,
        "10m 2",
    )
}

/// [`cpl_run`] with the command's lines `cmd` (driving node `cmd`) and
/// the `.tran` arguments.
fn cpl_deck(cmd: &str, cap: Option<&str>, options: &str, tran: &str) -> (Vec<Vec<f64>>, String) {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("cpl.cir");
    let out = dir.path().join("cpl.csv");
    let cap = cap.map_or(String::new(), |c| format!("Cb dc 0 {c}\n"));
    std::fs::write(
        &deck,
        format!(
            "constant-power load\nV1 src 0 12\nR1 src dc 0.1\n{cap}{cmd}\
             AM dc 0 shaft cmd map_machine tau_max=100 p_max=10k eta=0.9\nAw shaft 0 speed_source value=100\n\
             .options {options}\n.tran {tran}\n.print tran v(dc) am.p_elec am.i am.derate\n.end\n"
        ),
    )
    .unwrap();
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_rcfsim"))
        .args(["run", deck.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(r.status.success(), "{options}, {cap}: {stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,v(dc),am.p_elec,am.i,am.derate"));
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (rows, stderr)
}

/// Issue 11, item 9: 600 W demanded from 12 V behind 0.1 Ω, whose maximum
/// power is 12²/(4·0.1) = 360 W. Above v_min (1 V by default) no bus
/// voltage serves 600 W (v·(12 − v)/0.1 = 600 has no real root); below it
/// the machine is a constant impedance, i = P·v/v_min²:
///
/// ```text
/// (12 − v)/0.1 = 600·v/1²  ⇒  v = 12/(1 + 0.1·600/1²) = 12/61 = 0.196721… V
/// P_drawn = v·i = 600·(v/v_min)² = 600·(12/61)² = 23.2196… W
/// ```
///
/// At a fixed step without a bus capacitor (the fold jumped in one step,
/// the law switched on the solution found below v_min), and with 10 mF on
/// the bus at a fixed step and adaptively (the collapse a transient through
/// v_min, Gear-2 damping its stiff 16 µs mode): every row's bus voltage is
/// positive (it was −48 V, 600 A), the last row is the closed form to
/// 1e-6, and one warning names the machine and the first time, once the
/// ramp passes 360 W at t = 0.6 s.
#[test]
fn constant_power_load_past_the_maximum_power_point_is_derated() {
    let (v_star, p_star) = (12.0 / 61.0, 600.0 * (12.0_f64 / 61.0).powi(2));
    for (cap, options) in [
        (None, "method=gear2"),
        (Some("10m"), "method=gear2"),
        (Some("10m"), "method=gear2 stepping=adaptive"),
    ] {
        let (rows, stderr) = cpl_run(600.0, cap, options);
        assert_eq!(rows.len(), 201, "{options}");
        for r in &rows {
            assert!(
                r[1] > 0.0 && r[3] >= 0.0,
                "{options}, {cap:?}: t = {} s, v = {} V, i = {} A",
                r[0],
                r[1],
                r[3]
            );
        }
        let last = rows.last().unwrap();
        let (v, p_elec, i) = (last[1], last[2], last[3]);
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        assert!(rel(v, v_star) < 1e-6, "{options}, {cap:?}: v = {v}, {v_star}");
        assert!(
            rel(v * i, p_star) < 1e-6 && rel(p_elec, p_star) < 1e-6,
            "{options}, {cap:?}: {p_elec} W"
        );
        assert!(
            rel(last[4], (v_star).powi(2)) < 1e-6,
            "the derating (v/v_min)²: {}",
            last[4]
        );
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{stderr}");
        let w = lines[0];
        assert!(w.contains(": 'AM': DC voltage below v_min = 1 V (first at t = "), "{w}");
        let first: f64 = w
            .split("first at t = ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(first > 0.6 && first < 0.7, "{w}");
        let lowest: f64 = w
            .split("lowest ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(lowest > 0.0 && lowest <= v_star * (1.0 + 1e-5), "{w}");
    }
}

/// 200 W from the same source is within its maximum power: the bus sits on
/// the constant-power branch's upper root of v·(12 − v)/0.1 = 200,
/// v = (12 + √(144 − 4·0.1·200))/2 = 10 V, the power drawn exactly 200 W,
/// at a fixed step and adaptively, with no warning.
#[test]
fn constant_power_load_within_the_maximum_power_point_is_exact() {
    let v_star = (12.0 + (144.0_f64 - 4.0 * 0.1 * 200.0).sqrt()) / 2.0;
    for options in ["method=gear2", "method=gear2 stepping=adaptive", "method=trap"] {
        let (rows, stderr) = cpl_run(200.0, None, options);
        let last = rows.last().unwrap();
        assert!((last[1] - v_star).abs() < 1e-9 * v_star, "{options}: {last:?}");
        assert!((last[1] * last[3] - 200.0).abs() < 1e-9 * 200.0, "{options}: {last:?}");
        assert_eq!(last[4], 1.0);
        assert_eq!(stderr, "", "{options}");
    }
}

/// Derated, the bus stays low while the demand falls (at 200 W the
/// impedance v_min²/P still puts it at 12/21 V, below v_min: a collapsed
/// bus is one of the demand's three operating points) until the impedance's
/// operating point 12/(1 + 0.1·P) rises above v_min, below P = 110 W; the
/// machine then draws its demand again, and at no demand the bus is at
/// 12 V. One warning for the whole excursion.
#[test]
fn derated_load_recovers_when_its_demand_falls() {
    let cmd = "Au u1 ramp duration=1 height=5.4\nAd u2 ramp t0=1.5 duration=2 height=-5.4\n\
               Acmd u1 u2 cmd sum\n";
    let (rows, stderr) = cpl_deck(cmd, Some("10m"), "method=gear2", "10m 4");
    assert!(rows.iter().all(|r| r[1] > 0.0), "a negative bus voltage");
    let at = |t: f64| rows.iter().find(|r| (r[0] - t).abs() < 1e-9).unwrap();
    // At 2.5 s the demand is 300 W, falling: still derated, v = 12/(1 + 0.1·300)
    // but for the capacitor's current C·dv/dt (0.4 V/s through 310 S: 1e-5 V).
    let r = at(2.5);
    assert!((r[1] - 12.0 / 31.0).abs() < 3e-5 && r[4] < 1.0, "{r:?}");
    // Recovered below 110 W (t > 3.3 s); at 4 s no demand: 12 V, full law.
    let r = at(3.4);
    assert!(r[4] == 1.0 && r[1] > 1.0, "{r:?}");
    let r = at(4.0);
    assert!((r[1] - 12.0).abs() < 1e-9 && r[4] == 1.0 && r[2].abs() < 1e-9, "{r:?}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
}

/// 600 W demanded from t = 0: the operating point, and a UIC start (whose
/// bus starts at the initial guess, 0 V), are the derated point 12/61 V
/// already in the t = 0 row, never the −48 V the current held at
/// P/v_min finds.
#[test]
fn constant_power_load_past_the_maximum_power_point_from_the_start() {
    for tran in ["10m 0.1", "10m 0.1 uic"] {
        let (rows, stderr) = cpl_deck("Acmd cmd constant value=5.4\n", None, "method=gear2", tran);
        for r in &rows {
            assert!((r[1] - 12.0 / 61.0).abs() < 1e-12, "{tran}: {r:?}");
        }
        assert!(
            stderr.contains("(first at t = 0 s; lowest 0.196721 V)"),
            "{tran}: {stderr}"
        );
    }
}

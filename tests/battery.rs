//! The battery models (issue 5) against analytic results and conservation
//! laws. Each test states its tolerance and why.

use rcfsim::core::prelude::*;
use rcfsim::lib::battery::Battery;
use rcfsim::lib::electrical::basic::Resistor;
use rcfsim::lib::electrical::sources::{CurrentSource, VoltageSource, Waveform};
use rcfsim::lib::thermal::{HeatCapacitor, TemperatureSource};
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};
use rcfsim::ColumnByName;
use std::path::{Path, PathBuf};

const TA: f64 = 298.15;

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("netlists/data")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn deck(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("netlists/battery")
        .join(name)
}

/// A battery discharged by the current waveform `w` (out of p), with the
/// ambient held at 25 °C.
fn circuit(bat: Battery, w: Waveform) -> Circuit {
    let mut c = Circuit::new();
    c.add(bat, &["p", "0", "amb"]).unwrap();
    c.add(TemperatureSource::new("Ta", TA), &["amb", "0"]).unwrap();
    c.add(CurrentSource::new("I1", w).unwrap(), &["p", "0"]).unwrap();
    c
}

fn run(c: Circuit, method: Method, h: f64, stop: f64, probes: &[&str]) -> MemorySink {
    let mut sim = c
        .build(Options {
            method,
            ..Options::default()
        })
        .unwrap();
    let cols: Vec<Column> = probes.iter().map(|p| sim.column(p).unwrap()).collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(h, stop), &cols, &mut s).unwrap();
    s
}

/// A cell with constant parameters (thevenin without files).
fn cell(extra: &[(&str, f64)]) -> Battery {
    let mut p = vec![
        ("e0", 3.6),
        ("rd", 0.01),
        ("rc", 0.02),
        ("capacity", 2.0),
        ("mcp", 300.0),
        ("ha", 0.5),
        ("t0", TA),
    ];
    for &(k, v) in extra {
        p.retain(|(n, _)| *n != k);
        p.push((k, v));
    }
    Battery::with("B1", &p, &[]).unwrap()
}

/// A current step to `i` at `t0`, rising in `rise`.
fn step_at(t0: f64, i: f64, rise: f64) -> Waveform {
    Waveform::Pwl(vec![(0.0, 0.0), (t0, 0.0), (t0 + rise, i)])
}

/// At constant current the SOC falls linearly at `I/Qmax` (discharge),
/// `I·(I/i_ref)^(n−1)/Qmax` with Peukert, and rises at `η·I/Qmax` on
/// charge. Every method integrates a ramp exactly, so the tolerance is
/// round-off: 1e-11 over 3600 steps.
#[test]
fn soc_falls_linearly_at_i_over_qmax() {
    let q = 2.0 * 3600.0;
    type Case<'a> = (&'a [(&'a str, f64)], f64, f64);
    let cases: [Case; 3] = [
        (&[], 1.0, 1.0 / q),
        (
            &[("peukert", 1.3), ("i_ref", 0.4)],
            1.0,
            1.0 * (1.0f64 / 0.4).powf(0.3) / q,
        ),
        (&[("eta", 0.9), ("soc0", 0.2)], -1.0, -0.9 / q),
    ];
    for m in Method::ALL {
        for (extra, i, rate) in cases {
            let c = circuit(cell(extra), Waveform::Dc(i));
            let s = run(c, m, 1.0, 3600.0, &["b1.soc"]);
            let soc = s.column("b1.soc").unwrap();
            let soc0 = soc[0];
            for (t, v) in s.time.iter().zip(&soc) {
                let want = soc0 - rate * t;
                assert!((v - want).abs() < 1e-11, "{m} {extra:?} at {t}: {v} vs {want}");
            }
        }
    }
}

/// A current step of +5 A makes the terminal voltage jump by `I·Rd`, a
/// step to −5 A from rest by `I·Rc` (the direction flips at a located
/// event), and the RC branch then relaxes with `τ = R1·C1`:
/// `v = E − R·I − I·R1·(1 − e^{−t/τ})`.
///
/// The jump: a run stepping at 10 µs through a 10 µs rise, read one step
/// after the rise (a direction change found at the very start of a step
/// takes effect from the next step, the driver's event convention); the
/// RC branch moves by `I·15 µs/C1` = 3.8e-8 V meanwhile, so 1e-7 V. The relaxation:
/// every output point of a run at h = τ/200, to 2e-4·I·R1 for the
/// second-order methods ((h/τ)²-sized error, plus the 1 ms rise of that
/// run's step: 5e-5 relative) and 5e-3·I·R1 for backward Euler (first
/// order, h/(2τ)).
#[test]
fn voltage_jump_is_i_r_and_relaxes_with_r1_c1() {
    let (e0, rd, rc, r1, c1) = (3.6, 0.01, 0.02, 0.005, 2000.0);
    let tau = r1 * c1;
    let b = || cell(&[("r1", r1), ("c1", c1), ("soc0", 0.5)]);
    for m in Method::ALL {
        for (i, r) in [(5.0, rd), (-5.0, rc)] {
            let s = run(circuit(b(), step_at(1.0, i, 1e-5)), m, 1e-5, 1.0 + 5e-5, &["v(p)"]);
            let v = s.column("v(p)").unwrap();
            let k0 = s.time.iter().position(|&t| t >= 1.0 - 1e-9).unwrap();
            let jump = v[k0] - v[k0 + 2];
            assert!((jump - i * r).abs() < 1e-7, "{m} I={i}: jump {jump} vs {}", i * r);

            let s = run(
                circuit(b(), step_at(1.0, i, 1e-3)),
                m,
                tau / 200.0,
                1.0 + 5.0 * tau,
                &["v(p)"],
            );
            let v = s.column("v(p)").unwrap();
            let tol = if m.order() == 1 { 5e-3 } else { 2e-4 } * (i * r1).abs();
            for (k, &t) in s.time.iter().enumerate().filter(|(_, &t)| t > 1.0 + 1e-3) {
                let want = e0 - r * i - i * r1 * (1.0 - (-(t - 1.0) / tau).exp());
                assert!((v[k] - want).abs() < tol, "{m} I={i} at {t}: {} vs {want}", v[k]);
            }
        }
    }
}

/// Peukert (5-2): the capacities delivered at two rates obey
/// `C1 = C2·(I2/I1)^(n−1)`. Each capacity is `I·t_empty`, the time at which
/// the SOC (a ramp, integrated exactly) crosses zero, interpolated
/// linearly (exact on a ramp): 1e-9 relative.
#[test]
fn peukert_capacities_at_two_rates() {
    let n = 1.35;
    let capacity = |i: f64| {
        // soc_unbounded: the run goes on past empty, where the capacity is
        // read off the SOC's zero crossing (a bounded battery ends the run
        // the step after it).
        let b = cell(&[
            ("peukert", n),
            ("i_ref", 0.4),
            ("capacity", 1.0),
            ("soc_unbounded", 1.0),
        ]);
        let s = run(
            circuit(b, Waveform::Dc(i)),
            Method::Trapezoidal,
            10.0,
            40000.0,
            &["b1.soc"],
        );
        let soc = s.column("b1.soc").unwrap();
        let k = soc.iter().position(|&q| q <= 0.0).expect("emptied");
        let (t0, t1, q0, q1) = (s.time[k - 1], s.time[k], soc[k - 1], soc[k]);
        i * (t0 + (t1 - t0) * q0 / (q0 - q1)) / 3600.0
    };
    let (i1, i2) = (0.2, 1.0);
    let (c1, c2) = (capacity(i1), capacity(i2));
    let want = c2 * (i2 / i1).powf(n - 1.0);
    println!("C({i1} A) = {c1:.6} Ah, C({i2} A) = {c2:.6} Ah, Peukert {want:.6} Ah");
    assert!((c1 - want).abs() < 1e-9 * want, "{c1} vs {want}");
    assert!(c1 > c2, "less capacity at the higher rate");
}

/// Eq. 5-12 at steady state: `T − Ta = I²R/(h·A)` per cell. A pack of
/// 2 × 3 cells at 30 A (10 A per cell) with `mcp/ha` = 100 s run for 40
/// time constants: the transient has decayed to e^−40, so 1e-6 relative.
/// With the cooler (on above 299 K) the rise is `I²R/ha_cool` and the
/// cooler is on.
#[test]
fn steady_temperature_rise_is_i2r_over_ha() {
    let (rd, ha, ha_cool, i_cell) = (0.01, 0.5, 2.0, 10.0);
    let pack = [("ns", 2.0), ("np", 3.0), ("mcp", 50.0), ("ha", ha), ("capacity", 100.0)];
    for (cool, g) in [(false, ha), (true, ha_cool)] {
        let mut p = pack.to_vec();
        if cool {
            p.extend([("ha_cool", ha_cool), ("t_cool", 299.0)]);
        }
        let s = run(
            circuit(cell(&p), Waveform::Dc(3.0 * i_cell)),
            Method::Trapezoidal,
            1.0,
            4000.0,
            &["b1.temperature", "b1.cooling", "b1.heat"],
        );
        let t = *s.column("b1.temperature").unwrap().last().unwrap();
        let want = i_cell * i_cell * rd / g;
        println!("cooler {cool}: rise {:.9} K, analytic {want:.9} K", t - TA);
        assert!(((t - TA) - want).abs() < 1e-6 * want, "{} vs {want}", t - TA);
        assert_eq!(
            *s.column("b1.cooling").unwrap().last().unwrap(),
            f64::from(u8::from(cool))
        );
        let heat = *s.column("b1.heat").unwrap().last().unwrap();
        assert!(
            (heat - 6.0 * i_cell * i_cell * rd).abs() < 1e-9 * heat,
            "pack heat {heat}"
        );
    }
}

/// The energy balance closes: chemical energy `∫E·i` = terminal energy
/// (the load resistor and the source) + `∫(R·i² + v1²/R1)` + the change of
/// `½·C1·v1²`. A 3-cell Li-ion module from the ADVISOR tables, with the RC
/// branch, Peukert, temperature feedback, discharged then charged through
/// a resistor from a stepped voltage (the direction flips at an event).
/// The ledger sums the reported powers by the trapezoidal rule, the same
/// rule as the integration: 1e-6 relative at h = τ/100.
#[test]
fn energy_balance_closes() {
    let b = Battery::with(
        "B1",
        &[
            ("ns", 3.0),
            ("r1", 2e-3),
            ("c1", 5000.0),
            ("peukert", 1.05),
            ("i_ref", 2.0),
            ("soc0", 0.7),
            ("mcp", 300.0),
            ("ha", 0.05),
        ],
        &[
            ("ocv_file", &data("li_cell_voc.csv")),
            ("r_file", &data("li_cell_r.csv")),
            ("cap_file", &data("li_cell_capacity.csv")),
        ],
    )
    .unwrap();
    let mut c = Circuit::new();
    c.add(b, &["p", "0", "amb"]).unwrap();
    // The ambient is a large heat capacitor: a temperature source would
    // report T·Q̇ (W·K) as supplied power to the ledger.
    c.add(HeatCapacitor::new("Ca", 1e7, Some(TA)).unwrap(), &["amb"])
        .unwrap();
    let w = Waveform::Pwl(vec![(0.0, 9.0), (300.0, 9.0), (301.0, 12.0)]);
    c.add(VoltageSource::new("V1", w).unwrap(), &["s", "0"]).unwrap();
    c.add(Resistor::new("R1", 0.2).unwrap(), &["s", "p"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("b1.current").unwrap(), sim.column("b1.direction").unwrap()];
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(0.1, 600.0).uic(), &cols, &mut s).unwrap();
    let i = s.column("b1.current").unwrap();
    let dir = s.column("b1.direction").unwrap();
    assert!(
        i.iter().any(|&x| x > 1.0) && i.iter().any(|&x| x < -1.0),
        "both directions"
    );
    assert_eq!(*dir.last().unwrap(), -1.0, "charging at the end");
    let l = sim.ledger().clone();
    println!("{l:?}, closure {:e}", l.closure_error());
    assert!(l.supplied.abs() > 100.0 && l.dissipated > 0.0, "{l:?}");
    assert!(l.closure_error().abs() < 1e-6, "closure {}", l.closure_error());
}

/// A pack of `ns` cells in series carrying the cell's current gives `ns`
/// times its voltage, and `np` strings at `np` times the current the same
/// voltage (same SOC, temperature and RC trajectory). Both runs solve the
/// same scaled equations; Newton stops within its tolerance on each, so
/// 1e-8 relative.
#[test]
fn series_pack_gives_ns_times_the_voltage() {
    let files = [
        ("ocv_file", data("li_cell_voc.csv")),
        ("r_file", data("li_cell_r.csv")),
        ("cap_file", data("li_cell_capacity.csv")),
    ];
    let texts: Vec<(&str, &str)> = files.iter().map(|(k, v)| (*k, v.as_str())).collect();
    let mk = |ns: f64, np: f64| {
        let p = [
            ("ns", ns),
            ("np", np),
            ("r1", 2e-3),
            ("c1", 5000.0),
            ("mcp", 300.0),
            ("ha", 0.05),
        ];
        let b = Battery::with("B1", &p, &texts).unwrap();
        let s = run(
            circuit(b, step_at(1.0, 6.0 * np, 1e-3)),
            Method::Trapezoidal,
            1.0,
            1800.0,
            &["v(p)"],
        );
        s.column("v(p)").unwrap()
    };
    let one = mk(1.0, 1.0);
    for (ns, np) in [(4.0, 1.0), (1.0, 3.0), (96.0, 2.0)] {
        let pack = mk(ns, np);
        for (k, (a, b)) in one.iter().zip(&pack).enumerate() {
            assert!(
                (b - ns * a).abs() < 1e-8 * b.abs(),
                "{ns}s{np}p at {k}: {b} vs {}",
                ns * a
            );
        }
    }
}

/// Shepherd (5-5, `v = E0 − (Ri + Ki/soc)·I`) and Unnewehr (5-6..5-8,
/// `v = E0 − Ki·(1 − soc) − (R0 − KR·(1 − soc))·I`) at constant current
/// against the exact SOC ramp: the voltage is algebraic in the SOC, so the
/// tolerance is Newton's (reltol 1e-3 on a converged, nearly linear
/// update): 1e-9 V.
#[test]
fn shepherd_and_unnewehr_follow_their_equations() {
    let (e0, r0, ki, kr, q, i) = (12.6, 0.02, 0.05, 0.01, 10.0, 5.0);
    let common = [
        ("e0", e0),
        ("rd", r0),
        ("ki", ki),
        ("capacity", q),
        ("mcp", 300.0),
        ("ha", 0.5),
    ];
    type Law = fn(f64, f64, f64, f64, f64, f64) -> f64;
    let laws: [(&str, Law); 2] = [
        ("shepherd", |e0, r0, ki, _kr, soc, i| e0 - (r0 + ki / soc) * i),
        ("unnewehr", |e0, r0, ki, kr, soc, i| {
            e0 - ki * (1.0 - soc) - (r0 - kr * (1.0 - soc)) * i
        }),
    ];
    for (model, law) in laws {
        let mut p = common.to_vec();
        p.push(("kr", kr));
        let b = Battery::with("B1", &p, &[("model", model)]).unwrap();
        let s = run(
            circuit(b, Waveform::Dc(i)),
            Method::Gear2,
            10.0,
            6000.0,
            &["v(p)", "b1.soc"],
        );
        let v = s.column("v(p)").unwrap();
        for (k, &t) in s.time.iter().enumerate() {
            let soc = 1.0 - i * t / (q * 3600.0);
            let want = law(e0, r0, ki, kr, soc, i);
            assert!((v[k] - want).abs() < 1e-9, "{model} at {t}: {} vs {want}", v[k]);
        }
    }
}

/// The CC–CV charger deck: 30 A until the terminal voltage reaches the
/// set voltage, then that voltage while the current tapers. No chatter:
/// the PI leaves its current limit once, the current then never rises
/// (1e-6 A of Newton noise allowed), and the voltage never overshoots the
/// set point by more than 5 mV: the PI's tracking error while the current
/// falls, about `(di/dt)/ki` (0.01 A/s over ki = 5 A/(V·s): 2 mV).
#[test]
fn cc_cv_charge_hands_over_without_chatter() {
    let mut p = prepare(&deck("cc_cv_charge.cir"), &Overrides::default(), &Registry::builtin())
        .unwrap_or_else(|f| panic!("{}", f.message()));
    let (spec, _) = p.deck.analyses.tran.clone().expect("a .tran");
    let mut s = MemorySink::default();
    p.sim.tran(&spec, &p.columns, &mut s).unwrap();
    let i = s.column("abat.current").unwrap();
    let v = s.column("v(p)").unwrap();
    let vset = *s.column("v(vset)").unwrap().last().unwrap();
    let cc: Vec<bool> = i.iter().map(|&x| (x + 30.0).abs() < 1e-6).collect();
    // The first sample is the UIC start (no current yet).
    let handovers = cc[1..].windows(2).filter(|w| w[0] != w[1]).count();
    assert!(cc[1], "starts in CC");
    assert_eq!(handovers, 1, "one CC → CV handover");
    let k = cc.iter().rposition(|&x| x).unwrap();
    println!(
        "handover at {} s, final current {:.3} A, final voltage {:.5} V",
        s.time[k],
        i.last().unwrap(),
        v.last().unwrap()
    );
    for w in i[k..].windows(2) {
        // Charging currents are negative: tapering means rising towards 0.
        assert!(w[1] >= w[0] - 1e-6, "current rises again: {} → {}", w[0], w[1]);
    }
    assert!(v.iter().all(|&x| x < vset + 5e-3), "overshoot");
    assert!((v.last().unwrap() - vset).abs() < 1e-4, "holds the set voltage");
    assert!(i.last().unwrap().abs() < 0.3 * 30.0, "tapered");
}

/// Bad input is an error naming the problem, never a panic.
#[test]
fn bad_parameters_are_errors() {
    let base = [
        ("e0", 3.6),
        ("rd", 0.01),
        ("capacity", 2.0),
        ("mcp", 300.0),
        ("ha", 0.5),
    ];
    let e = |p: &[(&str, f64)], t: &[(&str, &str)]| Battery::with("B1", p, t).unwrap_err().to_string();
    assert!(e(&base, &[("model", "plante")]).contains("unknown battery model"));
    assert!(e(&base[1..], &[]).contains("e0"));
    let mut p = base.to_vec();
    p.push(("peukert", 1.2));
    assert!(e(&p, &[]).contains("i_ref"));
    let mut p = base.to_vec();
    p.push(("ns", 1.5));
    assert!(e(&p, &[]).contains("whole number"));
    let mut p = base.to_vec();
    p.push(("r1", 0.01));
    assert!(e(&p, &[]).contains("c1"));
    assert!(e(&base, &[("ocv_file", "/nonexistent/ocv.csv")]).contains("no such file"));
    assert!(e(&base, &[("ocv_file", &data("li_cell_voc.csv")), ("ocv_col", "vocv")]).contains("did you mean"));
    assert!(e(&base, &[("model", "shepherd"), ("r_file", &data("li_cell_r.csv"))]).contains("thevenin only"));
}

/// The internal-resistance deck (eq. 5-13): `Rint = Rload·(Voc − Vb)/Vb`
/// read across the switching instant equals the table's discharge
/// resistance of the 3-cell module (`3·r_dis(soc, 25 °C)`, on grid points).
/// Vb is read 10 ms after the switch; the SOC falls by 4e-6 meanwhile, and
/// at 20 % SOC the cell resistance rises by 0.08 Ω per unit SOC (4e-5
/// relative); the load's switch adds 1 µΩ: 1e-4.
#[test]
fn internal_resistance_deck_recovers_the_table() {
    let mut p = prepare(
        &deck("internal_resistance.cir"),
        &Overrides::default(),
        &Registry::builtin(),
    )
    .unwrap_or_else(|f| panic!("{}", f.message()));
    let (spec, _) = p.deck.analyses.tran.clone().expect("a .tran");
    let mut s = MemorySink::default();
    p.sim.tran(&spec, &p.columns, &mut s).unwrap();
    let table = rcfsim::core::table::CsvData::read(Path::new(&data("li_cell_r.csv")))
        .unwrap()
        .table2("soc", "temp_c", "r_dis_ohm")
        .unwrap();
    let kb = s.time.iter().rposition(|&t| t <= 10.0 - 1e-9).unwrap();
    for soc in [20, 40, 60, 80, 100] {
        let v = s.column(&format!("v(p{soc})")).unwrap();
        let (voc, vb) = (v[kb], v[kb + 2]);
        let rint = 1.0 * (voc - vb) / vb;
        let want = 3.0 * table.eval(f64::from(soc) / 100.0, 25.0).0;
        println!("soc {soc} %: Rint {rint:.6} Ohm, table {want:.6} Ohm");
        assert!((rint - want).abs() < 1e-4 * want, "soc {soc}: {rint} vs {want}");
    }
}

/// Newton through zero current: a 5 A, 0.1 Hz sine through the Li-ion cell
/// (tables, RC branch, Peukert) crosses zero 19 times after the start
/// (5 s, 10 s, … 95 s). The direction state changes exactly once per
/// crossing (19 discontinuities), no Newton failure, and
/// under three iterations per step on average (the stamp is smooth within
/// a direction). Counts, so exact; the iteration bound has a margin of
/// one over the 1–2 iterations a smooth nonlinear step takes.
#[test]
fn newton_passes_cleanly_through_zero_current() {
    let b = Battery::with(
        "B1",
        &[
            ("r1", 5e-3),
            ("c1", 4000.0),
            ("peukert", 1.05),
            ("i_ref", 2.0),
            ("soc0", 0.6),
            ("mcp", 300.0),
            ("ha", 0.05),
        ],
        &[
            ("ocv_file", &data("li_cell_voc.csv")),
            ("r_file", &data("li_cell_r.csv")),
            ("cap_file", &data("li_cell_capacity.csv")),
        ],
    )
    .unwrap();
    let w = Waveform::Sin {
        vo: 0.0,
        va: 5.0,
        freq: 0.1,
        td: 0.0,
        theta: 0.0,
        phase: 0.0,
    };
    let mut sim = circuit(b, w).build(Options::default()).unwrap();
    let cols = vec![sim.column("b1.direction").unwrap()];
    let mut s = MemorySink::default();
    let st = sim.tran(&TranSpec::fixed(0.01, 100.0 - 1e-3), &cols, &mut s).unwrap();
    let dir = s.column("b1.direction").unwrap();
    let flips = dir.windows(2).filter(|w| w[0] != w[1]).count();
    let per_step = st.newton_iterations as f64 / st.accepted as f64;
    println!("{st:?}: {flips} flips, {per_step:.2} iterations per step");
    // The first half wave discharges (the initial direction): 19 changes
    // at the remaining crossings 5 s, 10 s, … 95 s.
    assert_eq!(flips, 19, "one direction change per zero crossing");
    assert_eq!(st.events, 19, "no chatter: one discontinuity per crossing");
    assert_eq!(st.rejected_newton, 0);
    assert!(per_step < 3.0, "{per_step} iterations per step");
}

/// The Jacobian is exact: with reltol = 1e-12 Newton still converges in
/// about three iterations per step (quadratic convergence; the last
/// iteration confirms) for every model, through a 50 A sine with strong
/// electro-thermal coupling (a 30 J/K cell). Dropping ∂v/∂T and half of
/// ∂P/∂i from the Thevenin stamp raises it to 3.7, so the bound is 3.2.
#[test]
fn newton_converges_quadratically() {
    let thevenin = Battery::with(
        "B1",
        &[
            ("ns", 3.0),
            ("r1", 5e-3),
            ("c1", 4000.0),
            ("peukert", 1.05),
            ("i_ref", 2.0),
            ("soc0", 0.6),
            ("mcp", 30.0),
            ("ha", 0.05),
            ("eta", 0.9),
            // ±50 A for 30 s swings the small cells' SOC past [0, 1]: this
            // test is about Newton, not about the bound.
            ("soc_unbounded", 1.0),
        ],
        &[
            ("ocv_file", &data("li_cell_voc.csv")),
            ("r_file", &data("li_cell_r.csv")),
            ("cap_file", &data("li_cell_capacity.csv")),
        ],
    )
    .unwrap();
    let analytic = |model: &str| {
        let p = [
            ("e0", 12.0),
            ("rd", 0.02),
            ("ki", 0.01),
            ("kr", 0.005),
            ("capacity", 0.01),
            ("soc0", 0.9),
            ("soc_unbounded", 1.0),
            ("mcp", 30.0),
            ("ha", 0.05),
            ("peukert", 1.2),
            ("i_ref", 1.0),
        ];
        Battery::with("B1", &p, &[("model", model)]).unwrap()
    };
    for (model, b) in [
        ("thevenin", thevenin),
        ("shepherd", analytic("shepherd")),
        ("unnewehr", analytic("unnewehr")),
    ] {
        let w = Waveform::Sin {
            vo: 0.0,
            va: 50.0,
            freq: 0.1,
            td: 0.0,
            theta: 0.0,
            phase: 0.0,
        };
        let mut sim = circuit(b, w)
            .build(Options {
                reltol: 1e-12,
                ..Options::default()
            })
            .unwrap();
        let cols = vec![sim.column("b1.soc").unwrap()];
        let st = sim.tran(&TranSpec::fixed(0.1, 30.0), &cols, &mut NullSink).unwrap();
        let per_step = st.newton_iterations as f64 / st.accepted as f64;
        println!("{model}: {per_step:.3} iterations per step");
        assert!(per_step < 3.2, "{model}: {per_step}");
    }
}

/// The limit flags: after a 5 A discharge step (at 1 s, rising in 1 ms:
/// effectively at 1.0005 s) on a 2-cell string the voltage
/// `2·(E − Rd·I − I·R1·(1 − e^{−t/τ}))` falls below `2·v_min` at
/// `t* = −τ·ln(1 − (E − Rd·I − v_min)/(I·R1))`; `v_limit` is −1 after it
/// and 0 before, `i_limit` +1 above `i_max_dis` and 0 before the step. The
/// flags are evaluated at the output points (h = τ/1000); the points within
/// 2 ms of the crossings (the rise, the ramp's 0.5 ms shift) are skipped.
#[test]
fn limit_flags_follow_the_limits() {
    let (e0, rd, r1, c1, i, v_min): (f64, f64, f64, f64, f64, f64) = (3.6, 0.01, 0.005, 2000.0, 5.0, 3.535);
    let tau = r1 * c1;
    let t_star = -tau * (1.0 - (e0 - rd * i - v_min) / (i * r1)).ln();
    let b = cell(&[
        ("ns", 2.0),
        ("r1", r1),
        ("c1", c1),
        ("v_min", v_min),
        ("v_max", 3.7),
        ("i_max_dis", 4.0),
    ]);
    let s = run(
        circuit(b, step_at(1.0, i, 1e-3)),
        Method::Trapezoidal,
        tau / 1000.0,
        1.0 + 3.0 * tau,
        &["b1.v_limit", "b1.i_limit", "v(p)"],
    );
    let vl = s.column("b1.v_limit").unwrap();
    let il = s.column("b1.i_limit").unwrap();
    println!("t* = {t_star:.4} s");
    let t_cross = 1.0005 + t_star;
    for (k, &t) in s.time.iter().enumerate() {
        if (t - t_cross).abs() > 2e-3 {
            let want = if t > t_cross { -1.0 } else { 0.0 };
            assert_eq!(vl[k], want, "v_limit at {t} (crossing at {t_cross})");
        }
        if (t - 1.0).abs() > 2e-3 {
            assert_eq!(il[k], if t > 1.0 { 1.0 } else { 0.0 }, "i_limit at {t}");
        }
    }
    assert_eq!(*vl.last().unwrap(), -1.0);
}

/// The optional fourth terminal carries the SOC as a signal (for an energy
/// management): it equals the `soc` quantity at every output point, to
/// round-off, through a discharge.
#[test]
fn soc_signal_output_follows_the_soc() {
    let mut c = Circuit::new();
    c.add(cell(&[("soc0", 0.9)]).with_soc_output(true), &["p", "0", "amb", "soc"])
        .unwrap();
    c.add(TemperatureSource::new("Ta", TA), &["amb", "0"]).unwrap();
    c.add(CurrentSource::new("I1", step_at(10.0, 4.0, 1.0)).unwrap(), &["p", "0"])
        .unwrap();
    let s = run(c, Method::Trapezoidal, 1.0, 600.0, &["v(soc)", "b1.soc"]);
    let (y, q) = (s.column("v(soc)").unwrap(), s.column("b1.soc").unwrap());
    assert!(q.last().unwrap() < &0.6, "it discharged: {:?}", q.last());
    for (a, b) in y.iter().zip(&q) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
}

//! The parallel hybrid's energy management (`parallel_ems`) driven by
//! prescribed signals: mode instants on ramps and steps against the
//! crossing times computed by hand, the torque split in each mode against
//! its closed form, the limits and the SOC guards.

use rcfsim::core::param::ParamValues;
use rcfsim::core::prelude::*;
use rcfsim::lib::parallel_ems::ParallelEms;
use rcfsim::lib::signals::{Constant, Integrator, Ramp, Sum};
use rcfsim::ColumnByName;

const C_MAX: f64 = 2500.0;
const H: f64 = 0.01;

fn ems(extra: &[(&str, f64)]) -> ParallelEms {
    let mut nums = vec![
        ("c_max", C_MAX),
        ("w_launch", 50.0),
        ("p_on", 60.5e3),
        ("p_off", 30.3e3),
        ("soc_target", 0.6),
        ("soc_min", 0.4),
        ("soc_max", 0.8),
        ("t_eng_max", 1500.0),
        ("t_mot_max", 1000.0),
    ];
    // A later entry overrides an earlier one of the same name.
    for (k, v) in extra {
        nums.retain(|(n, _)| n != k);
        nums.push((k, *v));
    }
    let p = ParamValues::resolve_with_text(ParallelEms::DESCRIPTOR.params, "E", &nums, &[]).unwrap();
    ParallelEms::from_params("E", &p).unwrap()
}

/// The recorded run: time and the columns t_dem, w, soc, mode, t_eng,
/// t_mot, clutch, p_dem, and `on`, the time the clutch has been closed,
/// `∫ clutch/c_max dt`. The output rows lie on the grid, not on the
/// events; `on` shows where the switches were: after a located switch the
/// integration restarts with backward Euler, exact for the constant
/// clutch command, so `on` is exact to the event tolerance.
struct Run {
    t: Vec<f64>,
    cols: Vec<Vec<f64>>,
}

const NAMES: [&str; 9] = [
    "v(td)", "v(w)", "v(soc)", "e.mode", "v(te)", "v(tm)", "v(cl)", "e.p_dem", "v(on)",
];

/// Runs `c` (which drives nodes td, w, soc) with the block on them.
fn run(c: Circuit, e: ParallelEms, stop: f64) -> (Run, Stats) {
    let (r, s, _) = run_warned(c, e, stop);
    (r, s)
}

/// [`run`], and the run's warnings.
fn run_warned(mut c: Circuit, e: ParallelEms, stop: f64) -> (Run, Stats, Vec<String>) {
    c.add(e, &["td", "w", "soc", "te", "tm", "cl"]).unwrap();
    c.add(Integrator::new("On", 1.0 / C_MAX, 0.0).unwrap(), &["cl", "on"])
        .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols: Vec<_> = NAMES.iter().map(|n| sim.column(n).unwrap()).collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(H, stop), &cols, &mut s).unwrap();
    let cols = NAMES.iter().map(|n| s.column(n).unwrap().to_vec()).collect();
    let warnings = sim.warnings().iter().map(ToString::to_string).collect();
    (
        Run {
            t: s.time.clone(),
            cols,
        },
        sim.stats().clone(),
        warnings,
    )
}

impl Run {
    /// The first recorded time after `from` at which the mode is `m`.
    fn first(&self, m: f64, from: f64) -> f64 {
        let k = (0..self.t.len())
            .find(|&k| self.t[k] > from && self.cols[3][k] == m)
            .unwrap_or_else(|| panic!("mode {m} never reached after {from}"));
        self.t[k]
    }

    /// The clutch-closed time at the output point `t` (on the grid).
    fn on(&self, t: f64) -> f64 {
        let k = self
            .t
            .iter()
            .position(|&s| (s - t).abs() < 1e-9)
            .expect("an output point");
        self.cols[8][k]
    }
}

/// Asserts the clutch-closed time at `t`: the switching instants to the
/// event tolerance (1e-6 of the step, 1e-8 s; asserted to 1e-7 s).
fn assert_on(r: &Run, t: f64, want: f64) {
    let got = r.on(t);
    assert!(
        (got - want).abs() < 1e-7,
        "clutch closed for {got} s by {t} s, want {want}"
    );
}

fn constant(c: &mut Circuit, name: &str, node: &str, value: f64) {
    c.add(Constant::new(name, value).unwrap(), &[node]).unwrap();
}

/// A ramp of t_dem up from 0 to 2000 N·m over 10 s and back over the next
/// 10 s, at w = 100 rad/s and the SOC on its target (no levelling). The
/// demand t_dem·w crosses p_on = 60.5 kW at t = 60.5e3/(100·200) =
/// 3.025 s and p_off = 30.3 kW on the way down where t_dem = 303 N·m,
/// t = 10 + (2000 − 303)/200 = 18.485 s: the engine runs between the two
/// (hysteresis), both located to the event tolerance (1e-6 of the step,
/// 1e-8 s; asserted to 1e-7 s). Through the run t_eng + t_mot = t_dem to
/// rounding (1e-9 N·m: algebraic outputs); the engine takes the demand up
/// to its t_eng_max = 1500 N·m and the motor the rest (assist).
#[test]
fn power_ramp_switches_at_the_hysteresis_crossings() {
    let mut c = Circuit::new();
    c.add(Ramp::new("Up", 0.0, 10.0, 0.0, 2000.0).unwrap(), &["up"])
        .unwrap();
    c.add(Ramp::new("Down", 10.0, 10.0, 0.0, -2000.0).unwrap(), &["down"])
        .unwrap();
    c.add(Sum::new("Td", 1.0, 1.0).unwrap(), &["up", "down", "td"]).unwrap();
    constant(&mut c, "W", "w", 100.0);
    constant(&mut c, "Soc", "soc", 0.6);
    let (r, stats) = run(c, ems(&[]), 20.0);
    let (t_on, t_off) = (60.5e3 / (100.0 * 200.0), 10.0 + (2000.0 - 303.0) / 200.0);
    assert_on(&r, 10.0, 10.0 - t_on);
    assert_on(&r, 20.0, t_off - t_on);
    let [td, _, _, mode, te, tm, cl, pd, _] = &r.cols[..] else {
        unreachable!()
    };
    for k in 0..r.t.len() {
        let t = r.t[k];
        assert!((pd[k] - td[k] * 100.0).abs() < 1e-6, "p_dem at {t}");
        assert!((te[k] + tm[k] - td[k]).abs() < 1e-9, "split sums to the demand at {t}");
        if t > t_on + 1e-6 && t < t_off - 1e-6 {
            assert_eq!((mode[k], cl[k]), (1.0, C_MAX), "engine mode at {t}");
            let want = td[k].min(1500.0);
            assert!((te[k] - want).abs() < 1e-9, "engine torque at {t}: {}", te[k]);
        } else if t < t_on - 1e-6 || t > t_off + 1e-6 {
            assert_eq!((mode[k], cl[k], te[k]), (0.0, 0.0, 0.0), "electric at {t}");
        }
    }
    assert!(stats.events >= 2, "two located switchings: {stats:?}");
}

/// A case of the split: extra parameters, inputs (t_dem, w, soc), wanted
/// (mode, t_eng, t_mot).
type Case<'a> = (&'a [(&'a str, f64)], [f64; 3], [f64; 3]);

/// The split at constant inputs (the operating point and a short run):
/// (extra parameters, t_dem, w, soc) → (mode, t_eng, t_mot), each from
/// the closed form in the comment. Exact to 1e-9 N·m (algebraic).
#[test]
fn torque_split_in_each_mode_against_the_closed_form() {
    let k = 300e3; // k_soc, W per unit SOC
    let cases: [Case; 12] = [
        // Engine, SOC 0.1 under target: t_lev = 300e3·0.1/150 = 200 N·m
        // of charging, t_eng = 600, the motor generates −200.
        (
            &[("k_soc", k), ("p_on", 20e3), ("p_off", 10e3)],
            [400.0, 150.0, 0.5],
            [1.0, 600.0, -200.0],
        ),
        // SOC 0.1 over: t_lev = −200, t_eng = 200, the motor assists 200.
        (
            &[("k_soc", k), ("p_on", 20e3), ("p_off", 10e3)],
            [400.0, 150.0, 0.7],
            [1.0, 200.0, 200.0],
        ),
        // t_lev = 300e3·0.2/150 = 400 is beyond a 300 N·m motor: held at
        // what it can absorb, t_eng = 700, t_mot = −300.
        (
            &[
                ("k_soc", k),
                ("t_mot_max", 300.0),
                ("soc_min", 0.3),
                ("p_on", 20e3),
                ("p_off", 10e3),
            ],
            [400.0, 150.0, 0.4],
            [1.0, 700.0, -300.0],
        ),
        // Engine limit p_eng_max/w = 150e3/200 = 750 < 1500: the motor
        // assists 1200 − 750 = 450.
        (&[("p_eng_max", 150e3)], [1200.0, 200.0, 0.6], [1.0, 750.0, 450.0]),
        // Both at their limits: motor p_mot_max/w = 100e3/200 = 500; the
        // demand 1500 is not met (750 + 500).
        (
            &[("p_eng_max", 150e3), ("p_mot_max", 100e3)],
            [1500.0, 200.0, 0.6],
            [1.0, 750.0, 500.0],
        ),
        // Electric launch: w = 40 < w_launch = 50; the motor alone, within
        // its 1000 N·m.
        (
            &[("p_on", 20e3), ("p_off", 10e3)],
            [1200.0, 40.0, 0.6],
            [0.0, 0.0, 1000.0],
        ),
        // Electric below p_on at speed: 500·100 = 50 kW < 60.5 kW.
        (&[], [500.0, 100.0, 0.6], [0.0, 0.0, 500.0]),
        // Braking: regeneration within p_mot_max/w = 100e3/200 = 500.
        (&[("p_mot_max", 100e3)], [-800.0, 200.0, 0.6], [2.0, 0.0, -500.0]),
        // Braking within the motor's torque: all regenerated.
        (&[], [-300.0, 200.0, 0.6], [2.0, 0.0, -300.0]),
        // The assist's SOC taper (soc_assist = 0.6 to none at soc_min =
        // 0.4), the engine at p_eng_max/w = 750 as above: at SOC 0.45 the
        // assist is (0.45 − 0.4)/(0.6 − 0.4) = 0.25 of 1000 N·m, 250; the
        // demand is unmet.
        (
            &[("p_eng_max", 150e3), ("soc_assist", 0.6)],
            [1200.0, 200.0, 0.45],
            [1.0, 750.0, 250.0],
        ),
        // Above soc_assist the full assist, 450 as without the taper.
        (
            &[("p_eng_max", 150e3), ("soc_assist", 0.6)],
            [1200.0, 200.0, 0.7],
            [1.0, 750.0, 450.0],
        ),
        // Below soc_min (the engine on by the SOC guard): no assist.
        (
            &[("p_eng_max", 150e3), ("soc_assist", 0.6)],
            [1200.0, 200.0, 0.35],
            [1.0, 750.0, 0.0],
        ),
    ];
    for (extra, [td, w, soc], [m, te, tm]) in cases {
        let mut c = Circuit::new();
        constant(&mut c, "Td", "td", td);
        constant(&mut c, "W", "w", w);
        constant(&mut c, "Soc", "soc", soc);
        let (r, _, warned) = run_warned(c, ems(extra), 0.05);
        // Only the case whose demand exceeds both limits says so (the
        // braking beyond the motor is the friction brake's).
        let unmet = td > 0.0 && (te + tm) < td;
        assert_eq!(
            warned.iter().any(|m| m.contains("traction demand exceeded")),
            unmet,
            "{extra:?} at ({td}, {w}, {soc}): {warned:?}"
        );
        for k in 0..r.t.len() {
            let got = [r.cols[3][k], r.cols[4][k], r.cols[5][k]];
            assert!(
                got[0] == m && (got[1] - te).abs() < 1e-9 && (got[2] - tm).abs() < 1e-9,
                "{extra:?} at ({td}, {w}, {soc}), t = {}: got {got:?}, want {:?}",
                r.t[k],
                [m, te, tm]
            );
            let want_clutch = if m == 1.0 { C_MAX } else { 0.0 };
            assert_eq!(r.cols[6][k], want_clutch, "clutch");
        }
    }
}

/// SOC guards. Below soc_min = 0.4 the engine runs at a demand below p_on
/// (200·100 = 20 kW) and charges: t_lev = 300e3·(0.6 − 0.35)/100 = 750,
/// t_eng = 950, t_mot = −750; but not below w_launch (w = 45: electric,
/// the clutch cannot couple an engine under its idle). Above soc_max the
/// engine never charges: at SOC 0.85 the levelling is −300e3·0.25/100 =
/// −750, so of 1000 N·m the engine gives 250 and the motor assists 750
/// (never generating).
#[test]
fn soc_guards() {
    let cases: [([f64; 3], [f64; 3]); 3] = [
        ([200.0, 100.0, 0.35], [1.0, 950.0, -750.0]),
        ([200.0, 45.0, 0.35], [0.0, 0.0, 200.0]),
        ([1000.0, 100.0, 0.85], [1.0, 250.0, 750.0]),
    ];
    for ([td, w, soc], want) in cases {
        let mut c = Circuit::new();
        constant(&mut c, "Td", "td", td);
        constant(&mut c, "W", "w", w);
        constant(&mut c, "Soc", "soc", soc);
        let (r, _) = run(c, ems(&[("k_soc", 300e3)]), 0.05);
        let last = r.t.len() - 1;
        let got = [r.cols[3][last], r.cols[4][last], r.cols[5][last]];
        for j in 0..3 {
            // Algebraic outputs: exact to rounding.
            assert!(
                (got[j] - want[j]).abs() < 1e-9,
                "({td}, {w}, {soc}): {got:?}, want {want:?}"
            );
        }
    }
    // The SOC falling through soc_min at a light load starts the engine
    // where it crosses: SOC 0.45 − 0.01·t reaches 0.4 at t = 5 s… offset
    // to 0.4537 so that the crossing, 5.37 s, lies between grid points.
    let mut c = Circuit::new();
    constant(&mut c, "Td", "td", 200.0);
    constant(&mut c, "W", "w", 100.0);
    c.add(Ramp::new("Soc", 0.0, 10.0, 0.4537, -0.1).unwrap(), &["soc"])
        .unwrap();
    let (r, _) = run(c, ems(&[]), 8.0);
    assert_on(&r, 8.0, 8.0 - 5.37);
}

/// Speed hysteresis: at t_dem = 500 N·m, w ramps 0 → 200 rad/s over 10 s
/// and back. With p_on = 20 kW the power allows the engine from w = 40
/// rad/s; w_launch = 80.5 rad/s holds it
/// off until t = 80.5/20 = 4.025 s. On the way down it stays coupled to
/// w_off = 70.3 rad/s (p = 35 kW > p_off = 10 kW), so off at t = 10 +
/// (200 − 70.3)/20 = 16.485 s.
#[test]
fn launch_speed_and_declutch_speed() {
    let mut c = Circuit::new();
    c.add(Ramp::new("Up", 0.0, 10.0, 0.0, 200.0).unwrap(), &["up"]).unwrap();
    c.add(Ramp::new("Down", 10.0, 10.0, 0.0, -200.0).unwrap(), &["down"])
        .unwrap();
    c.add(Sum::new("W", 1.0, 1.0).unwrap(), &["up", "down", "w"]).unwrap();
    constant(&mut c, "Td", "td", 500.0);
    constant(&mut c, "Soc", "soc", 0.6);
    let e = ems(&[("w_launch", 80.5), ("w_off", 70.3), ("p_on", 20e3), ("p_off", 10e3)]);
    let (r, _) = run(c, e, 20.0);
    assert_on(&r, 10.0, 10.0 - 4.025);
    assert_on(&r, 20.0, 16.485 - 4.025);
}

/// Dwell: t_dem ramps 0 → 800 N·m over [0.95, 1.05] s at 80 rad/s,
/// crossing p_on = 60.5 kW at t₁ = 0.95 + 0.1·60.5/64 s (engine on), falls
/// back to 0 over [1.5, 1.6], rises to 800 again over [3.0, 3.1]. With
/// t_dwell = 1.705 s the engine stays on to t₁ + 1.705, then, stopped, may
/// not start again before t₁ + 3.41 although the demand is back at 3.1 s.
/// A braking demand is not held: t_dem falls to −100 over [5.0, 5.1],
/// crossing 0 at 5.0 + 0.1·800/900 s, and the engine stops there.
#[test]
fn minimum_dwell_between_engine_start_and_stop() {
    let mut c = Circuit::new();
    let ramps = [(0.95, 800.0), (1.5, -800.0), (3.0, 800.0), (5.0, -900.0)];
    for (k, (t0, a)) in ramps.iter().enumerate() {
        c.add(
            Ramp::new(&format!("S{k}"), *t0, 0.1, 0.0, *a).unwrap(),
            &[&format!("s{k}")],
        )
        .unwrap();
    }
    c.add(Sum::new("A", 1.0, 1.0).unwrap(), &["s0", "s1", "a"]).unwrap();
    c.add(Sum::new("B", 1.0, 1.0).unwrap(), &["s2", "s3", "b"]).unwrap();
    c.add(Sum::new("Td", 1.0, 1.0).unwrap(), &["a", "b", "td"]).unwrap();
    constant(&mut c, "W", "w", 80.0);
    constant(&mut c, "Soc", "soc", 0.6);
    let (r, _) = run(c, ems(&[("t_dwell", 1.705)]), 6.0);
    let t1 = 0.95 + 0.1 * 60.5 / 64.0;
    let t_brake = 5.0 + 0.1 * 800.0 / 900.0;
    assert_on(&r, 2.9, 1.705);
    assert_on(&r, 4.9, 1.705 + (4.9 - (t1 + 3.41)));
    assert_on(&r, 6.0, 1.705 + (t_brake - (t1 + 3.41)));
    // On the grid: braking from the first point after the crossing.
    assert!((r.first(2.0, 0.0) - 5.09).abs() < 1e-9, "braking at once");
    // While held on without demand the engine gives nothing (levelling
    // off at the target) and the clutch stays closed.
    for k in 0..r.t.len() {
        let t = r.t[k];
        if t > 1.6 && t < 2.7 {
            assert_eq!(
                (r.cols[3][k], r.cols[4][k], r.cols[6][k]),
                (1.0, 0.0, C_MAX),
                "held at {t}"
            );
        }
        if t > 3.1 && t < 4.4 {
            assert_eq!(
                (r.cols[3][k], r.cols[5][k]),
                (0.0, 800.0),
                "electric while held off at {t}"
            );
        }
    }
}

/// Closed loop: the block drives a free shaft (J = 50 kg·m², from rest)
/// through torque actuators and reads its speed back, so w is a solved
/// unknown. With t_dem = 500 N·m and the split summing to the demand in
/// every mode, ω = 500·t/50 = 10·t exactly (trapezoidal rule on a
/// constant torque: to 1e-9 rad/s), whatever the levelling (SOC 0.55,
/// k_soc = 200 kW: t_lev = 10e3/ω). The engine couples where ω crosses
/// w_launch = 80.5 rad/s (the demand 500·ω passed p_on = 20 kW at 40
/// rad/s), t = 8.05 s: clutch closed 12 − 8.05 s by 12 s. At 12 s,
/// t_eng = 500 + 10e3/120.
#[test]
fn closed_loop_on_a_free_shaft() {
    use rcfsim::lib::rotational::Inertia;
    use rcfsim::lib::signals::Transducer;
    let mut c = Circuit::new();
    constant(&mut c, "Td", "td", 500.0);
    constant(&mut c, "Soc", "soc", 0.55);
    let e = ems(&[("w_launch", 80.5), ("p_on", 20e3), ("p_off", 10e3), ("k_soc", 200e3)]);
    c.add(e, &["td", "w", "soc", "te", "tm", "cl"]).unwrap();
    c.add(Integrator::new("On", 1.0 / C_MAX, 0.0).unwrap(), &["cl", "on"])
        .unwrap();
    for (name, u) in [("Te", "te"), ("Tm", "tm")] {
        c.add(
            Transducer::new(name, Transducer::TORQUE_ACTUATOR, 1.0).unwrap(),
            &[u, "0", "shaft"],
        )
        .unwrap();
    }
    c.add(Inertia::new("J", 50.0, Some(0.0)).unwrap(), &["shaft"]).unwrap();
    c.add(
        Transducer::new("Ws", Transducer::SPEED_SENSOR, 1.0).unwrap(),
        &["shaft", "w"],
    )
    .unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let names = ["v(w)", "v(on)", "v(te)", "v(tm)"];
    let cols: Vec<_> = names.iter().map(|n| sim.column(n).unwrap()).collect();
    let mut s = MemorySink::default();
    sim.tran(&TranSpec::fixed(H, 12.0).uic(), &cols, &mut s).unwrap();
    let [w, on, te, tm] = names.map(|n| s.column(n).unwrap());
    for k in 0..s.time.len() {
        let t = s.time[k];
        assert!((w[k] - 10.0 * t).abs() < 1e-9, "speed at {t}: {}", w[k]);
        assert!((te[k] + tm[k] - 500.0).abs() < 1e-9, "split at {t}");
    }
    let last = s.time.len() - 1;
    assert!(
        (on[last] - (12.0 - 8.05)).abs() < 1e-7,
        "clutch closed for {} s",
        on[last]
    );
    let want = 500.0 + 200e3 * 0.05 / 120.0;
    assert!((te[last] - want).abs() < 1e-9, "t_eng {} want {want}", te[last]);
}

//! Tests of the thermistor example (`examples/thermistor.rs`), a component
//! written outside the core crates against the public API only.

#[path = "../examples/thermistor.rs"]
#[allow(dead_code)]
mod thermistor;

use rcfsim::core::component::Component;
use rcfsim::core::sim::{Options, TranSpec};
use rcfsim::ColumnByName;
use thermistor::{Demo, Thermistor, COLUMNS};

/// Step and length of the transient used by the tests: the thermal time
/// constant lies between 9 s (hot) and 37 s (cold), so 300 s is more than
/// 8 of the slowest time constants.
const H: f64 = 0.05;
const STOP: f64 = 300.0;

fn temperatures(demo: &Demo, opts: Options) -> (Vec<f64>, Vec<f64>) {
    let out = demo.run(opts, &TranSpec::fixed(H, STOP)).expect("transient runs");
    (out.time.clone(), out.column(COLUMNS[0]).expect("temperature column"))
}

/// Reference solution, independent of the simulator: the circuit reduces
/// to one ODE for the body temperature (the divider is algebraic),
/// `Cth·dT/dt = P(T) − Gth·(T − Tamb)`, integrated from `Tamb` by classical
/// RK4 at `out_step / sub`. Returns `T` at `k·out_step`, `k = 0..n`.
fn rk4_reference(demo: &Demo, out_step: f64, sub: usize, n: usize) -> Vec<f64> {
    let th = demo.th;
    let rate = |t: f64| (demo.dissipation(t).0 - th.gth * (t - th.tamb)) / th.cth;
    let dt = out_step / sub as f64;
    let mut t = th.tamb;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        if k > 0 {
            for _ in 0..sub {
                let k1 = rate(t);
                let k2 = rate(t + 0.5 * dt * k1);
                let k3 = rate(t + 0.5 * dt * k2);
                let k4 = rate(t + dt * k3);
                t += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
        }
        out.push(t);
    }
    out
}

/// Largest absolute difference.
fn max_deviation(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn steady_state_matches_power_balance() {
    let demo = Demo::DEFAULT;
    let t_ss = demo.steady_state_temperature();
    // The root really is a root (bisection to adjacent floats).
    let (p, _) = demo.dissipation(t_ss);
    assert!((p - demo.th.gth * (t_ss - demo.th.tamb)).abs() < 1e-12);

    let (_, temp) = temperatures(&demo, Options::default());
    let t_sim = *temp.last().unwrap();
    println!(
        "simulated {t_sim} K, analytic {t_ss} K, difference {:e} K",
        t_sim - t_ss
    );
    // Tolerance 1e-6 K. The steady state of the discretised equations is
    // the root of the same power balance whatever the step, so the only
    // differences are (a) the transient not yet decayed: the rise of ≈ 43 K
    // decays near the end with the hot time constant ≈ 9 s, and 300 s leaves
    // far less than 1e-9 K; (b) the Newton error of the last step, which
    // starts from the previous, already converged point and converges
    // quadratically (well below 1e-9 K); (c) the bisection, exact to a few
    // ulps. 1e-6 K (3e-9 relative) leaves ample margin and is the
    // thermal across abstol of the Newton test.
    assert!(
        (t_sim - t_ss).abs() < 1e-6,
        "simulated steady state {t_sim} K vs analytic {t_ss} K"
    );
    // And it heated substantially: the test is not trivially satisfied.
    assert!(t_ss - demo.th.tamb > 40.0);
}

#[test]
fn short_time_response_is_the_linearised_exponential() {
    // For a small rise ΔT = T − Tamb the heat balance is linear:
    //   Cth·dΔT/dt = P0 − λ·ΔT,  λ = Gth − dP/dT at Tamb,
    //   ΔT(t) = (P0/λ)·(1 − exp(−λ·t/Cth)).
    let demo = Demo::DEFAULT;
    let th = demo.th;
    let (p0, dp0) = demo.dissipation(th.tamb);
    let lambda = th.gth - dp0;
    let rise = |t: f64| p0 / lambda * (1.0 - (-lambda * t / th.cth).exp());

    let (time, temp) = temperatures(&demo, Options::default());
    assert_eq!(temp[0], th.tamb, "UIC starts at ambient");
    let mut checked = 0;
    let mut worst = 0.0f64;
    for (&t, &temp) in time.iter().zip(&temp) {
        if t > 0.0 && t <= 1.0 + 1e-9 {
            let (sim, lin) = (temp - th.tamb, rise(t));
            // Tolerance: 1e-4 of the rise plus 2e-4 K. Up to 1 s
            // (< 0.03 of the cold time constant, ΔT ≤ 2.5 K of the 43 K) the
            // quadratic term of the power balance that the linearisation
            // drops changes ΔT by ≈ 3e-6 relative (the linearised exponential
            // against an RK4 integration of the full heat balance: 3.4e-6 at
            // 1 s). The simulator's own error is that of its backward-Euler
            // first step, h²/2·|T''| ≈ 9e-5 K at h = 50 ms (|T''| ≈
            // λ·P0/Cth² ≈ 0.07 K/s²), carried on by the trapezoidal steps;
            // observed 8.6e-5 K.
            let tol = 1e-4 * lin + 2e-4;
            assert!(
                (sim - lin).abs() < tol,
                "t = {t} s: simulated rise {sim} K, linearised {lin} K"
            );
            worst = worst.max((sim - lin).abs());
            checked += 1;
        }
    }
    println!("largest deviation from the linearised exponential up to 1 s: {worst:e} K");
    assert_eq!(checked, 20);
}

#[test]
fn trajectory_matches_scalar_ode() {
    // Compare the whole trajectory with the scalar ODE integrated by RK4
    // at a step 50× finer than the simulator's.
    let demo = Demo::DEFAULT;
    let reference = rk4_reference(&demo, H, 50, 6001);
    for (method, tol) in [
        // Tolerances from the methods' global errors at h = 50 ms (the RK4
        // reference at 1 ms is exact to far better than 1e-8 K):
        // - trapezoidal: the first step is backward Euler, h²/2·|T''(0)| ≈
        //   9e-5 K with |T''(0)| ≈ 0.07 K/s², carried on; the second-order
        //   steps add ≈ h²/12·max|T'''|·τ ≈ 2e-5 K (max|T'''| ≈ 5e-3 K/s³,
        //   τ ≈ 10–20 s). Observed ≈ 9e-5 K; tolerance 1e-3 K.
        // - Gear-2: the same with the error constant 2/9 instead of 1/12.
        //   Observed ≈ 1.3e-4 K; tolerance 1e-3 K.
        // - backward Euler: first order, ≈ h/2·max|T''|·τ ≈ 2.5e-2 K
        //   (max|T''| ≈ 0.1 K/s²). Observed ≈ 2.4e-2 K; tolerance 5e-2 K.
        // Newton (reltol 1e-3, but quadratic and started from the previous
        // point) adds far less than these.
        (rcfsim::core::integrate::Method::Trapezoidal, 1e-3),
        (rcfsim::core::integrate::Method::Gear2, 1e-3),
        (rcfsim::core::integrate::Method::BackwardEuler, 5e-2),
    ] {
        let opts = Options {
            method,
            ..Options::default()
        };
        let (_, temp) = temperatures(&demo, opts);
        let worst = max_deviation(&temp, &reference);
        println!("{method}: largest deviation from RK4 {worst:e} K");
        assert!(worst < tol, "{method}: deviation {worst} K from the scalar ODE");
    }
}

#[test]
fn parameters_are_checked_against_the_descriptor() {
    let mut p = Demo::DEFAULT.th;
    let th = Thermistor::new("TH1", p).unwrap();
    assert_eq!(th.descriptor().type_name, "ntc_thermistor");
    assert!((th.resistance(thermistor::T25) - 1e4).abs() < 1e-9);
    assert!(!th.is_linear());
    p.cth = 0.0;
    let e = Thermistor::new("TH1", p).unwrap_err().to_string();
    assert!(e.contains("cth") && e.contains("positive"), "{e}");
}

#[test]
fn example_demo_runs() {
    thermistor::demo().expect("the example passes its own check");
}

/// The user's component from a netlist, through the command line's library
/// entry point over the extended registry: the final temperature of
/// `examples/thermistor.cir` is the root of the steady-state power balance
/// (closed form of the divider, bisection), within 1e-6 K — the same bound
/// the Rust demonstration meets (300 s is over 30 hot time constants).
#[test]
fn netlist_runs_through_the_cli_with_the_registered_component() {
    let dir = std::env::temp_dir().join(format!("rcfsim-thermistor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("th.csv");
    let deck = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/thermistor.cir");
    let code = rcfsim::cli::run_args(
        &thermistor::registry(),
        ["rcfsim", "run", deck, "-o", out.to_str().unwrap(), "--quiet"],
    );
    assert_eq!(code, std::process::ExitCode::SUCCESS);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, ["time", "th1.temperature", "th1.r", "th1.i", "v(mid)"]);
    let last: Vec<f64> = lines.last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(last[0], 300.0);
    let t_ss = Demo::DEFAULT.steady_state_temperature();
    assert!((last[1] - t_ss).abs() < 1e-6, "{} K vs {t_ss} K", last[1]);
    // The built-in registry does not know the type: a located error, exit 2.
    let code = rcfsim::cli::run_args(
        &rcfsim::lib::Registry::builtin(),
        ["rcfsim", "run", deck, "-o", out.to_str().unwrap(), "--quiet"],
    );
    assert_eq!(code, std::process::ExitCode::from(2));
    // The catalogue lists it, from its descriptor.
    let shown = rcfsim::catalogue::show(&thermistor::registry(), "ntc_thermistor").unwrap();
    assert!(shown.contains("r25") && shown.contains("temperature"), "{shown}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn operating_point_is_the_steady_state_and_newton_converges_quadratically() {
    let demo = Demo::DEFAULT;
    let t_ss = demo.steady_state_temperature();
    let mut sim = demo.build(Options::default()).unwrap();
    let col = sim.column("th1.temperature").unwrap();

    // DC: every derivative is zero, so the operating point solves the power
    // balance directly, from the all-zero start (T = 0 K is limited to the
    // initial temperature by the component).
    sim.op().unwrap();
    let t_op = sim.probe(&col);
    let dc_iterations = sim.stats().newton_iterations;
    println!("operating point {t_op} K in {dc_iterations} Newton iterations");
    // Tolerance 1e-6 K: gmin (1e-12 S on every across unknown during the
    // operating point, the temperature included) shifts the root by about
    // gmin·T/(Gth − dP/dT) ≈ 1e-12·341/1.7e-3 ≈ 2e-7 K.
    assert!((t_op - t_ss).abs() < 1e-6, "operating point {t_op} K vs {t_ss} K");
    assert!(
        dc_iterations < 20,
        "{dc_iterations} Newton iterations for the operating point"
    );

    // Transient from cold, with the Newton tolerance tightened to the
    // absolute tolerances (1e-6 K, 1e-6 V, 1e-12 A): with the exact
    // Jacobian Newton converges quadratically, so even then a step takes
    // two iterations (one update, one confirmation) or three; a Jacobian
    // missing a term (∂i/∂T, ∂P/∂T) converges linearly and needs many more.
    let opts = Options {
        reltol: 1e-12,
        ..Options::default()
    };
    sim.set_options(opts);
    let mut sink = rcfsim::core::record::NullSink;
    let stats = sim.tran(&TranSpec::fixed(H, STOP).uic(), &[col], &mut sink).unwrap();
    let per_step = stats.newton_iterations as f64 / stats.accepted as f64;
    println!("{} steps, {per_step:.3} Newton iterations per step", stats.accepted);
    assert_eq!(stats.rejected_newton, 0);
    assert!(per_step <= 3.0, "{per_step} Newton iterations per step");
}

#[test]
fn adaptive_stepping_follows_the_heat_content() {
    // The automatic truncation-error control of the heat-content state
    // steers the step: short while the body heats, long near steady state.
    let demo = Demo::DEFAULT;
    let t_ss = demo.steady_state_temperature();
    // Outputs every second (interpolated between steps) against RK4.
    let reference = rk4_reference(&demo, 1.0, 1000, 301);
    for reltol in [1e-3, 1e-5] {
        let mut sim = demo
            .build(Options {
                reltol,
                ..Options::default()
            })
            .unwrap();
        let col = sim.column("th1.temperature").unwrap();
        let mut sink = rcfsim::core::record::MemorySink::default();
        let stats = sim
            .tran(&TranSpec::adaptive(1.0, STOP, 20.0).uic(), &[col], &mut sink)
            .unwrap();
        let temp = sink.column("th1.temperature").unwrap();
        let worst = max_deviation(&temp, &reference);
        println!(
            "adaptive, reltol {reltol:e}: {} steps ({} rejected), step {:e}..{:e} s, \
             largest deviation from RK4 {worst:e} K",
            stats.accepted, stats.rejected_lte, stats.min_step, stats.max_step
        );
        // The state is the heat content Cth·T measured from 0 K, and the
        // truncation-error test allows a local error of reltol·|q| + abstol
        // per step, i.e. reltol·T + 1 mK of temperature (0.34 K at the
        // default reltol 1e-3; 4.4 mK at 1e-5). The global error adds up
        // the local errors of the few steps a time constant spans (damped
        // by the decay), observed 1× (1e-3) and 2.6× (1e-5) that bound;
        // tolerance 5×, interpolation of the outputs between steps included.
        let tol = 5.0 * (reltol * t_ss + 1e-3);
        assert!(worst < tol, "reltol {reltol}: deviation {worst} K, tolerance {tol} K");
        // Same steady state as the fixed-step run (see
        // `steady_state_matches_power_balance` for the tolerance).
        assert!((temp.last().unwrap() - t_ss).abs() < 1e-6);
        assert!(stats.accepted < 2000, "{} steps", stats.accepted);
        assert!(stats.max_step > 10.0 * stats.min_step);
    }
}

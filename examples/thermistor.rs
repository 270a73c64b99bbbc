//! # A self-heating NTC thermistor, written outside the core crates
//!
//! This example shows how to add a component to rcfsim using nothing but
//! the public API of [`rcfsim::core`]. `docs/adding-a-component.md` walks
//! through it step by step.
//!
//! The thermistor is a nonlinear resistor whose resistance depends on its
//! own temperature `T`:
//!
//! ```text
//! R(T) = R25 · exp(B · (1/T − 1/298.15 K))
//! ```
//!
//! and `T` is a state of the component: the body (heat capacity `Cth`) is
//! heated by the electrical dissipation `v²/R(T)` and cools through a
//! thermal conductance `Gth` to the ambient temperature `Tamb`:
//!
//! ```text
//! Cth · dT/dt = v²/R(T) − Gth · (T − Tamb)
//! ```
//!
//! In resistive companion form the component has two electrical terminals
//! (`p`, `n`), one internal unknown (its temperature, an across variable of
//! the thermal domain) and one integrated state (its heat content `Cth·T`,
//! a linear function of that unknown).
//!
//! The type is registered in a [`Registry`] beside the built-in library
//! ([`registry`]), which gives it to netlists as an `A` element
//! (`ATH1 mid 0 ntc_thermistor r25=10k b=3950 …`), to `rcfsim components`
//! and to the whole command line, through [`rcfsim::cli::main_with`].
//!
//! - `cargo run --example thermistor -- run examples/thermistor.cir` runs
//!   that netlist with the `rcfsim` command line (any `rcfsim` command
//!   works: `-- components ntc_thermistor`);
//! - `cargo run --example thermistor` (no arguments) builds the same
//!   circuit in Rust, a DC source driving the thermistor through a series
//!   resistor from cold (ambient, UIC), runs it to thermal steady state and
//!   compares the final temperature with the root of the steady-state
//!   power balance found by bisection.

use rcfsim::core::component::{
    Component, Descriptor, FromParams, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim::core::domain::{Domain, Nature};
use rcfsim::core::error::{BuildError, ComponentError};
use rcfsim::core::integrate::StateId;
use rcfsim::core::matrix::{Slot, Unknown};
use rcfsim::core::param::{check_param, Constraint, ParamDefault, ParamSpec, ParamValues};
use rcfsim::core::record::MemorySink;
use rcfsim::core::sim::{Options, Simulator, TranSpec};
use rcfsim::core::stamp::{linearized_row, Conductance};
use rcfsim::core::Circuit;
use rcfsim::lib::electrical::basic::Resistor;
use rcfsim::lib::electrical::sources::VoltageSource;
use rcfsim::lib::Registry;
use rcfsim::ColumnByName;
use std::process::ExitCode;

/// Reference temperature of `R25` (25 °C), K.
pub const T25: f64 = 298.15;

/// Newton limiting: the temperature at which the component linearises may
/// move by at most this much per Newton iteration (K).
const DT_MAX: f64 = 50.0;

/// Newton limiting: an iterate below this temperature (K) is not physical
/// (the solver starts from all-zero unknowns) and is replaced by the last
/// linearisation temperature.
const T_MIN: f64 = 100.0;

/// Parameters of the thermistor, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermistorParams {
    /// Resistance at 298.15 K (Ω).
    pub r25: f64,
    /// B constant (K).
    pub b: f64,
    /// Heat capacity of the body (J/K).
    pub cth: f64,
    /// Thermal conductance from the body to ambient (W/K).
    pub gth: f64,
    /// Ambient temperature (K).
    pub tamb: f64,
}

/// What the type is, said once: the registry, the netlist's parameter
/// checks and `rcfsim components` all read it.
const DESCRIPTOR: Descriptor = Descriptor {
    type_name: "ntc_thermistor",
    letter: None,
    doc: "self-heating NTC thermistor: R(T) = r25·exp(b·(1/T − 1/298.15 K)), \
          cth·dT/dt = v²/R − gth·(T − tamb)",
    // Two electrical pins.
    terminals: &[
        TerminalDecl::new("p", Domain::Electrical),
        TerminalDecl::new("n", Domain::Electrical),
    ],
    // One internal unknown: the body temperature. Its nature (thermal
    // across) selects the Newton tolerance (1e-6 K absolute, see `domain.rs`).
    internals: &[InternalDecl::new("temp", Nature::across(Domain::Thermal))],
    // The constraints are the one validation of a value, from a netlist
    // line or from `Thermistor::new`.
    params: &[
        ParamSpec::new("r25", "Ohm", ParamDefault::Required, "resistance at 298.15 K").constraint(Constraint::Positive),
        ParamSpec::new("b", "K", ParamDefault::Required, "B constant").constraint(Constraint::Positive),
        ParamSpec::new("cth", "J/K", ParamDefault::Required, "heat capacity of the body")
            .constraint(Constraint::Positive),
        ParamSpec::new("gth", "W/K", ParamDefault::Required, "thermal conductance to ambient")
            .constraint(Constraint::Positive),
        ParamSpec::new("tamb", "K", ParamDefault::Value(T25), "ambient temperature").constraint(Constraint::Positive),
        ParamSpec::new(
            "t0",
            "K",
            ParamDefault::Unset,
            "temperature at the start of a UIC transient (default: tamb)",
        )
        .constraint(Constraint::Positive),
    ],
    // Named outputs, reachable as `th1.i`, `th1.r`, `th1.temperature`.
    quantities: &[
        QuantityDecl::new("i", "A", "current from p through the thermistor to n"),
        QuantityDecl::new("r", "Ohm", "resistance R(T) at the present temperature"),
        QuantityDecl::new("temperature", "K", "body temperature T"),
    ],
};

/// What `setup` reserves, handed to `load` and the outputs.
#[derive(Debug, Clone, Copy)]
pub struct Wiring {
    /// The p–n conductance entries (p,p), (p,n), (n,p), (n,n).
    el: Conductance,
    /// The temperature unknown.
    temp: Unknown,
    /// (p,T), (n,T), (T,p), (T,n), (T,T).
    slots: [Slot; 5],
    /// Heat content `Cth·T` (J).
    heat: StateId,
}

/// An NTC thermistor with self-heating.
#[derive(Debug, Clone)]
pub struct Thermistor {
    name: String,
    p: ThermistorParams,
    /// Temperature at the start of a UIC transient (K).
    t_init: f64,
    /// Temperature of the last linearisation (for Newton limiting).
    t_last: f64,
}

impl Thermistor {
    /// A thermistor; it starts (with UIC) at the ambient temperature.
    pub fn new(name: &str, p: ThermistorParams) -> Result<Self, BuildError> {
        let check = |param: &str, v: f64| check_param(DESCRIPTOR.params, name, param, v);
        check("r25", p.r25)?;
        check("b", p.b)?;
        check("cth", p.cth)?;
        check("gth", p.gth)?;
        check("tamb", p.tamb)?;
        Ok(Thermistor {
            name: name.into(),
            p,
            t_init: p.tamb,
            t_last: p.tamb,
        })
    }

    /// Start a UIC transient at temperature `t` (K) instead of ambient.
    pub fn with_initial_temperature(mut self, t: f64) -> Self {
        self.t_init = t;
        self.t_last = t;
        self
    }

    /// Conductance `1/R(T)` and its derivative `d(1/R)/dT`.
    fn conductance(&self, t: f64) -> (f64, f64) {
        let g = (-self.p.b * (1.0 / t - 1.0 / T25)).exp() / self.p.r25;
        (g, g * self.p.b / (t * t))
    }

    /// `R(T)` (Ω).
    pub fn resistance(&self, t: f64) -> f64 {
        1.0 / self.conductance(t).0
    }

    /// Newton limiting of the temperature iterate (like SPICE's `pnjlim` for
    /// a junction voltage): returns the temperature to linearise at and
    /// whether it differs from the iterate.
    fn limit(&self, t_new: f64) -> (f64, bool) {
        if !(t_new.is_finite() && t_new >= T_MIN) {
            return (self.t_last, true);
        }
        let d = t_new - self.t_last;
        if d.abs() > DT_MAX {
            (self.t_last + DT_MAX.copysign(d), true)
        } else {
            (t_new, false)
        }
    }

    /// Temperature of an accepted (or converged) solution: the heat content
    /// over `Cth`. Unlike the unknown itself, it is right at `t = 0` of a
    /// UIC transient too (where the unknowns are still zero).
    fn temperature(&self, w: &Wiring, v: &View<'_>) -> f64 {
        v.q(w.heat, 0) / self.p.cth
    }
}

/// From a netlist line's parameters (already checked against the table).
impl FromParams for Thermistor {
    const DESCRIPTOR: &'static Descriptor = &DESCRIPTOR;
    fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let params = ThermistorParams {
            r25: p.get("r25"),
            b: p.get("b"),
            cth: p.get("cth"),
            gth: p.get("gth"),
            tamb: p.get("tamb"),
        };
        let th = Thermistor::new(name, params)?;
        Ok(match p.opt("t0") {
            Some(t0) => th.with_initial_temperature(t0),
            None => th,
        })
    }
}

impl Component for Thermistor {
    type Wiring = Wiring;

    // 1. Declare: the descriptor says it all.
    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
    }
    fn name(&self) -> &str {
        &self.name
    }

    // 2. Wire: reserve every matrix entry `load` writes, and the state, and
    //    hand them back as the named fields of `Wiring`.
    fn setup(&self, s: &mut Setup<'_>) -> Result<Wiring, BuildError> {
        let (p, n, t) = (s.terminal(0), s.terminal(1), s.internal(0));
        let el = Conductance::reserve(s, p, n);
        let slots = [s.slot(p, t), s.slot(n, t), s.slot(t, p), s.slot(t, n), s.slot(t, t)];
        // The heat content q = Cth·T, with its absolute tolerance for the
        // truncation-error control (Cth × 1 mK). It is a fixed linear
        // combination of unknowns, so it is declared as a linear state: the
        // core recomputes it from each converged solution. (A state that is
        // a nonlinear function of the unknowns is declared with
        // `s.state(name, abstol)` instead.)
        let heat = s.linear_state("heat", self.p.cth * 1e-3, &[(t, self.p.cth)]);
        Ok(Wiring {
            el,
            temp: t,
            slots,
            heat,
        })
    }

    // 3. Load, every Newton iteration: linearise at the present iterate
    //    x0 = (v0, T0) and write G = ∂f/∂x, b = G·x0 − f(x0) for each row f.
    fn load(&mut self, w: &Wiring, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let th = self.p;

        // The expansion point.
        let v = w.el.across(l);
        let t = if l.mode() == Mode::InitUic {
            // Initial state of a UIC transient: the unknowns are all zero,
            // the state takes the component's own initial condition.
            self.t_init
        } else {
            let (t, limited) = self.limit(l.x(w.temp));
            if limited {
                l.not_converged();
            }
            t
        };
        self.t_last = t;

        // Integrate the heat content: q̇ = d(Cth·T)/dt by the step's
        // formula, and a0 = ∂q̇/∂q (0 in DC, where q̇ = 0).
        let (qdot, a0) = l.integrate(w.heat, th.cth * t);
        if l.mode() == Mode::InitUic {
            return Ok(());
        }

        let (g, dg_dt) = self.conductance(t);

        // Electrical rows. Current into p: i = g(T)·v, into n: −i.
        //   ∂i/∂v = g (the conductance stamp), ∂i/∂T = v·dg/dT.
        //   b_p = g·v0 + (∂i/∂T)·T0 − i0 = (∂i/∂T)·T0, b_n = −b_p.
        let i0 = g * v;
        let di_dt = v * dg_dt;
        w.el.stamp_linearized(l, i0, g, v);
        l.add_g(w.slots[0], di_dt);
        l.add_g(w.slots[1], -di_dt);
        l.add_b(w.el.a, di_dt * t);
        l.add_b(w.el.b, -di_dt * t);

        // Thermal row (the heat balance of the body, W):
        //   f = q̇ + Gth·(T − Tamb) − v²·g(T) = 0.
        let p0 = v * v * g;
        let dp_dv = 2.0 * v * g;
        let dp_dt = v * v * dg_dt;
        let f0 = qdot + th.gth * (t - th.tamb) - p0;
        let df_dt = a0 * th.cth + th.gth - dp_dt;
        // G = ∂f/∂x and b = Σ ∂f/∂x·x0 − f0 on the temperature's row.
        let (vp, vn) = (l.x(w.el.a), l.x(w.el.b));
        linearized_row(
            l,
            w.temp,
            f0,
            &[
                (w.slots[2], -dp_dv, vp),
                (w.slots[3], dp_dv, vn),
                (w.slots[4], df_dt, t),
            ],
        );
        Ok(())
    }

    // 4. Hooks: nothing discrete to commit, no events or breakpoints, so
    //    `HOOKS` keeps its default, `Hooks::NONE`.

    fn is_linear(&self) -> bool {
        false
    }

    fn quantity(&self, w: &Wiring, k: usize, v: &View<'_>) -> f64 {
        let t = self.temperature(w, v);
        let r = self.resistance(t);
        match k {
            0 => w.el.across_in(v) / r,
            1 => r,
            _ => t,
        }
    }

    /// The electrical power turned into heat. The heat content is not
    /// reported as stored energy: the energy ledger balances electrical
    /// energy, and for it the thermistor is a sink.
    fn dissipated_power(&self, w: &Wiring, v: &View<'_>) -> f64 {
        let u = w.el.across_in(v);
        u * u / self.resistance(self.temperature(w, v))
    }
}

/// The built-in library plus the thermistor: what a netlist, `rcfsim
/// components` and the whole command line see.
pub fn registry() -> Registry {
    let mut r = Registry::builtin();
    r.register::<Thermistor>("User components (examples/thermistor.rs)")
        .expect("'ntc_thermistor' is not a built-in type name");
    r
}

// ---------------------------------------------------------------------------
// The demonstration circuit: V1 (DC) — RS — TH1 — ground.

/// The circuit `V1 in 0 DC vs; RS in mid rs; TH1 mid 0`.
#[derive(Debug, Clone, Copy)]
pub struct Demo {
    /// Source voltage (V).
    pub vs: f64,
    /// Series resistance (Ω).
    pub rs: f64,
    /// The thermistor.
    pub th: ThermistorParams,
}

/// The output columns of [`Demo::run`].
pub const COLUMNS: [&str; 4] = ["th1.temperature", "th1.r", "th1.i", "v(mid)"];

impl Demo {
    /// A 10 kΩ, B = 3950 K bead (1.5 mW/K, 15 mJ/K) behind 2.2 kΩ from 24 V:
    /// it heats by about 43 K.
    pub const DEFAULT: Demo = Demo {
        vs: 24.0,
        rs: 2.2e3,
        th: ThermistorParams {
            r25: 10e3,
            b: 3950.0,
            cth: 15e-3,
            gth: 1.5e-3,
            tamb: T25,
        },
    };

    /// Build the circuit.
    pub fn build(&self, opts: Options) -> Result<Simulator, BuildError> {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("V1", self.vs)?, &["in", "0"])?;
        c.add(Resistor::new("RS", self.rs)?, &["in", "mid"])?;
        c.add(Thermistor::new("TH1", self.th)?, &["mid", "0"])?;
        c.build(opts)
    }

    /// Run a transient from the cold state (UIC: the thermistor starts at
    /// ambient) and record [`COLUMNS`].
    pub fn run(&self, opts: Options, spec: &TranSpec) -> Result<MemorySink, Box<dyn std::error::Error>> {
        let mut sim = self.build(opts)?;
        let cols = COLUMNS.iter().map(|c| sim.column(c)).collect::<Result<Vec<_>, _>>()?;
        let mut sink = MemorySink::default();
        sim.tran(&spec.clone().uic(), &cols, &mut sink)?;
        Ok(sink)
    }

    /// Power dissipated in the thermistor at body temperature `t` and its
    /// derivative `dP/dT`, from the voltage divider in closed form
    /// (independent of the simulator): `P = Vs²·R/(Rs + R)²`.
    pub fn dissipation(&self, t: f64) -> (f64, f64) {
        let th = &self.th;
        let r = th.r25 * (th.b * (1.0 / t - 1.0 / T25)).exp();
        let dr_dt = -r * th.b / (t * t);
        let s = self.rs + r;
        let p = self.vs * self.vs * r / (s * s);
        let dp_dr = self.vs * self.vs * (self.rs - r) / (s * s * s);
        (p, dp_dr * dr_dt)
    }

    /// The steady-state temperature: the root of
    /// `P(T) − Gth·(T − Tamb) = 0`, by bisection. It is bracketed by `Tamb`
    /// (where the balance is `P > 0`) and `Tamb + Vs²/(4·Rs·Gth)` (the
    /// divider never delivers more than `Vs²/(4·Rs)`).
    pub fn steady_state_temperature(&self) -> f64 {
        let th = &self.th;
        let balance = |t: f64| self.dissipation(t).0 - th.gth * (t - th.tamb);
        let (mut lo, mut hi) = (th.tamb, th.tamb + self.vs * self.vs / (4.0 * self.rs * th.gth));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break; // adjacent floating-point numbers
            }
            if balance(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// With arguments: the `rcfsim` command line over [`registry`]. Without:
/// the demonstration in Rust.
pub fn main() -> ExitCode {
    if std::env::args_os().len() > 1 {
        return rcfsim::cli::main_with(registry());
    }
    match demo() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The circuit built in Rust, run to steady state, checked against the
/// power balance.
pub fn demo() -> Result<(), Box<dyn std::error::Error>> {
    let demo = Demo::DEFAULT;
    // 50 ms steps for 300 s: the thermal time constant is 9 to 37 s along
    // the way, so 300 s is well past steady state.
    let spec = TranSpec::fixed(0.05, 300.0);
    let out = demo.run(Options::default(), &spec)?;
    let cols: Vec<Vec<f64>> = COLUMNS.iter().map(|c| out.column(c).expect("recorded")).collect();

    println!(
        "{:>8} {:>12} {:>12} {:>12} {:>10}",
        "t (s)", "T (K)", "R (Ohm)", "i (mA)", "v(mid) (V)"
    );
    for (k, &t) in out.time.iter().enumerate() {
        // A row every 20 s.
        if (t / 20.0 - (t / 20.0).round()).abs() < 1e-9 {
            println!(
                "{t:>8.1} {:>12.6} {:>12.2} {:>12.6} {:>10.6}",
                cols[0][k],
                cols[1][k],
                1e3 * cols[2][k],
                cols[3][k]
            );
        }
    }

    let t_sim = *cols[0].last().expect("rows");
    let t_ss = demo.steady_state_temperature();
    println!("final temperature (simulated):     {t_sim:.9} K");
    println!("steady state (power balance root): {t_ss:.9} K");
    println!("difference:                        {:.3e} K", t_sim - t_ss);
    if (t_sim - t_ss).abs() > 1e-6 {
        return Err(format!("the transient did not reach the analytic steady state ({t_sim} K vs {t_ss} K)").into());
    }
    Ok(())
}

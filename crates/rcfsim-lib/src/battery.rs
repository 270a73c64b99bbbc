//! Battery models (seed thesis chapter 5, sections 7.1 and 8.1): one RCF
//! stamp with electrical terminals `p`, `n` and a thermal port `amb` (the
//! ambient the battery convects to).
//!
//! Per cell, with `i` the discharge current (out of `p`), `q` the SOC and
//! `T` the cell temperature:
//!
//! ```text
//! v    = E(q, T) − R(q, T)·i − v1                   terminal voltage
//! C1·dv1/dt = i − v1/R1                              RC branch (fig. 5-13)
//! dq/dt = −i_eff/Qmax(T)                             coulomb counting (5-4)
//!   i_eff = i·(|i|/i_ref)^(n−1)  discharging          Peukert (5-1, 5-2)
//!   i_eff = η(T)·i               charging             coulombic efficiency
//! m·cp·dT/dt = R·i² + v1²/R1 − hA·(T − T_amb)        thermal model (5-12)
//! ```
//!
//! `E` and `R` come from the chosen model: `thevenin` (the thesis's
//! nonlinear model, fig. 5-5: OCV and the charge/discharge resistances
//! `Rc`, `Rd` from 2-D tables of SOC and temperature, or constants),
//! `shepherd` (5-5, `R = Ri + Ki/q`), or `unnewehr` (5-6..5-8,
//! `E = E0 − Ki·(1 − q)`, `R = R0 − KR·(1 − q)`). A pack of `ns` cells in
//! series and `np` strings in parallel scales `E`, `R`, `C1`, the capacity
//! and the thermal values; every cell is identical.
//!
//! **Current direction** (the thesis's ideal diodes) is a discrete state,
//! as for the ideal diode and [`DirectedEfficiency`](crate::generic::DirectedEfficiency):
//! within a step the stamp is smooth (one resistance, one SOC law) and
//! Newton converges quadratically; when the current crosses a small band
//! `±i_band` around zero against the present direction, the step is
//! redone to end at the crossing and the direction flips there. The band
//! keeps rounding noise of a resting battery from toggling the state; the
//! voltage step it allows is `|Rd − Rc|·i_band`.
//!
//! **Cooler** (section 7.1.1): above `t_cool` the conductance to ambient is
//! `ha_cool` instead of `ha`; it switches off below `t_cool − dt_cool`. A
//! discrete state switched at located events too.
//!
//! **Limits**: `v_min`, `v_max`, `i_max_dis`, `i_max_chg` (per cell) are
//! reported, not enforced: the quantities `v_limit`, `i_limit` are ±1 while
//! a limit is exceeded (flags evaluated at every output point; a battery
//! held at its limit by a CV charger would otherwise make every step an
//! event). A charger or a controller acts on them (see `netlists/battery/`).
//!
//! At the operating point the battery holds its initial SOC `soc0` and
//! temperature `t0` (the state a test starts from), like a capacitor's
//! initial condition; the RC branch is at its steady state.

use rcfsim_core::component::{
    switch_state, Accept, Branch, BranchKind, InternalDecl, Load, Mode, QuantityDecl, Setup, TerminalDecl, View,
};
use rcfsim_core::domain::{Domain, Nature};
use rcfsim_core::error::{BuildError, ComponentError};
use rcfsim_core::integrate::StateId;
use rcfsim_core::matrix::{Slot, Unknown};
use rcfsim_core::param::{ComponentInfo, Constraint, Default, ParamSpec, ParamValues};
use rcfsim_core::table::{CsvData, Table1, Table2, TableError};
use rcfsim_core::Component;
use std::path::Path;

/// 0 °C in kelvin (the data files' temperatures are in °C).
const T0C: f64 = 273.15;

const TERMS: [TerminalDecl; 4] = [
    TerminalDecl::new("p", Domain::Electrical),
    TerminalDecl::new("n", Domain::Electrical),
    TerminalDecl::new("amb", Domain::Thermal),
    TerminalDecl::optional("soc", Domain::Signal),
];
const INTERNALS: [InternalDecl; 4] = [
    InternalDecl {
        name: "i",
        nature: Nature::through(Domain::Electrical),
    },
    InternalDecl {
        name: "v1",
        nature: Nature::across(Domain::Electrical),
    },
    InternalDecl {
        name: "soc",
        nature: Nature::across(Domain::Signal),
    },
    InternalDecl {
        name: "temp",
        nature: Nature::across(Domain::Thermal),
    },
];

static PARAMS: [ParamSpec; 36] = [
    ParamSpec::new(
        "model",
        "text",
        Default::Unset,
        "thevenin (default: tables or constants, Rc/Rd by direction), shepherd (5-5) or unnewehr (5-6..5-8)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new("ns", "1", Default::Value(1.0), "cells in series (a whole number)").constraint(Constraint::Positive),
    ParamSpec::new("np", "1", Default::Value(1.0), "strings in parallel (a whole number)")
        .constraint(Constraint::Positive),
    ParamSpec::new(
        "cap_scale",
        "1",
        Default::Value(1.0),
        "ADVISOR's capacity scale: capacity, i_ref, C1 and thermal mass and area times it, resistances divided",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "ocv_file",
        "path",
        Default::Unset,
        "thevenin: CSV of the cell OCV over (soc, temp_c)",
    )
    .constraint(Constraint::File),
    ParamSpec::new("ocv_col", "column", Default::Unset, "OCV column (default voc_v)").constraint(Constraint::Text),
    ParamSpec::new(
        "r_file",
        "path",
        Default::Unset,
        "thevenin: CSV of the cell resistances over (soc, temp_c)",
    )
    .constraint(Constraint::File),
    ParamSpec::new(
        "rd_col",
        "column",
        Default::Unset,
        "discharge resistance column (default r_dis_ohm)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "rc_col",
        "column",
        Default::Unset,
        "charge resistance column (default r_chg_ohm)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "cap_file",
        "path",
        Default::Unset,
        "CSV of the cell capacity and coulombic efficiency over temp_c",
    )
    .constraint(Constraint::File),
    ParamSpec::new(
        "cap_col",
        "column",
        Default::Unset,
        "capacity column, Ah (default capacity_ah)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "eta_col",
        "column",
        Default::Unset,
        "coulombic efficiency column (default coulombic_eff; unless eta is given)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new("soc_col", "column", Default::Unset, "SOC axis column (default soc)").constraint(Constraint::Text),
    ParamSpec::new(
        "temp_col",
        "column",
        Default::Unset,
        "temperature axis column, °C (default temp_c)",
    )
    .constraint(Constraint::Text),
    ParamSpec::new(
        "e0",
        "V",
        Default::Unset,
        "cell OCV (thevenin without ocv_file) or E0 (shepherd, unnewehr)",
    ),
    ParamSpec::new(
        "rd",
        "Ohm",
        Default::Unset,
        "cell discharge resistance (thevenin without r_file), Ri (shepherd), R0 (unnewehr)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "rc",
        "Ohm",
        Default::Unset,
        "cell charge resistance (thevenin without r_file; default rd)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "ki",
        "Ohm or V",
        Default::Value(0.0),
        "shepherd: polarization resistance Ki (Ohm); unnewehr: Ki (V)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new("kr", "Ohm", Default::Value(0.0), "unnewehr: KR, R = R0 − KR·(1 − soc)"),
    ParamSpec::new(
        "capacity",
        "Ah",
        Default::Unset,
        "cell capacity Qmax at the rate i_ref (without cap_file)",
    )
    .aliases(&["qmax"])
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "eta",
        "1",
        Default::Unset,
        "coulombic efficiency on charge (default: cap_file's column, else 1)",
    )
    .constraint(Constraint::Range(1e-3, 1.0)),
    ParamSpec::new(
        "peukert",
        "1",
        Default::Value(1.0),
        "Peukert exponent n: the capacity at current I is Qmax·(i_ref/I)^(n−1)",
    )
    .constraint(Constraint::Range(1.0, 3.0)),
    ParamSpec::new(
        "i_ref",
        "A",
        Default::Unset,
        "cell current at which Qmax is given (required when peukert ≠ 1)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "r1",
        "Ohm",
        Default::Value(0.0),
        "cell RC-branch resistance (0: no RC branch)",
    )
    .constraint(Constraint::NonNegative),
    ParamSpec::new(
        "c1",
        "F",
        Default::Unset,
        "cell RC-branch capacitance (required with r1)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("soc0", "1", Default::Value(1.0), "initial state of charge").constraint(Constraint::Range(0.0, 1.0)),
    ParamSpec::new("t0", "K", Default::Value(298.15), "initial cell temperature").constraint(Constraint::Positive),
    ParamSpec::new("mcp", "J/K", Default::Required, "cell heat capacity m·cp").constraint(Constraint::Positive),
    ParamSpec::new(
        "ha",
        "W/K",
        Default::Required,
        "cell heat transfer to ambient hc·A (cooler off)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "ha_cool",
        "W/K",
        Default::Unset,
        "cell heat transfer to ambient with the cooler on",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new("t_cool", "K", Default::Unset, "cooler on above this temperature").constraint(Constraint::Positive),
    ParamSpec::new("dt_cool", "K", Default::Value(1.0), "cooler off below t_cool − dt_cool")
        .constraint(Constraint::NonNegative),
    ParamSpec::new("v_min", "V", Default::Unset, "cell minimum terminal voltage (reported)"),
    ParamSpec::new("v_max", "V", Default::Unset, "cell maximum terminal voltage (reported)"),
    ParamSpec::new(
        "i_max_dis",
        "A",
        Default::Unset,
        "cell maximum discharge current (reported)",
    )
    .constraint(Constraint::Positive),
    ParamSpec::new(
        "i_max_chg",
        "A",
        Default::Unset,
        "cell maximum charge current (reported)",
    )
    .constraint(Constraint::Positive),
];

const QUANTITIES: [QuantityDecl; 14] = [
    QuantityDecl {
        name: "soc",
        unit: "1",
        doc: "state of charge",
    },
    QuantityDecl {
        name: "ocv",
        unit: "V",
        doc: "open-circuit voltage of the pack, ns·E(soc, T)",
    },
    QuantityDecl {
        name: "temperature",
        unit: "K",
        doc: "cell temperature",
    },
    QuantityDecl {
        name: "current",
        unit: "A",
        doc: "pack current out of p (discharge positive)",
    },
    QuantityDecl {
        name: "power",
        unit: "W",
        doc: "power delivered at the terminals, v·i",
    },
    QuantityDecl {
        name: "heat",
        unit: "W",
        doc: "heat generated, R·i² + v1²/R1",
    },
    QuantityDecl {
        name: "v1",
        unit: "V",
        doc: "RC-branch voltage of the pack",
    },
    QuantityDecl {
        name: "r",
        unit: "Ohm",
        doc: "pack resistance in use (Rd discharging, Rc charging)",
    },
    QuantityDecl {
        name: "qmax",
        unit: "Ah",
        doc: "pack capacity at the present temperature and discharge rate",
    },
    QuantityDecl {
        name: "v_limit",
        unit: "1",
        doc: "+1 above ns·v_max, −1 below ns·v_min, else 0",
    },
    QuantityDecl {
        name: "i_limit",
        unit: "1",
        doc: "+1 discharging above np·i_max_dis, −1 charging above np·i_max_chg, else 0",
    },
    QuantityDecl {
        name: "p_max",
        unit: "W",
        doc: "maximum power E²/(4R) (eq. 5-11)",
    },
    QuantityDecl {
        name: "cooling",
        unit: "1",
        doc: "1 while the cooler runs",
    },
    QuantityDecl {
        name: "direction",
        unit: "1",
        doc: "+1 discharging, −1 charging (the discrete direction state)",
    },
];

/// A constant or a map over (SOC, °C).
#[derive(Debug, Clone)]
enum Map {
    Const(f64),
    Table(Table2),
}

impl Map {
    /// `(value, ∂/∂soc, ∂/∂T)`.
    fn eval(&self, soc: f64, t_k: f64) -> (f64, f64, f64) {
        match self {
            Map::Const(v) => (*v, 0.0, 0.0),
            Map::Table(t) => t.eval(soc, t_k - T0C),
        }
    }
}

/// A constant or a curve over °C.
#[derive(Debug, Clone)]
enum Curve {
    Const(f64),
    Table(Table1),
}

impl Curve {
    fn eval(&self, t_k: f64) -> (f64, f64) {
        match self {
            Curve::Const(v) => (*v, 0.0),
            Curve::Table(t) => t.eval(t_k - T0C),
        }
    }
}

/// The open-circuit voltage and resistance law (one per battery, built
/// once: the size of the table variant does not matter).
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
enum Law {
    Thevenin { ocv: Map, rd: Map, rc: Map },
    Shepherd { e0: f64, ri: f64, ki: f64 },
    Unnewehr { e0: f64, ki: f64, r0: f64, kr: f64 },
}

/// SOC floor of Shepherd's `Ki/soc` term.
const SOC_FLOOR: f64 = 0.01;

/// Cell values at a point: `(E, E_soc, E_T, R, R_soc, R_T)`.
#[derive(Debug, Clone, Copy)]
struct Cell {
    e: f64,
    e_s: f64,
    e_t: f64,
    r: f64,
    r_s: f64,
    r_t: f64,
}

impl Law {
    fn cell(&self, soc: f64, t_k: f64, discharging: bool) -> Cell {
        match self {
            Law::Thevenin { ocv, rd, rc } => {
                let (e, e_s, e_t) = ocv.eval(soc, t_k);
                let (r, r_s, r_t) = if discharging { rd } else { rc }.eval(soc, t_k);
                Cell {
                    e,
                    e_s,
                    e_t,
                    r,
                    r_s,
                    r_t,
                }
            }
            Law::Shepherd { e0, ri, ki } => {
                let (q, dq) = if soc > SOC_FLOOR { (soc, 1.0) } else { (SOC_FLOOR, 0.0) };
                Cell {
                    e: *e0,
                    e_s: 0.0,
                    e_t: 0.0,
                    r: ri + ki / q,
                    r_s: -ki / (q * q) * dq,
                    r_t: 0.0,
                }
            }
            Law::Unnewehr { e0, ki, r0, kr } => Cell {
                e: e0 - ki * (1.0 - soc),
                e_s: *ki,
                e_t: 0.0,
                r: r0 - kr * (1.0 - soc),
                r_s: *kr,
                r_t: 0.0,
            },
        }
    }
}

/// Resolved parameters (cell values and the pack's scale factors).
#[derive(Debug, Clone)]
struct Spec {
    law: Law,
    /// Series cells, parallel strings, and strings × capacity scale.
    ns: f64,
    np: f64,
    npe: f64,
    r1: f64,
    c1: f64,
    /// Capacity per cell, C, and coulombic efficiency, over temperature.
    cap: Curve,
    eta: Curve,
    peukert: f64,
    i_ref: f64,
    soc0: f64,
    t0: f64,
    mcp: f64,
    ha: f64,
    cooler: Option<(f64, f64, f64)>,
    v_min: Option<f64>,
    v_max: Option<f64>,
    i_max_dis: Option<f64>,
    i_max_chg: Option<f64>,
}

/// Pack values at a point.
#[derive(Debug, Clone, Copy)]
struct Point {
    i: f64,
    v1: f64,
    soc: f64,
    t: f64,
}

/// The thesis's battery: nonlinear Thevenin (or Shepherd, Unnewehr) with
/// an RC branch, Peukert coulomb counting and a thermal model with cooler.
#[derive(Debug, Clone)]
pub struct Battery {
    name: String,
    s: Spec,
    discharging: bool,
    cooling: bool,
    /// p, n, amb, i, v1, soc, temp.
    u: [Unknown; 7],
    slots: Option<[Slot; 20]>,
    /// SOC charge, RC charge (if any), heat content.
    states: Option<(StateId, Option<StateId>, StateId)>,
    /// Pack charge scale of the SOC row (C).
    qref: f64,
    /// The optional signal output of the SOC (for an energy management):
    /// its node and the slots of its row `y − soc = 0`.
    soc_out: Option<(Unknown, [Slot; 2])>,
    has_soc_out: bool,
}

impl Battery {
    /// With the SOC as a signal output (the optional fourth terminal).
    pub fn with_soc_output(mut self, on: bool) -> Self {
        self.has_soc_out = on;
        self
    }

    /// Type description.
    pub const INFO: ComponentInfo = ComponentInfo {
        type_name: "battery",
        letter: None,
        doc: "battery (thesis ch. 5): OCV and Rc/Rd from SOC/temperature tables (or Shepherd, Unnewehr), RC branch, Peukert coulomb counting, thermal model with cooler, ns × np cells",
        terminals: &TERMS,
        params: &PARAMS,
        quantities: &QUANTITIES,
    };

    /// From resolved parameters (reads the data files).
    pub fn from_params(name: &str, p: &ParamValues) -> Result<Self, BuildError> {
        let bad = |param: &str, value: f64, expected: &str| BuildError::BadParameter {
            component: name.into(),
            param: param.into(),
            value,
            expected: expected.into(),
        };
        let tab_err = |e: TableError| BuildError::Reference {
            component: name.into(),
            message: e.to_string(),
        };
        let whole = |k: &str| -> Result<f64, BuildError> {
            let v = p.get(k);
            if v >= 1.0 && v.fract() == 0.0 {
                Ok(v)
            } else {
                Err(bad(k, v, "expected a whole number of cells ≥ 1"))
            }
        };
        let (ns, np) = (whole("ns")?, whole("np")?);
        let scale = p.get("cap_scale");
        let soc_col = p.text("soc_col").unwrap_or("soc");
        let temp_col = p.text("temp_col").unwrap_or("temp_c");
        let model = p.text("model").unwrap_or("thevenin").to_ascii_lowercase();
        let need = |k: &str, why: &str| p.opt(k).ok_or_else(|| bad(k, f64::NAN, why));
        let e0 = || need("e0", "this parameter is required (or an ocv_file)");
        let rd = || need("rd", "this parameter is required (or an r_file)");
        let files_given = ["ocv_file", "r_file"].iter().find(|k| p.given(k));
        let law = match model.as_str() {
            "thevenin" => {
                let ocv = match p.text("ocv_file") {
                    Some(f) => Map::Table(
                        map(f, soc_col, temp_col, p.text("ocv_col").unwrap_or("voc_v"), false).map_err(tab_err)?,
                    ),
                    None => Map::Const(e0()?),
                };
                let (rd, rc) = match p.text("r_file") {
                    Some(f) => (
                        Map::Table(
                            map(f, soc_col, temp_col, p.text("rd_col").unwrap_or("r_dis_ohm"), true)
                                .map_err(tab_err)?,
                        ),
                        Map::Table(
                            map(f, soc_col, temp_col, p.text("rc_col").unwrap_or("r_chg_ohm"), true)
                                .map_err(tab_err)?,
                        ),
                    ),
                    None => {
                        let d = rd()?;
                        (Map::Const(d), Map::Const(p.opt("rc").unwrap_or(d)))
                    }
                };
                Law::Thevenin { ocv, rd, rc }
            }
            "shepherd" | "unnewehr" => {
                if let Some(k) = files_given {
                    return Err(bad(
                        k,
                        f64::NAN,
                        "model=thevenin only (shepherd and unnewehr take e0, rd, ki, kr)",
                    ));
                }
                if model == "shepherd" {
                    Law::Shepherd {
                        e0: e0()?,
                        ri: rd()?,
                        ki: p.get("ki"),
                    }
                } else {
                    let (r0, kr) = (rd()?, p.get("kr"));
                    if r0 - kr <= 0.0 {
                        return Err(bad(
                            "kr",
                            kr,
                            "expected kr < rd (R = R0 − KR·(1 − soc) must stay positive)",
                        ));
                    }
                    Law::Unnewehr {
                        e0: e0()?,
                        ki: p.get("ki"),
                        r0,
                        kr,
                    }
                }
            }
            other => {
                return Err(BuildError::Reference {
                    component: name.into(),
                    message: format!("unknown battery model '{other}': expected thevenin, shepherd or unnewehr"),
                })
            }
        };
        let (cap, eta_tab) = match p.text("cap_file") {
            Some(f) => {
                let data = CsvData::read(Path::new(f)).map_err(tab_err)?;
                let c = data
                    .table1(Some(temp_col), Some(p.text("cap_col").unwrap_or("capacity_ah")))
                    .map_err(tab_err)?;
                check_positive(&data, p.text("cap_col").unwrap_or("capacity_ah")).map_err(tab_err)?;
                let c = Table1::new(c.x().to_vec(), c.y().iter().map(|q| q * 3600.0).collect()).map_err(|m| {
                    tab_err(TableError {
                        path: f.into(),
                        line: None,
                        message: m,
                    })
                })?;
                let eta = if p.opt("eta").is_none() {
                    let col = p.text("eta_col").unwrap_or("coulombic_eff");
                    let e = data.table1(Some(temp_col), Some(col)).map_err(tab_err)?;
                    if e.y().iter().any(|&v| !(1e-3..=1.0).contains(&v)) {
                        return Err(tab_err(TableError {
                            path: f.into(),
                            line: None,
                            message: format!("column '{col}' must hold efficiencies in (0, 1]"),
                        }));
                    }
                    Some(Curve::Table(e))
                } else {
                    None
                };
                (Curve::Table(c), eta)
            }
            None => (
                Curve::Const(need("capacity", "this parameter is required (or a cap_file)")? * 3600.0),
                None,
            ),
        };
        let eta = eta_tab.unwrap_or(Curve::Const(p.opt("eta").unwrap_or(1.0)));
        let peukert = p.get("peukert");
        let i_ref = match p.opt("i_ref") {
            Some(v) => v,
            None if peukert != 1.0 => return Err(bad("i_ref", f64::NAN, "required when peukert ≠ 1")),
            None => 1.0,
        };
        let r1 = p.get("r1");
        let c1 = match (r1 > 0.0, p.opt("c1")) {
            (true, Some(c)) => c,
            (true, None) => return Err(bad("c1", f64::NAN, "required when r1 > 0")),
            (false, _) => 0.0,
        };
        let cooler = match (p.opt("ha_cool"), p.opt("t_cool")) {
            (Some(h), Some(t)) => Some((h, t, p.get("dt_cool"))),
            (None, None) => None,
            (Some(_), None) => return Err(bad("t_cool", f64::NAN, "required with ha_cool")),
            (None, Some(_)) => return Err(bad("ha_cool", f64::NAN, "required with t_cool")),
        };
        let npe = np * scale;
        Ok(Battery {
            name: name.into(),
            s: Spec {
                law,
                ns,
                np,
                npe,
                r1,
                c1,
                cap,
                eta,
                peukert,
                i_ref,
                soc0: p.get("soc0"),
                t0: p.get("t0"),
                mcp: p.get("mcp"),
                ha: p.get("ha"),
                cooler,
                v_min: p.opt("v_min"),
                v_max: p.opt("v_max"),
                i_max_dis: p.opt("i_max_dis"),
                i_max_chg: p.opt("i_max_chg"),
            },
            discharging: true,
            cooling: false,
            u: [Unknown::GROUND; 7],
            slots: None,
            soc_out: None,
            has_soc_out: false,
            states: None,
            qref: 1.0,
        })
    }

    /// Resolve `(name, value)` and `(name, text)` pairs and construct (for
    /// use from code; file names as paths).
    pub fn with(name: &str, given: &[(&str, f64)], texts: &[(&str, &str)]) -> Result<Self, BuildError> {
        let t: Vec<(&str, String)> = texts.iter().map(|&(k, v)| (k, v.to_string())).collect();
        Self::from_params(name, &ParamValues::resolve_with_text(&PARAMS, name, given, &t)?)
    }

    fn has_rc(&self) -> bool {
        self.s.r1 > 0.0
    }
    /// Pack series resistance factor `ns/np` (cell → pack).
    fn rs(&self) -> f64 {
        self.s.ns / self.s.npe
    }
    /// Pack heat capacity and conductance factor (cells in the pack).
    fn cells(&self) -> f64 {
        self.s.ns * self.s.npe
    }
    fn r1p(&self) -> f64 {
        self.s.r1 * self.rs()
    }
    fn c1p(&self) -> f64 {
        self.s.c1 / self.rs()
    }
    fn mcp_p(&self) -> f64 {
        self.s.mcp * self.cells()
    }
    fn ha_p(&self) -> f64 {
        match (self.cooling, self.s.cooler) {
            (true, Some((h, _, _))) => h * self.cells(),
            _ => self.s.ha * self.cells(),
        }
    }
    fn i_band(&self) -> f64 {
        // A billionth of the pack's reference current (1e-9 A for a 1 A cell).
        1e-9 * self.s.i_ref * self.s.npe
    }

    /// Pack `(E, E_soc, E_T, R, R_soc, R_T)`.
    fn pack(&self, soc: f64, t: f64) -> Cell {
        let c = self.s.law.cell(soc, t, self.discharging);
        let (ns, rs) = (self.s.ns, self.rs());
        Cell {
            e: ns * c.e,
            e_s: ns * c.e_s,
            e_t: ns * c.e_t,
            r: rs * c.r,
            r_s: rs * c.r_s,
            r_t: rs * c.r_t,
        }
    }

    /// Pack capacity `(Qmax, dQmax/dT)` in C at the reference rate.
    fn qmax(&self, t: f64) -> (f64, f64) {
        let (q, dq) = self.s.cap.eval(t);
        (q * self.s.npe, dq * self.s.npe)
    }

    /// The charge rate drawn from the SOC, `(i_eff, ∂/∂i, ∂/∂T)`.
    fn i_eff(&self, i: f64, t: f64) -> (f64, f64, f64) {
        if self.discharging {
            let n = self.s.peukert;
            if n == 1.0 {
                return (i, 1.0, 0.0);
            }
            let x = i.abs() / (self.s.i_ref * self.s.npe);
            let f = x.powf(n - 1.0);
            (i * f, n * f, 0.0)
        } else {
            let (e, de) = self.s.eta.eval(t);
            (e * i, e, de * i)
        }
    }

    fn point(&self, v: &View<'_>) -> Point {
        let (sq, sv, sh) = self.states.expect("set up");
        Point {
            i: v.x(self.u[3]),
            v1: sv.map_or(0.0, |s| v.q(s, 0) / self.c1p()),
            soc: v.q(sq, 0) / self.qref,
            t: v.q(sh, 0) / self.mcp_p(),
        }
    }

    fn heat(&self, x: &Point) -> f64 {
        let c = self.pack(x.soc, x.t);
        let rc = if self.has_rc() { x.v1 * x.v1 / self.r1p() } else { 0.0 };
        c.r * x.i * x.i + rc
    }

    fn terminal_v(&self, v: &View<'_>) -> f64 {
        v.across(self.u[0], self.u[1])
    }

    /// Direction and cooler from a solution; true if either changed.
    fn update(&mut self, v: &View<'_>) -> bool {
        let x = self.point(v);
        let mut changed = false;
        let band = self.i_band();
        if self.discharging && x.i < -band || !self.discharging && x.i > band {
            self.discharging = !self.discharging;
            changed = true;
        }
        if let Some((_, on, dt)) = self.s.cooler {
            let c = if self.cooling { x.t >= on - dt } else { x.t > on };
            changed |= switch_state(&mut self.cooling, c);
        }
        changed
    }

    fn v_limit(&self, u: f64) -> f64 {
        if self.s.v_max.is_some_and(|m| u > m * self.s.ns) {
            1.0
        } else if self.s.v_min.is_some_and(|m| u < m * self.s.ns) {
            -1.0
        } else {
            0.0
        }
    }
    fn i_limit(&self, i: f64) -> f64 {
        if self.s.i_max_dis.is_some_and(|m| i > m * self.s.npe) {
            1.0
        } else if self.s.i_max_chg.is_some_and(|m| -i > m * self.s.npe) {
            -1.0
        } else {
            0.0
        }
    }
}

/// A 2-D map `col(soc, temp_c)` from a CSV file (all values positive if
/// `positive`).
fn map(f: &str, x: &str, y: &str, col: &str, positive: bool) -> Result<Table2, TableError> {
    let data = CsvData::read(Path::new(f))?;
    if positive {
        check_positive(&data, col)?;
    }
    data.table2(x, y, col)
}

fn check_positive(data: &CsvData, col: &str) -> Result<(), TableError> {
    let k = data.index(col)?;
    for (line, row) in &data.rows {
        if row[k].is_nan() || row[k] <= 0.0 {
            return Err(TableError {
                path: data.path.clone(),
                line: Some(*line),
                message: format!("column '{col}' must be positive, found {}", row[k]),
            });
        }
    }
    Ok(())
}

/// Adds one linearised row: `G = ∂f/∂x` at the slots, `b = Σ ∂f/∂x·x − f`.
fn row(l: &mut Load<'_>, r: Unknown, f: f64, terms: &[(Slot, f64, f64)]) {
    let mut b = -f;
    for &(s, d, x) in terms {
        l.add_g(s, d);
        b += d * x;
    }
    l.add_b(r, b);
}

impl Component for Battery {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        Self::INFO.type_name
    }
    fn terminals(&self) -> &[TerminalDecl] {
        &TERMS[..3 + usize::from(self.has_soc_out)]
    }
    fn internals(&self) -> &[InternalDecl] {
        &INTERNALS
    }
    fn topology(&self) -> Vec<Branch> {
        // A voltage behind a positive resistance; the thermal port sees the
        // cell's heat capacity through a conductance.
        let mut b = vec![
            Branch::new(0, 1, BranchKind::Conductive),
            Branch::new(2, Branch::REFERENCE, BranchKind::Capacitive),
        ];
        if self.has_soc_out {
            // The SOC output drives its signal node.
            b.push(Branch::new(3, Branch::REFERENCE, BranchKind::AcrossSource));
        }
        b
    }
    fn setup(&mut self, s: &mut Setup<'_>) -> Result<(), BuildError> {
        let [p, n, a] = [s.terminal(0), s.terminal(1), s.terminal(2)];
        let [i, v1, q, t] = [s.internal(0), s.internal(1), s.internal(2), s.internal(3)];
        self.u = [p, n, a, i, v1, q, t];
        self.slots = Some([
            s.slot(p, i),
            s.slot(n, i),
            s.slot(i, p),
            s.slot(i, n),
            s.slot(i, i),
            s.slot(i, v1),
            s.slot(i, q),
            s.slot(i, t),
            s.slot(v1, v1),
            s.slot(v1, i),
            s.slot(q, q),
            s.slot(q, i),
            s.slot(q, t),
            s.slot(t, t),
            s.slot(t, a),
            s.slot(t, i),
            s.slot(t, v1),
            s.slot(t, q),
            s.slot(a, a),
            s.slot(a, t),
        ]);
        self.qref = self.qmax(self.s.t0).0;
        let rc = self
            .has_rc()
            .then(|| s.linear_state("rc charge", 1e-9 * self.c1p(), &[(v1, self.c1p())]));
        self.states = Some((
            s.linear_state("charge", 1e-7 * self.qref, &[(q, self.qref)]),
            rc,
            s.linear_state("heat", 1e-3 * self.mcp_p(), &[(t, self.mcp_p())]),
        ));
        self.discharging = true;
        self.cooling = false;
        self.soc_out = self.has_soc_out.then(|| {
            let y = s.terminal(3);
            (y, [s.slot(y, y), s.slot(y, q)])
        });
        Ok(())
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        let sl = self.slots.expect("set up");
        let (sq, sv, sh) = self.states.expect("set up");
        let [p, n, a, iu, v1u, qu, tu] = self.u;
        let mode = l.mode();
        let x = if mode == Mode::InitUic {
            Point {
                i: 0.0,
                v1: 0.0,
                soc: self.s.soc0,
                t: self.s.t0,
            }
        } else {
            Point {
                i: l.x(iu),
                v1: if self.has_rc() { l.x(v1u) } else { 0.0 },
                soc: l.x(qu),
                t: l.x(tu),
            }
        };
        let (qref, mcp) = (self.qref, self.mcp_p());
        let (dq, a0q) = l.integrate(sq, qref * x.soc);
        let rc = sv.map(|s| l.integrate(s, self.c1p() * x.v1));
        let (dh, a0h) = l.integrate(sh, mcp * x.t);
        if mode == Mode::InitUic {
            return Ok(());
        }
        let c = self.pack(x.soc, x.t);
        let (vp, vn, ta) = (l.x(p), l.x(n), l.x(a));

        // Terminals: the current i leaves p, enters n.
        l.add_g(sl[0], -1.0);
        l.add_g(sl[1], 1.0);

        // Voltage row: v(p) − v(n) − E + R·i + v1 = 0.
        let f = vp - vn - c.e + c.r * x.i + x.v1;
        row(
            l,
            iu,
            f,
            &[
                (sl[2], 1.0, vp),
                (sl[3], -1.0, vn),
                (sl[4], c.r, x.i),
                (sl[5], 1.0, x.v1),
                (sl[6], -c.e_s + c.r_s * x.i, x.soc),
                (sl[7], -c.e_t + c.r_t * x.i, x.t),
            ],
        );

        // RC branch: C1·dv1/dt + v1/R1 − i = 0 (or v1 = 0).
        match rc {
            Some((dv, a0)) => {
                let g1 = 1.0 / self.r1p();
                let f = dv + g1 * x.v1 - x.i;
                row(l, v1u, f, &[(sl[8], a0 * self.c1p() + g1, x.v1), (sl[9], -1.0, x.i)]);
            }
            None => row(l, v1u, x.v1, &[(sl[8], 1.0, x.v1)]),
        }

        // SOC row: Qref·dsoc/dt + Qref·i_eff/Qmax(T) = 0; held at soc0 in DC.
        if mode == Mode::Dc {
            row(l, qu, x.soc - self.s.soc0, &[(sl[10], 1.0, x.soc)]);
        } else {
            let (qm, dqm) = self.qmax(x.t);
            let (ie, ie_i, ie_t) = self.i_eff(x.i, x.t);
            let f = dq + qref * ie / qm;
            row(
                l,
                qu,
                f,
                &[
                    (sl[10], a0q * qref, x.soc),
                    (sl[11], qref * ie_i / qm, x.i),
                    (sl[12], qref * (ie_t / qm - ie * dqm / (qm * qm)), x.t),
                ],
            );
        }

        // Heat row: m·cp·dT/dt + hA·(T − T_amb) − P = 0; held at t0 in DC.
        let ha = self.ha_p();
        if mode == Mode::Dc {
            row(l, tu, x.t - self.s.t0, &[(sl[13], 1.0, x.t)]);
        } else {
            let g1 = if self.has_rc() { 1.0 / self.r1p() } else { 0.0 };
            let pw = c.r * x.i * x.i + g1 * x.v1 * x.v1;
            let f = dh + ha * (x.t - ta) - pw;
            row(
                l,
                tu,
                f,
                &[
                    (sl[13], a0h * mcp + ha - c.r_t * x.i * x.i, x.t),
                    (sl[14], -ha, ta),
                    (sl[15], -2.0 * c.r * x.i, x.i),
                    (sl[16], -2.0 * g1 * x.v1, x.v1),
                    (sl[17], -c.r_s * x.i * x.i, x.soc),
                ],
            );
        }
        // Ambient port: the heat hA·(T − T_amb) enters the ambient node.
        l.add_g(sl[18], ha);
        l.add_g(sl[19], -ha);
        if let Some((_, [yy, yq])) = self.soc_out {
            l.add_g(yy, 1.0);
            l.add_g(yq, -1.0);
        }
        Ok(())
    }
    fn has_events(&self) -> bool {
        true
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        let [_, _, _, iu, _, _, tu] = self.u;
        let (i0, i1) = (v.x_prev(iu), v.x(iu));
        let band = self.i_band();
        let mut first: Option<f64> = None;
        let mut take = |t: f64| first = Some(first.map_or(t, |f: f64| f.min(t)));
        if self.discharging && i1 < -band {
            take(v.crossing_time(i0, i1, -band));
        } else if !self.discharging && i1 > band {
            take(v.crossing_time(i0, i1, band));
        }
        if let Some((_, on, dt)) = self.s.cooler {
            let (t0, t1) = (v.x_prev(tu), v.x(tu));
            if !self.cooling && t1 > on && t0 <= on {
                take(v.crossing_time(t0, t1, on));
            } else if self.cooling && t1 < on - dt && t0 >= on - dt {
                take(v.crossing_time(t0, t1, on - dt));
            }
        }
        first
    }
    fn has_accept(&self) -> bool {
        true
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        if self.update(a.view()) {
            a.discontinuity();
        }
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        self.update(v)
    }
    fn quantities(&self) -> &[QuantityDecl] {
        &QUANTITIES
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        let x = self.point(v);
        let c = self.pack(x.soc, x.t);
        match k {
            0 => x.soc,
            1 => c.e,
            2 => x.t,
            3 => x.i,
            4 => self.terminal_v(v) * x.i,
            5 => self.heat(&x),
            6 => x.v1,
            7 => c.r,
            8 => {
                let (ie, _, _) = self.i_eff(x.i, x.t);
                let q = self.qmax(x.t).0 / 3600.0;
                if self.discharging && ie != 0.0 {
                    q * x.i / ie
                } else {
                    q
                }
            }
            9 => self.v_limit(self.terminal_v(v)),
            10 => self.i_limit(x.i),
            11 => c.e * c.e / (4.0 * c.r),
            12 => f64::from(u8::from(self.cooling)),
            _ => {
                if self.discharging {
                    1.0
                } else {
                    -1.0
                }
            }
        }
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        let x = self.point(v);
        if self.has_rc() {
            0.5 * self.c1p() * x.v1 * x.v1
        } else {
            0.0
        }
    }
    fn supplied_power(&self, v: &View<'_>) -> f64 {
        // The chemical power E·i released into the circuit.
        let x = self.point(v);
        self.pack(x.soc, x.t).e * x.i
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.heat(&self.point(v))
    }
    fn params(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("ns", self.s.ns),
            ("np", self.s.np),
            ("cap_scale", self.s.npe / self.s.np),
            ("r1", self.s.r1),
            ("c1", self.s.c1),
            ("mcp", self.s.mcp),
            ("ha", self.s.ha),
            ("soc0", self.s.soc0),
        ]
    }
}

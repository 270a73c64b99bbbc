//! The three buses beside the flagship (issue 14): the conventional, the
//! parallel hybrid and the battery-electric, each on CBD14 with its
//! energy ledger. Conservation of energy proves a deck's model consistent
//! (every power a component exchanges is supplied, dissipated or stored
//! somewhere), and the distance driven against the cycle's says whether
//! its drive train follows the trace it is compared on
//! (`docs/validation/drive-trains.md`).

use rcfsim::core::prelude::*;
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};
use rcfsim_netlist::elaborate::ParamOverride;
use std::collections::HashMap;
use std::path::Path;

/// The deck's measures and the ledger's closure error.
fn run(deck: &str) -> (HashMap<String, f64>, f64) {
    run_with(deck, &[])
}

/// [`run`] with `-p NAME=VALUE` overrides.
fn run_with(deck: &str, params: &[&str]) -> (HashMap<String, f64>, f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(deck);
    let ov = Overrides {
        energy: true,
        quiet: true,
        params: params.iter().map(|p| ParamOverride::parse(p).unwrap()).collect(),
        ..Overrides::default()
    };
    let mut p = prepare(&path, &ov, &Registry::builtin()).unwrap_or_else(|f| panic!("{}", f.message()));
    let (spec, _) = p.deck.analyses.tran.clone().unwrap();
    let mut s = MemorySink::default();
    let mut measuring = p.measures.sink(&mut s);
    p.sim.tran(&spec, &p.columns, &mut measuring).unwrap();
    let m = p
        .measures
        .finish(&p.deck.params)
        .into_iter()
        .map(|(n, v)| (n, v.unwrap()))
        .collect();
    (m, p.sim.ledger().closure_error())
}

/// Each bus: the ledger closes to the 5e-3 (3.4e-4 at worst: the
/// trapezoidal power sums straddle each discrete change, ½·h·Δp an event);
/// the distance driven against the cycle's, from the driver's trace watch
/// (`shortfall` = cycle − driven): within 1 % for the conventional and the
/// battery-electric bus (the FASTSim cross-check's condition), 8 % for the
/// parallel hybrid, whose electric launch lags and whose assist tapers to
/// hold its charge (its EMS warns; 7.2 % short when this was written).
#[test]
fn every_bus_closes_its_ledger_and_drives_the_cycle() {
    for (deck, short) in [
        ("netlists/bus/conventional_bus.cir", 0.01),
        ("netlists/bus/parallel_hybrid_bus.cir", 0.08),
        ("netlists/bus/electric_bus.cir", 0.01),
    ] {
        let (m, closure) = run(deck);
        assert!(closure.abs() < 5e-3, "{deck}: energy closure {closure}");
        assert!(
            m["shortfall"] < short * m["distance_cycle"],
            "{deck}: drove {} of {} m",
            m["distance"],
            m["distance_cycle"]
        );
    }
}

/// The battery-electric bus: its SOC falls by what the battery delivered,
/// ΔSOC·Q·V against the terminal energy within 10 % (the OCV is not
/// constant over the SOC range, and the terminal energy excludes the
/// I²R loss); its energy per km (`.meas kwh_per_km`) positive and within a
/// plausibility bound of 1.2–2.2 kWh/km (FASTSim's 1.24 with unlimited
/// regeneration and a constant-η motor is the floor of such a bus).
#[test]
fn electric_bus_energy_per_km_and_its_soc() {
    let (m, _) = run("netlists/bus/electric_bus.cir");
    let kwh = m["kwh_per_km"];
    assert!((1.2..2.2).contains(&kwh), "{m:?}");
    // 168s72p of 7.035 Ah cells at about 3.6 V: ΔSOC·Q·V.
    let q_v = 72.0 * 7.035 * 3600.0 * 168.0 * 3.6;
    let from_soc = (0.9 - m["soc_end"]) * q_v;
    assert!(
        (from_soc / m["e_bat"] - 1.0).abs() < 0.10,
        "{from_soc} against {}",
        m["e_bat"]
    );
}

/// The parallel hybrid holds its charge (`docs/validation/drive-trains.md`):
/// the deck's EMS tapers the motor's assist from SOC 0.8 to none at the SOC
/// guard's 0.59, starts the engine above 5 kW and levels the load at 5 MW
/// per unit of SOC. On CBD14 its SOC ends within 0.005 of its 0.60 start
/// (0.005 of the 18 kWh pack is 0.32 MJ, 0.6 % of the run's fuel energy, as
/// SAE J2711 counts a charge-sustaining test), where ADVISOR's full assist
/// (`soc_assist=0`) with stop 19's thresholds ends at 0.546. The ledger
/// closes in both.
#[test]
fn parallel_hybrid_sustains_its_charge_with_the_assist_taper() {
    let (m, closure) = run("netlists/bus/parallel_hybrid_bus.cir");
    assert!(closure.abs() < 5e-3, "energy closure {closure}");
    assert!((m["soc_end"] - 0.6).abs() < 0.005, "{m:?}");
    let full = ["soc_assist=0", "soc_min=0.55", "p_on=15e3", "p_off=5e3", "k_soc=2e6"];
    let (m, closure) = run_with("netlists/bus/parallel_hybrid_bus.cir", &full);
    assert!(closure.abs() < 5e-3, "energy closure {closure}");
    assert!(m["soc_end"] < 0.56, "{m:?}");
}

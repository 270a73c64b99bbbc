//! Guards the energy ledger against thermal sources: a temperature or
//! heat-flow source's across × through is K·W, not a power, so it must not
//! enter the ledger (it once did, through the shared across-source core).
//! Thermal conductors likewise report no dissipation (G·ΔT² is in W·K).
//! A 10 V source heats a resistor whose heat port is held at 350 K by a
//! temperature source through a conductor and fed 5 W by a heat-flow
//! source: the electrical balance alone (source power = I²R) must close
//! to 1e-9.

use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::HeatingResistor;
use rcfsim::lib::electrical::sources::VoltageSource;
use rcfsim::lib::thermal::{HeatFlowSource, TemperatureSource, ThermalConductor};
use rcfsim::ColumnByName;

#[test]
fn thermal_sources_supply_nothing_to_the_energy_ledger() {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 10.0).unwrap(), &["a", "0"]).unwrap();
    c.add(HeatingResistor::new("R1", 4.0, 0.0, 300.0).unwrap(), &["a", "0", "h"])
        .unwrap();
    c.add(ThermalConductor::new("G", 2.0).unwrap(), &["h", "amb"]).unwrap();
    c.add(TemperatureSource::new("T", 350.0), &["amb", "0"]).unwrap();
    c.add(HeatFlowSource::new("Q", 5.0), &["0", "h"]).unwrap();
    let mut sim = c
        .build(Options {
            energy: true,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![sim.column("v(h)").unwrap()];
    sim.tran(&TranSpec::fixed(1e-3, 1.0), &cols, &mut NullSink).unwrap();
    let l = sim.ledger().clone();
    // 25 W for 1 s.
    assert!((l.supplied - 25.0).abs() < 1e-9, "{l:?}");
    assert!(l.closure_error().abs() < 1e-9, "{l:?}");
}

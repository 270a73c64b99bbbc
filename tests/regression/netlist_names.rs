//! Guards two naming rules of `A` elements: a node may share a component
//! type's name (the type is the last word naming one, so `Ag wheel 0 gear`
//! is a gear between nodes `wheel` and `0`), and an `A` element's
//! quantities may be printed without its letter (`veh.speed` for `Aveh`)
//! when no component has the bare name.

use rcfsim::core::prelude::*;
use rcfsim::lib::Registry;
use rcfsim::run::{prepare, Overrides};

#[test]
fn node_named_like_a_type_and_quantities_without_the_letter() {
    let dir = std::env::temp_dir().join(format!("rcfsim-names-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let deck = dir.join("names.cir");
    std::fs::write(
        &deck,
        "names\n\
         Aw inertia 0 speed_source value=10\n\
         Ag inertia wheel gear ratio=2\n\
         Ad wheel 0 damper d=3\n\
         .tran 0.1 0.2\n\
         .print tran d.tau ad.w v(wheel)\n\
         .end\n",
    )
    .unwrap();
    let mut p =
        prepare(&deck, &Overrides::default(), &Registry::builtin()).unwrap_or_else(|f| panic!("{}", f.message()));
    let (spec, _) = p.deck.analyses.tran.clone().unwrap();
    let mut s = MemorySink::default();
    p.sim.tran(&spec, &p.columns, &mut s).unwrap();
    // ω_wheel = 10/2 = 5 rad/s, the damper takes 3·5 = 15 N·m.
    let last = |n: &str| *s.column(n).unwrap().last().unwrap();
    assert!((last("v(wheel)") - 5.0).abs() < 1e-12);
    assert!((last("d.tau") - 15.0).abs() < 1e-9, "{}", last("d.tau"));
    assert!((last("ad.w") - 5.0).abs() < 1e-12);
}

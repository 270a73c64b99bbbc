use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::sources::*;

#[test]
fn rc_charge() {
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["in", "0"]).unwrap();
    c.add(Resistor::new("R1", 1e3).unwrap(), &["in", "out"]).unwrap();
    c.add(Capacitor::new("C1", 1e-6, Some(0.0)).unwrap(), &["out", "0"]).unwrap();
    let mut sim = c.build(Options::default()).unwrap();
    let cols = vec![sim.column("v(out)").unwrap(), sim.column("i(v1)").unwrap()];
    let mut sink = MemorySink::default();
    let st = sim.tran(&TranSpec::fixed(1e-5, 5e-3).uic(), &cols, &mut sink).unwrap();
    let v = sink.column("v(out)").unwrap();
    for (t, v) in sink.time.iter().zip(&v).step_by(50) {
        println!("{t:e} {v} {}", 1.0 - (-t / 1e-3f64).exp());
    }
    println!("{st:?}");
    let last = *v.last().unwrap();
    assert!((last - (1.0 - (-5.0f64).exp())).abs() < 1e-4);
}

use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::sources::*;
fn main() {
    let n = 10_000;
    let mut c = Circuit::new();
    let w = Waveform::Sin {
        vo: 0.0,
        va: 1.0,
        freq: 1e8,
        td: 0.0,
        theta: 0.0,
        phase: 0.0,
    };
    c.add(VoltageSource::new("V1", w).unwrap(), &["n0", "0"]).unwrap();
    for k in 1..=n {
        let (a, b) = (format!("n{}", k - 1), format!("n{k}"));
        c.add(Resistor::new(&format!("R{k}"), 10.0).unwrap(), &[&a, &b])
            .unwrap();
        c.add(Capacitor::new(&format!("C{k}"), 1e-12, None).unwrap(), &[&b, "0"])
            .unwrap();
    }
    let mut s = c
        .build(Options {
            solver: SolverKind::Sparse,
            ..Options::default()
        })
        .unwrap();
    let cols = vec![s.all_node_columns().remove(0)];
    let t = std::time::Instant::now();
    s.tran(&TranSpec::fixed(1e-10, 1e-10 * 5000.0), &cols, &mut NullSink)
        .unwrap();
    println!("{:?} per step, {:?}", t.elapsed() / 5000, s.stats().factorizations);
}

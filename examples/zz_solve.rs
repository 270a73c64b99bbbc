use rcfsim::core::linsolve::LinearSolver;
use rcfsim::core::prelude::*;
use rcfsim::lib::electrical::basic::*;
use rcfsim::lib::electrical::sources::*;
fn main() {
    let n = 10_000usize;
    let mut c = Circuit::new();
    c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["n0", "0"]).unwrap();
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
    s.op().unwrap();
    let p = s.pattern().clone();
    let v = s.matrix_values().to_vec();
    let mut lu = rcfsim::core::linsolve::SparseLu::default();
    lu.analyze(&p).unwrap();
    lu.factor(&p, &v).unwrap();
    println!("simplicial {} nd {}", lu.is_simplicial(), lu.uses_nested_dissection());
    let mut b = vec![1.0; p.n];
    let t = std::time::Instant::now();
    for _ in 0..2000 {
        lu.solve(&mut b);
    }
    println!("solve {:?}", t.elapsed() / 2000);
}

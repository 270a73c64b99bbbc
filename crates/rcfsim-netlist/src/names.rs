//! Output names as a netlist writes them (`.print` items), resolved
//! through the simulator's structured lookups:
//!
//! | name | column |
//! | --- | --- |
//! | `v(a)` | node `a` ([`Simulator::node_column`]) |
//! | `v(a,b)` | `v(a) − v(b)` ([`Simulator::difference_column`]) |
//! | `i(x)` | quantity `i` of component `x` ([`Simulator::quantity_column`]) |
//! | `x.q` | quantity `q` of `x`, else the unknown named `x.q` ([`Simulator::internal_column`]) |
//! | `a` | node `a` |
//!
//! Names are case-insensitive and blanks are ignored; the column is named
//! by the item in lower case without blanks (`v(a)` for a bare `a`).
//!
//! ```
//! use rcfsim_core::prelude::*;
//! use rcfsim_lib::electrical::{basic::Resistor, sources::VoltageSource};
//! use rcfsim_netlist::names::ColumnByName;
//!
//! let mut c = Circuit::new();
//! c.add(VoltageSource::dc("V1", 1.0).unwrap(), &["in", "0"]).unwrap();
//! c.add(Resistor::new("R1", 1e3).unwrap(), &["in", "0"]).unwrap();
//! let sim = c.build(Options::default()).unwrap();
//! assert_eq!(sim.column("V(In)").unwrap().name, "v(in)");
//! assert!(sim.column("i(r9)").is_err());
//! ```

use rcfsim_core::record::Column;
use rcfsim_core::sim::LookupError;
use rcfsim_core::Simulator;

/// Resolve an output name to a [`Column`]; the error is a message for the
/// user (`.print` prefixes it with the item's location).
pub trait ColumnByName {
    /// The column for `spec`: `v(node)`, `v(a,b)`, `i(name)`,
    /// `name.quantity`, or a bare node name.
    fn column(&self, spec: &str) -> Result<Column, String>;

    /// [`column`](ColumnByName::column) with the netlist's naming rule for
    /// `A` elements: `veh.speed` names `Aveh` when no component is called
    /// `veh` (what `.print` and `.meas` items see).
    fn print_column(&self, item: &str) -> Result<Column, String>;
}

impl ColumnByName for Simulator {
    fn column(&self, spec: &str) -> Result<Column, String> {
        let s = spec.trim().to_ascii_lowercase().replace(' ', "");
        let named = |c: Column| Column { name: s.clone(), ..c };
        let inner = |p: &str| -> Option<String> {
            s.strip_prefix(p)
                .and_then(|r| r.strip_prefix('('))
                .and_then(|r| r.strip_suffix(')'))
                .map(str::to_string)
        };
        if let Some(args) = inner("v") {
            let parts: Vec<&str> = args.split(',').collect();
            let in_spec = |e: LookupError| format!("{e} in '{spec}'");
            return match parts.as_slice() {
                [a] => self.node_column(a).map(named).map_err(in_spec),
                [a, b] => self.difference_column(a, b).map(named).map_err(in_spec),
                _ => Err(format!("'{spec}': v() takes one or two nodes")),
            };
        }
        if let Some(c) = inner("i") {
            return self.quantity_column(&c, "i").map(named).map_err(|e| e.to_string());
        }
        if let Some((c, q)) = s.split_once('.') {
            // A named quantity first, then an internal unknown `comp.internal`.
            let quantity = self.component_index(c).map(|_| self.quantity_column(c, q));
            if let Some(Ok(col)) = quantity {
                return Ok(named(col));
            }
            if let Ok(col) = self.internal_column(&s) {
                return Ok(named(col));
            }
            if let Some(Err(e)) = quantity {
                return Err(e.to_string());
            }
        }
        if let Ok(col) = self.node_column(&s) {
            return Ok(col);
        }
        Err(format!(
            "'{spec}' is neither a node, a v(...)/i(...) item nor a component quantity"
        ))
    }

    fn print_column(&self, item: &str) -> Result<Column, String> {
        let lower = item.to_ascii_lowercase();
        if let Some((c, q)) = lower.split_once('.') {
            let prefixed = format!("a{c}");
            if !c.contains('(') && self.component_index(c).is_none() && self.component_index(&prefixed).is_some() {
                return self.column(&format!("{prefixed}.{q}"));
            }
        }
        self.column(item)
    }
}

#[cfg(test)]
mod tests {
    use super::ColumnByName;
    use rcfsim_core::prelude::*;
    use rcfsim_core::record::Probe;
    use rcfsim_lib::electrical::basic::{Capacitor, Inductor, Resistor};
    use rcfsim_lib::electrical::sources::VoltageSource;

    /// 2 V over R1 = 1 kΩ into `mid`, R2 = 3 kΩ and L1 to ground; C1 across
    /// R2. At the operating point L1 shorts `mid`: 2 mA through R1 and L1.
    fn sim() -> Simulator {
        let mut c = Circuit::new();
        c.add(VoltageSource::dc("V1", 2.0).unwrap(), &["In", "0"]).unwrap();
        c.add(Resistor::new("R1", 1e3).unwrap(), &["In", "mid"]).unwrap();
        c.add(Resistor::new("R2", 3e3).unwrap(), &["mid", "0"]).unwrap();
        c.add(Capacitor::new("C1", 1e-6, None).unwrap(), &["mid", "0"]).unwrap();
        c.add(Inductor::new("L1", 1e-3, None).unwrap(), &["mid", "0"]).unwrap();
        let mut s = c.build(Options::default()).unwrap();
        s.op().unwrap();
        s
    }

    /// Every form resolves to the structured lookup's probe, named by the
    /// item in lower case, and reads the operating point's values.
    #[test]
    fn every_form_of_name() {
        let s = sim();
        let col = |n: &str| s.column(n).unwrap_or_else(|e| panic!("{n}: {e}"));
        let node = |n: &str| Probe::Unknown(s.node(n).unwrap());
        assert_eq!(col(" V( IN ) ").name, "v(in)");
        assert_eq!(col("v(in)").probe, node("in"));
        assert_eq!(col("In").name, "v(in)");
        assert_eq!(col("In").probe, node("in"));
        let d = col("v(in,mid)");
        assert_eq!(
            d.probe,
            Probe::Difference(s.node("in").unwrap(), s.node("mid").unwrap())
        );
        assert!((s.probe(&d) - 2.0).abs() < 1e-6, "{}", s.probe(&d));
        let i = col("I(R1)");
        assert_eq!(i.name, "i(r1)");
        assert!((s.probe(&i) - 2e-3).abs() < 1e-9, "{}", s.probe(&i));
        assert_eq!(col("r1.i").probe, i.probe);
        // `l1.i` is the inductor's quantity (checked first) and its branch
        // unknown: both read 2 mA.
        assert!((s.probe(&col("l1.i")) - 2e-3).abs() < 1e-9);
        assert_eq!(col("v1.i").name, "v1.i");
    }

    /// The messages the CLI shows (`tests/cli.rs` and `tests/malformed/`
    /// hold the same texts).
    #[test]
    fn error_messages() {
        let s = sim();
        let err = |n: &str| s.column(n).unwrap_err();
        assert_eq!(err("v(nowhere)"), "unknown node 'nowhere' in 'v(nowhere)'");
        assert_eq!(err("v(in,x)"), "unknown node 'x' in 'v(in,x)'");
        assert_eq!(err("v(a,b,c)"), "'v(a,b,c)': v() takes one or two nodes");
        assert_eq!(err("i(r9)"), "unknown component 'r9'");
        assert!(err("r1.power2").starts_with("component 'R1' has no quantity 'power2' (it has: i"));
        assert_eq!(
            err("nowhere"),
            "'nowhere' is neither a node, a v(...)/i(...) item nor a component quantity"
        );
    }
}

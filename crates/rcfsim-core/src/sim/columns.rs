//! Structured output lookups: a [`Column`] for a node, a difference of two
//! nodes, a component's quantity or an unknown by its plain name. Parsing
//! names such as `v(a,b)` or `i(r1)` is the netlist's business
//! (`rcfsim_netlist::names`); the core only resolves what is already
//! taken apart.

use crate::error::SimError;
use crate::group::Components;
use crate::matrix::Unknown;
use crate::record::{Column, Probe};
use crate::sim::{Simulator, UnknownInfo, UnknownKind};

/// The error for column `c` holding a value that is not finite at `time`:
/// named as written, with the node or the component it reads.
pub(crate) fn non_finite_output(time: f64, c: &Column, unknowns: &[UnknownInfo], comps: &Components) -> SimError {
    let label = |u: Unknown| {
        unknowns
            .get(u.0 as usize)
            .map_or_else(|| "the reference".to_string(), |i| i.label())
    };
    let what = match c.probe {
        Probe::Unknown(u) => label(u),
        Probe::Difference(a, b) => format!("{} minus {}", label(a), label(b)),
        Probe::Quantity { component, .. } => format!("a quantity of component '{}'", comps.get(component).name()),
    };
    SimError::NonFinite {
        time,
        unknown: format!("output '{}' ({what})", c.name),
    }
}

/// Why a column lookup failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LookupError {
    /// No node of that name.
    #[error("unknown node '{0}'")]
    UnknownNode(String),
    /// No component of that name.
    #[error("unknown component '{0}'")]
    UnknownComponent(String),
    /// The component has no quantity of that name.
    #[error("component '{component}' has no quantity '{quantity}' (it has: {})", available.join(", "))]
    NoQuantity {
        /// The component's name as declared.
        component: String,
        /// The quantity asked for.
        quantity: String,
        /// Its quantities.
        available: Vec<&'static str>,
    },
    /// No unknown of that plain name.
    #[error("no unknown named '{0}'")]
    NoUnknown(String),
}

impl Simulator {
    /// The unknown of node `name` (case-insensitive), or the reference.
    fn node_or_err(&self, name: &str) -> Result<Unknown, LookupError> {
        self.node(name)
            .ok_or_else(|| LookupError::UnknownNode(name.to_string()))
    }

    /// Node `name`'s across variable, named `v(name)` (lower case).
    pub fn node_column(&self, name: &str) -> Result<Column, LookupError> {
        Ok(Column {
            name: format!("v({})", name.to_ascii_lowercase()),
            probe: Probe::Unknown(self.node_or_err(name)?),
        })
    }

    /// `x(a) − x(b)`, named `v(a,b)` (lower case).
    pub fn difference_column(&self, a: &str, b: &str) -> Result<Column, LookupError> {
        Ok(Column {
            name: format!("v({},{})", a.to_ascii_lowercase(), b.to_ascii_lowercase()),
            probe: Probe::Difference(self.node_or_err(a)?, self.node_or_err(b)?),
        })
    }

    /// Quantity `quantity` of component `component` (both
    /// case-insensitive), named `component.quantity` (lower case).
    pub fn quantity_column(&self, component: &str, quantity: &str) -> Result<Column, LookupError> {
        let ci = self
            .component_index(component)
            .ok_or_else(|| LookupError::UnknownComponent(component.to_string()))?;
        let qs = self.comps.get(ci).quantities();
        let k = qs
            .iter()
            .position(|d| d.name.eq_ignore_ascii_case(quantity))
            .ok_or_else(|| LookupError::NoQuantity {
                component: self.comps.get(ci).name().to_string(),
                quantity: quantity.to_string(),
                available: qs.iter().map(|d| d.name).collect(),
            })?;
        Ok(Column {
            name: format!("{}.{}", component.to_ascii_lowercase(), quantity.to_ascii_lowercase()),
            probe: Probe::Quantity {
                component: ci,
                quantity: k,
            },
        })
    }

    /// The unknown whose plain name ([`UnknownInfo::name`](crate::sim::UnknownInfo::name))
    /// is `name` in lower case: an internal unknown `l1.i` (component names
    /// lower-cased), or a node whose name is written in lower case.
    pub fn internal_column(&self, name: &str) -> Result<Column, LookupError> {
        let lower = name.to_ascii_lowercase();
        let i = self
            .unknown_names
            .find(
                self.unknowns.len(),
                |i| Some(self.unknowns[i].name.as_str()),
                &lower,
                true,
            )
            .ok_or_else(|| LookupError::NoUnknown(lower.clone()))?;
        Ok(Column {
            name: lower,
            probe: Probe::Unknown(Unknown(i as u32)),
        })
    }

    /// One column per node (`v(NODE)`), the default output.
    pub fn all_node_columns(&self) -> Vec<Column> {
        self.unknowns
            .iter()
            .enumerate()
            .filter(|(_, u)| matches!(u.kind, UnknownKind::Node(_)))
            .map(|(i, u)| Column {
                name: format!("v({})", u.name.to_ascii_lowercase()),
                probe: Probe::Unknown(Unknown(i as u32)),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::testkit::{Capacitor, Resistor, VoltageSource};
    use crate::sim::Options;
    use crate::Circuit;

    fn sim() -> Simulator {
        let mut c = Circuit::new();
        c.add(VoltageSource::new("V1", 2.0), &["In", "0"]).unwrap();
        c.add(Resistor::new("r1", 1e3), &["In", "mid"]).unwrap();
        c.add(Resistor::new("r2", 3e3), &["mid", "gnd"]).unwrap();
        c.add(Capacitor::new("c1", 1e-6), &["mid", "0"]).unwrap();
        let mut s = c.build(Options::default()).unwrap();
        s.op().unwrap();
        s
    }

    /// Each lookup resolves to the probe that reads the right value of the
    /// divider (2 V over 1 kΩ + 3 kΩ: 1.5 V at `mid`, 0.5 mA; gmin at the
    /// operating point moves these by ~1e-9).
    #[test]
    fn lookups_read_the_divider() {
        let s = sim();
        let v = |c: Column| s.probe(&c);
        assert_eq!(s.node_column("IN").unwrap().name, "v(in)");
        assert!((v(s.node_column("mid").unwrap()) - 1.5).abs() < 1e-8);
        assert_eq!(s.node_column("gnd").unwrap().probe, Probe::Unknown(Unknown::GROUND));
        let d = s.difference_column("in", "MID").unwrap();
        assert_eq!(d.name, "v(in,mid)");
        assert!((v(d) - 0.5).abs() < 1e-8);
        // The source's branch current: 0.5 mA flows into its + terminal.
        let i = s.internal_column("v1.i").unwrap();
        assert_eq!(i.name, "v1.i");
        assert!((v(i).abs() - 0.5e-3).abs() < 1e-11);
    }

    /// The errors name what was missing, and what a component does have.
    #[test]
    fn lookup_errors() {
        let s = sim();
        assert_eq!(
            s.node_column("nowhere").unwrap_err().to_string(),
            "unknown node 'nowhere'"
        );
        assert_eq!(
            s.difference_column("in", "x").unwrap_err(),
            LookupError::UnknownNode("x".into())
        );
        assert_eq!(
            s.quantity_column("r9", "i").unwrap_err().to_string(),
            "unknown component 'r9'"
        );
        // The test components declare no quantities.
        assert_eq!(
            s.quantity_column("v1", "p").unwrap_err().to_string(),
            "component 'V1' has no quantity 'p' (it has: )"
        );
        assert!(s.internal_column("r1.i").is_err());
    }
}

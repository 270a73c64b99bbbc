//! Building a circuit: nodes by name, components connected to them, then
//! elaboration into a [`Simulator`].

use crate::component::{Component, OtherComponent, Setup, TerminalDecl};
use crate::domain::{Domain, Nature};
use crate::error::BuildError;
use crate::group::Components;
use crate::instance::Unwired;
use crate::integrate::StateStore;
use crate::linsolve::{make_solver, FactorError};
use crate::matrix::{PatternBuilder, Unknown};
// The reference-node names live with `Unknown::GROUND`, below the simulator;
// re-exported here where they were first declared.
pub use crate::matrix::{is_ground, GROUND_NAMES};
use crate::sim::{Options, Simulator, UnknownInfo, UnknownKind};
use std::collections::HashMap;

#[derive(Debug, Clone)]
pub(crate) struct NodeInfo {
    pub name: String,
    pub domain: Domain,
    /// `component.terminal` that first fixed the domain.
    pub first: String,
}

/// A circuit under construction.
#[derive(Default)]
pub struct Circuit {
    pub(crate) nodes: Vec<NodeInfo>,
    node_map: HashMap<String, usize>,
    pub(crate) comps: Vec<Box<dyn Unwired>>,
    comp_map: HashMap<String, usize>,
    pub(crate) conns: Vec<Vec<Option<usize>>>,
}

impl Circuit {
    /// An empty circuit.
    pub fn new() -> Self {
        Self::default()
    }

    /// Connect `component` to `nodes` (one per present terminal, in order).
    /// Node names are case-insensitive; `0` and `gnd` are the reference
    /// node. Returns the component's index (insertion order).
    pub fn add<C: Component>(&mut self, component: C, nodes: &[&str]) -> Result<usize, BuildError> {
        let conn = self.connect(component.name(), Component::terminals(&component), nodes)?;
        let id = self.comps.len();
        self.comp_map.insert(component.name().to_ascii_lowercase(), id);
        self.comps.push(Box::new(component));
        self.conns.push(conn);
        Ok(id)
    }

    /// Check the name, terminal count and domains; create nodes.
    fn connect(
        &mut self,
        name: &str,
        terms: &[TerminalDecl],
        nodes: &[&str],
    ) -> Result<Vec<Option<usize>>, BuildError> {
        let name = name.to_string();
        let key = name.to_ascii_lowercase();
        if self.comp_map.contains_key(&key) {
            return Err(BuildError::DuplicateComponent(name));
        }
        if terms.len() != nodes.len() {
            return Err(BuildError::TerminalCount {
                component: name,
                expected: terms.len(),
                terminals: terms.iter().map(|t| t.name).collect::<Vec<_>>().join(", "),
                given: nodes.len(),
            });
        }
        let mut conn = Vec::with_capacity(nodes.len());
        for (t, node) in terms.iter().zip(nodes) {
            if is_ground(node) {
                conn.push(None);
                continue;
            }
            let nkey = node.to_ascii_lowercase();
            let tname = format!("{}.{}", name, t.name);
            let idx = match self.node_map.get(&nkey) {
                Some(&i) => {
                    let info = &self.nodes[i];
                    if info.domain != t.domain {
                        return Err(BuildError::DomainMismatch {
                            node: info.name.clone(),
                            first: info.first.clone(),
                            first_domain: info.domain,
                            second: tname,
                            second_domain: t.domain,
                        });
                    }
                    i
                }
                None => {
                    let i = self.nodes.len();
                    self.nodes.push(NodeInfo {
                        name: node.to_string(),
                        domain: t.domain,
                        first: tname,
                    });
                    self.node_map.insert(nkey, i);
                    i
                }
            };
            conn.push(Some(idx));
        }
        Ok(conn)
    }

    /// Number of components added so far.
    pub fn component_count(&self) -> usize {
        self.comps.len()
    }

    /// Name of component `index` (insertion order).
    pub fn component_name(&self, index: usize) -> &str {
        self.comps[index].name()
    }

    /// Index of a component by name (case-insensitive).
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.comp_map.get(&name.to_ascii_lowercase()).copied()
    }

    /// Node names in order of first connection.
    pub fn node_names(&self) -> impl Iterator<Item = &str> {
        self.nodes.iter().map(|n| n.name.as_str())
    }

    /// Number of nodes (not counting the reference).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Nodes per domain.
    pub fn nodes_per_domain(&self) -> Vec<(Domain, usize)> {
        Domain::ALL
            .iter()
            .map(|&d| (d, self.nodes.iter().filter(|n| n.domain == d).count()))
            .filter(|&(_, c)| c > 0)
            .collect()
    }

    /// Elaborate: number the unknowns, reserve slots and states, build the
    /// sparsity pattern and analyse it.
    pub fn build(self, opts: Options) -> Result<Simulator, BuildError> {
        let Circuit {
            nodes,
            comps,
            comp_map,
            conns,
            ..
        } = self;
        let mut unknowns: Vec<UnknownInfo> = nodes
            .iter()
            .enumerate()
            .map(|(i, n)| UnknownInfo {
                label: format!("node '{}'", n.name),
                name: n.name.clone(),
                nature: Nature::across(n.domain),
                kind: UnknownKind::Node(i),
            })
            .collect();
        let term_unknowns: Vec<Vec<Unknown>> = conns
            .iter()
            .map(|c| {
                c.iter()
                    .map(|n| n.map_or(Unknown::GROUND, |i| Unknown(i as u32)))
                    .collect()
            })
            .collect();
        let mut int_unknowns: Vec<Vec<Unknown>> = Vec::with_capacity(comps.len());
        for (ci, c) in comps.iter().enumerate() {
            let mut v = Vec::new();
            for (k, d) in c.descriptor().internals.iter().enumerate() {
                v.push(Unknown(unknowns.len() as u32));
                unknowns.push(UnknownInfo {
                    label: format!(
                        "'{}.{}' of component '{}'",
                        c.name().to_ascii_lowercase(),
                        d.name,
                        c.name()
                    ),
                    name: format!("{}.{}", c.name().to_ascii_lowercase(), d.name),
                    nature: d.nature,
                    kind: UnknownKind::Internal(ci, k),
                });
            }
            int_unknowns.push(v);
        }
        let n = unknowns.len();
        let mut pattern = PatternBuilder::default();
        let mut store = StateStore::new();
        let mut wirings = Vec::with_capacity(comps.len());
        for (ci, c) in comps.iter().enumerate() {
            let lookup = |name: &str| -> Option<OtherComponent<'_>> {
                let &i = comp_map.get(&name.to_ascii_lowercase())?;
                (i != ci).then(|| OtherComponent {
                    descriptor: comps[i].descriptor(),
                    internals: &int_unknowns[i],
                    component: comps[i].as_any(),
                })
            };
            let mut s = Setup {
                index: ci,
                terminals: &term_unknowns[ci],
                terminal_decls: c.terminals(),
                internals: &int_unknowns[ci],
                pattern: &mut pattern,
                store: &mut store,
                lookup: &lookup,
            };
            wirings.push(c.setup(&mut s)?);
        }
        let mut wired = Components::default();
        for (c, w) in comps.into_iter().zip(wirings) {
            c.wire(w, &mut wired);
        }
        let comps = wired;
        let pattern = pattern.build(n);
        let mut solver = make_solver(opts.solver, n);
        solver.analyze(&pattern).map_err(|e| match e {
            FactorError::Singular { .. } | FactorError::Backend => {
                BuildError::Solver("symbolic analysis failed".to_string())
            }
        })?;
        Ok(Simulator::new(comps, unknowns, pattern, solver, store, opts))
    }
}

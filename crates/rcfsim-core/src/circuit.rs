//! Building a circuit: nodes by name, components connected to them, then
//! elaboration into a [`Simulator`].

use crate::component::{Component, OtherComponent, Setup};
use crate::domain::{Domain, Nature};
use crate::error::BuildError;
use crate::group::Components;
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
    pub(crate) comps: Components,
    comp_map: HashMap<String, usize>,
    pub(crate) conns: Vec<Vec<Option<usize>>>,
}

impl Circuit {
    /// An empty circuit.
    pub fn new() -> Self {
        Self::default()
    }

    /// Connect `component` to `nodes` (one per terminal, in order). Node
    /// names are case-insensitive; `0` and `gnd` are the reference node.
    /// Components of one type are stored together (see [`Components`]).
    pub fn add<T: Component + 'static>(&mut self, component: T, nodes: &[&str]) -> Result<usize, BuildError> {
        let conn = self.connect(&component, nodes)?;
        let id = self.comps.push(component);
        self.finish_add(id, conn);
        Ok(id)
    }

    /// [`Circuit::add`] for a boxed component (stored apart from the typed
    /// groups; each call dispatches dynamically).
    pub fn add_boxed(&mut self, component: Box<dyn Component>, nodes: &[&str]) -> Result<usize, BuildError> {
        let conn = self.connect(component.as_ref(), nodes)?;
        let id = self.comps.push_boxed(component);
        self.finish_add(id, conn);
        Ok(id)
    }

    fn finish_add(&mut self, id: usize, conn: Vec<Option<usize>>) {
        self.comp_map.insert(self.comps.get(id).name().to_ascii_lowercase(), id);
        self.conns.push(conn);
    }

    /// Check the name, terminal count and domains; create nodes.
    fn connect(&mut self, component: &dyn Component, nodes: &[&str]) -> Result<Vec<Option<usize>>, BuildError> {
        let name = component.name().to_string();
        let key = name.to_ascii_lowercase();
        if self.comp_map.contains_key(&key) {
            return Err(BuildError::DuplicateComponent(name));
        }
        let terms = component.terminals();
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

    /// The components added so far.
    pub fn components(&self) -> &Components {
        &self.comps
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
            for (k, d) in c.internals().iter().enumerate() {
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
        let mut comps = comps;
        // What a component may learn of another at setup, taken beforehand.
        let infos: Vec<(&'static str, Vec<(&'static str, f64)>)> =
            comps.iter().map(|c| (c.type_name(), c.params())).collect();
        for ci in 0..comps.len() {
            let lookup = |name: &str| -> Option<OtherComponent<'_>> {
                let &i = comp_map.get(&name.to_ascii_lowercase())?;
                (i != ci).then(|| OtherComponent {
                    type_name: infos[i].0,
                    internals: &int_unknowns[i],
                    params: &infos[i].1,
                })
            };
            let mut s = Setup {
                index: ci,
                terminals: &term_unknowns[ci],
                internals: &int_unknowns[ci],
                pattern: &mut pattern,
                store: &mut store,
                lookup: &lookup,
            };
            comps.get_mut(ci).setup(&mut s)?;
        }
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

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
use crate::name_table::NameTable;
use std::sync::Arc;
// The reference-node names live with `Unknown::GROUND`, below the simulator;
// re-exported here where they were first declared.
pub use crate::matrix::{is_ground, GROUND_NAMES};
use crate::sim::{Options, Simulator, UnknownInfo, UnknownKind};

#[derive(Debug, Clone)]
pub(crate) struct NodeInfo {
    pub domain: Domain,
    /// The terminal that first fixed the domain: (component, terminal).
    pub first: (u32, u32),
}

/// The reference node in [`Circuit`]'s connection list.
const GROUND: u32 = u32::MAX;

/// A circuit under construction.
#[derive(Default)]
pub struct Circuit {
    pub(crate) nodes: Vec<NodeInfo>,
    /// Node names as first written, numbered as `nodes`.
    node_names: NameTable,
    pub(crate) comps: Vec<Box<dyn Unwired>>,
    /// Shared with whoever keeps the names past [`Circuit::build`] (the
    /// elaborator, to locate errors): copied only if changed while shared.
    comp_names: Arc<NameTable>,
    /// Node of every terminal, component after component (`GROUND` for the
    /// reference); component `i`'s are `conn_nodes[conn_start[i]..conn_start[i + 1]]`.
    conn_nodes: Vec<u32>,
    conn_start: Vec<u32>,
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
        let (id, added) = Arc::make_mut(&mut self.comp_names).insert(component.name());
        if !added {
            return Err(BuildError::DuplicateComponent(component.name().to_string()));
        }
        if let Err(e) = self.connect(component.name(), Component::terminals(&component), nodes) {
            Arc::make_mut(&mut self.comp_names).pop();
            return Err(e);
        }
        self.comps.push(Box::new(component));
        Ok(id)
    }

    /// Check the terminal count and domains; create nodes and record the
    /// connections.
    fn connect(&mut self, name: &str, terms: &[TerminalDecl], nodes: &[&str]) -> Result<(), BuildError> {
        if terms.len() != nodes.len() {
            return Err(BuildError::TerminalCount {
                component: name.to_string(),
                expected: terms.len(),
                terminals: terms.iter().map(|t| t.name).collect::<Vec<_>>().join(", "),
                given: nodes.len(),
            });
        }
        if self.conn_start.is_empty() {
            self.conn_start.push(0);
        }
        let ci = self.comps.len() as u32;
        let old_conns = self.conn_nodes.len();
        for (ti, (t, node)) in terms.iter().zip(nodes).enumerate() {
            if is_ground(node) {
                self.conn_nodes.push(GROUND);
                continue;
            }
            let (i, added) = self.node_names.insert(node);
            if added {
                self.nodes.push(NodeInfo {
                    domain: t.domain,
                    first: (ci, ti as u32),
                });
            } else {
                let info = &self.nodes[i];
                if info.domain != t.domain {
                    let e = BuildError::DomainMismatch {
                        node: self.node_names.name(i).to_string(),
                        first: self.terminal_label(info.first, name, terms),
                        first_domain: info.domain,
                        second: format!("{}.{}", name, t.name),
                        second_domain: t.domain,
                    };
                    // Nodes created so far stay, as they always did.
                    self.conn_nodes.truncate(old_conns);
                    return Err(e);
                }
            }
            self.conn_nodes.push(i as u32);
        }
        self.conn_start.push(self.conn_nodes.len() as u32);
        Ok(())
    }

    /// `component.terminal` for terminal `(ci, t)`; `ci` may be the
    /// component being connected (`name`, `terms`), not yet added.
    fn terminal_label(&self, (ci, t): (u32, u32), name: &str, terms: &[TerminalDecl]) -> String {
        match self.comps.get(ci as usize) {
            Some(c) => format!("{}.{}", c.name(), c.terminals()[t as usize].name),
            None => format!("{}.{}", name, terms[t as usize].name),
        }
    }

    /// The nodes of component `ci`'s terminals in order, `None` for the
    /// reference.
    pub fn terminal_nodes(&self, ci: usize) -> impl Iterator<Item = Option<usize>> + '_ {
        let (a, b) = (self.conn_start[ci] as usize, self.conn_start[ci + 1] as usize);
        self.conn_nodes[a..b]
            .iter()
            .map(|&n| (n != GROUND).then_some(n as usize))
    }

    /// The node of terminal `t` of component `ci`, `None` for the reference.
    pub(crate) fn terminal_node(&self, ci: usize, t: usize) -> Option<usize> {
        let n = self.conn_nodes[self.conn_start[ci] as usize + t];
        (n != GROUND).then_some(n as usize)
    }

    /// Name of node `i` as first written.
    pub fn node_name(&self, i: usize) -> &str {
        self.node_names.name(i)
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
        self.comp_names.get(name)
    }

    /// The components' names, numbered as the components (shared, not
    /// copied).
    pub fn component_names(&self) -> Arc<NameTable> {
        Arc::clone(&self.comp_names)
    }

    /// Index of a node by name (case-insensitive; `None` for the reference).
    pub fn node_index(&self, name: &str) -> Option<usize> {
        self.node_names.get(name)
    }

    /// Node names in order of first connection.
    pub fn node_names(&self) -> impl Iterator<Item = &str> {
        (0..self.nodes.len()).map(|i| self.node_names.name(i))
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
        let mut unknowns: Vec<UnknownInfo> = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| UnknownInfo {
                name: self.node_names.name(i).to_string(),
                nature: Nature::across(n.domain),
                kind: UnknownKind::Node(i),
                owner: None,
            })
            .collect();
        let Circuit {
            comps,
            comp_names,
            conn_nodes,
            conn_start,
            ..
        } = self;
        // The terminals' unknowns, flat as the connections (GROUND is
        // Unknown::GROUND's number).
        let term_unknowns: Vec<Unknown> = conn_nodes.into_iter().map(Unknown).collect();
        let terminals = |ci: usize| &term_unknowns[conn_start[ci] as usize..conn_start[ci + 1] as usize];
        // Internal unknowns follow the nodes, component after component:
        // component `ci`'s are `int_unknowns[int_start[ci]..int_start[ci + 1]]`.
        let (mut int_unknowns, mut int_start) = (Vec::new(), Vec::with_capacity(comps.len() + 1));
        int_start.push(0);
        for (ci, c) in comps.iter().enumerate() {
            for (k, d) in c.descriptor().internals.iter().enumerate() {
                int_unknowns.push(Unknown(unknowns.len() as u32));
                unknowns.push(UnknownInfo {
                    name: format!("{}.{}", c.name().to_ascii_lowercase(), d.name),
                    nature: d.nature,
                    kind: UnknownKind::Internal(ci, k),
                    owner: Some(c.name().to_string()),
                });
            }
            int_start.push(int_unknowns.len());
        }
        let internals = |ci: usize| &int_unknowns[int_start[ci]..int_start[ci + 1]];
        let n = unknowns.len();
        let mut pattern = PatternBuilder::default();
        let mut store = StateStore::new();
        // Each component is wired as soon as its setup returns; a lookup of
        // another finds it wired (before) or still waiting (after).
        let mut waiting: Vec<Option<Box<dyn Unwired>>> = comps.into_iter().map(Some).collect();
        let mut wired = Components::default();
        for ci in 0..waiting.len() {
            let Some(c) = waiting[ci].take() else { continue };
            let wiring = {
                let lookup = |name: &str| -> Option<OtherComponent<'_>> {
                    let i = comp_names.get(name).filter(|&i| i != ci)?;
                    let (descriptor, component) = match waiting.get(i) {
                        Some(Some(u)) => (u.descriptor(), u.as_any()),
                        _ => (wired.get(i).descriptor(), wired.get(i).as_any()),
                    };
                    Some(OtherComponent {
                        descriptor,
                        internals: internals(i),
                        component,
                    })
                };
                let mut s = Setup {
                    index: ci,
                    terminals: terminals(ci),
                    terminal_decls: c.terminals(),
                    internals: internals(ci),
                    pattern: &mut pattern,
                    store: &mut store,
                    lookup: &lookup,
                };
                c.setup(&mut s)?
            };
            c.wire(wiring, &mut wired);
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

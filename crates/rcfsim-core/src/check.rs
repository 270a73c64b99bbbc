//! Structural checks before a simulation: floating nodes, loops of ideal
//! across sources, cut-sets of through sources (and inductors under UIC).
//! They report the user's names; a failing check is bad input (exit 2).

use crate::circuit::Circuit;
use crate::component::BranchKind;
use crate::error::BuildError;

/// Union–find over node indices; the reference node is index `n`.
struct Dsu {
    parent: Vec<usize>,
}

impl Dsu {
    fn new(n: usize) -> Self {
        Dsu {
            parent: (0..n).collect(),
        }
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }
    /// Join; false if already joined.
    fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.parent[ra] = rb;
        true
    }
}

/// What the checks assume about the analysis.
#[derive(Debug, Clone, Copy, Default)]
pub struct CheckOptions {
    /// The transient starts from initial conditions (no operating point).
    pub uic: bool,
}

impl Circuit {
    /// Run the structural checks; the first problem found is returned.
    pub fn check(&self, opts: CheckOptions) -> Result<(), BuildError> {
        let n = self.nodes.len();
        let g = n; // the reference node
        let node_of = |ci: usize, t: usize| {
            if t == crate::component::Branch::REFERENCE {
                g
            } else {
                self.terminal_node(ci, t).unwrap_or(g)
            }
        };
        // Every component's branches in one list: `branches[start[ci]..start[ci + 1]]`.
        let (mut flat, mut start) = (Vec::new(), Vec::with_capacity(self.comps.len() + 1));
        start.push(0);
        for c in &self.comps {
            flat.extend(c.topology());
            start.push(flat.len());
        }
        let branches: Vec<&[crate::component::Branch]> = start.windows(2).map(|w| &flat[w[0]..w[1]]).collect();

        // Loops of ideal across sources (always singular), then with
        // inductors (singular at the operating point).
        let mut dsu = Dsu::new(n + 1);
        let mut loop_members: Vec<usize> = Vec::new();
        for (ci, bs) in branches.iter().enumerate() {
            for b in bs.iter().filter(|b| b.kind == BranchKind::AcrossSource) {
                loop_members.push(ci);
                if !dsu.union(node_of(ci, b.a), node_of(ci, b.b)) {
                    return Err(self.loop_error(ci, &loop_members, "ideal across sources (voltage sources, E, H)"));
                }
            }
        }
        if !opts.uic {
            for (ci, bs) in branches.iter().enumerate() {
                for b in bs.iter().filter(|b| b.kind == BranchKind::Inductive) {
                    loop_members.push(ci);
                    if !dsu.union(node_of(ci, b.a), node_of(ci, b.b)) {
                        return Err(self.loop_error(
                            ci,
                            &loop_members,
                            "ideal across sources and inductors (a short circuit at the operating point; \
                             use UIC or add resistance)",
                        ));
                    }
                }
            }
        }

        // Floating nodes: no path to the reference through anything but
        // through sources and sensing-only terminals.
        let mut dsu = Dsu::new(n + 1);
        for (ci, bs) in branches.iter().enumerate() {
            for b in bs.iter().filter(|b| b.kind != BranchKind::ThroughSource) {
                dsu.union(node_of(ci, b.a), node_of(ci, b.b));
            }
        }
        for i in 0..n {
            if dsu.find(i) != dsu.find(g) {
                return Err(BuildError::FloatingNode {
                    node: self.node_name(i).to_string(),
                    connections: self.connections_of(i),
                });
            }
        }

        // Without UIC the operating point needs a DC path from every node:
        // an island joined to the rest only by capacitive branches
        // (capacitors, heat capacitors, inertias to a free node) has no
        // defined potential. ngspice quietly adds GMIN; Xyce refuses.
        if !opts.uic {
            let mut dsu = Dsu::new(n + 1);
            for (ci, bs) in branches.iter().enumerate() {
                for b in bs
                    .iter()
                    .filter(|b| !matches!(b.kind, BranchKind::ThroughSource | BranchKind::Capacitive))
                {
                    dsu.union(node_of(ci, b.a), node_of(ci, b.b));
                }
            }
            if let Some(first) = (0..n).find(|&i| dsu.find(i) != dsu.find(g)) {
                let group = dsu.find(first);
                let island: Vec<usize> = (0..n).filter(|&i| dsu.find(i) == group).collect();
                let mut caps: Vec<String> = Vec::new();
                for (ci, bs) in branches.iter().enumerate() {
                    for b in bs.iter().filter(|b| b.kind == BranchKind::Capacitive) {
                        let (ra, rb) = (dsu.find(node_of(ci, b.a)), dsu.find(node_of(ci, b.b)));
                        let name = self.comps[ci].name();
                        if (ra == group) != (rb == group) && !caps.iter().any(|c| c == name) {
                            caps.push(name.to_string());
                        }
                    }
                }
                return Err(BuildError::NoDcPath {
                    node: self.node_name(first).to_string(),
                    nodes: quoted_list(island.iter().map(|&i| self.node_name(i))),
                    capacitors: quoted_list(caps.iter().map(String::as_str)),
                });
            }
        }

        // Under UIC, a cut-set of inductors and through sources fixes the
        // inductor currents: their initial conditions would contradict KCL.
        if opts.uic {
            let mut dsu = Dsu::new(n + 1);
            for (ci, bs) in branches.iter().enumerate() {
                for b in bs
                    .iter()
                    .filter(|b| !matches!(b.kind, BranchKind::ThroughSource | BranchKind::Inductive))
                {
                    dsu.union(node_of(ci, b.a), node_of(ci, b.b));
                }
            }
            for i in 0..n {
                if dsu.find(i) != dsu.find(g) {
                    let group = dsu.find(i);
                    let mut members: Vec<String> = Vec::new();
                    for (ci, bs) in branches.iter().enumerate() {
                        for b in bs.iter() {
                            let (ra, rb) = (dsu.find(node_of(ci, b.a)), dsu.find(node_of(ci, b.b)));
                            if (ra == group) != (rb == group) {
                                members.push(self.comps[ci].name().to_string());
                            }
                        }
                    }
                    members.dedup();
                    return Err(BuildError::CutSet {
                        node: self.node_name(i).to_string(),
                        components: members.join(", "),
                    });
                }
            }
        }
        Ok(())
    }

    fn connections_of(&self, node: usize) -> String {
        let mut v = Vec::new();
        for ci in 0..self.comps.len() {
            for (t, n) in self.terminal_nodes(ci).enumerate() {
                if n == Some(node) {
                    let c = &self.comps[ci];
                    v.push(format!("{}.{}", c.name(), c.terminals()[t].name));
                }
            }
        }
        v.join(", ")
    }

    fn loop_error(&self, closing: usize, members: &[usize], what: &str) -> BuildError {
        let mut names: Vec<String> = members.iter().map(|&c| self.comps[c].name().to_string()).collect();
        names.dedup();
        BuildError::SourceLoop {
            component: self.comps[closing].name().to_string(),
            kind: what.to_string(),
            candidates: names.join(", "),
        }
    }
}

/// `'a', 'b' and 'c'`, or the first five and how many more.
fn quoted_list<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let names: Vec<&str> = names.collect();
    let shown: Vec<String> = names.iter().take(5).map(|n| format!("'{n}'")).collect();
    match names.len() {
        0 => String::new(),
        1 => shown[0].clone(),
        2..=5 => format!("{} and {}", shown[..shown.len() - 1].join(", "), shown[shown.len() - 1]),
        k => format!("{} and {} more", shown.join(", "), k - 5),
    }
}

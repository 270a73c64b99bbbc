//! What a component type *is*, said once: its [`Descriptor`] (after
//! ngspice's device table and Modelica's declarations). The descriptor
//! feeds the circuit (terminals, internals), the netlist elaborator
//! (parameter checks, conditional ports), `rcfsim components` and
//! `docs/components.md`; nothing else restates it.

use crate::domain::{Domain, Nature};
use crate::param::ParamSpec;

/// A terminal declaration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalDecl {
    /// Terminal name (`p`, `n`, `shaft` …).
    pub name: &'static str,
    /// Its domain.
    pub domain: Domain,
    /// A *conditional* terminal (Modelica's `ConditionalHeatPort`) exists
    /// only when this flag parameter is 1 (`heat=1`); `None` for a terminal
    /// that is always there. Present terminals keep their declaration order.
    pub condition: Option<&'static str>,
}

impl TerminalDecl {
    /// A terminal of `domain`.
    pub const fn new(name: &'static str, domain: Domain) -> Self {
        TerminalDecl {
            name,
            domain,
            condition: None,
        }
    }
    /// A terminal of `domain` present only when the flag parameter `flag`
    /// is set (the parameter must be in the descriptor's table, with
    /// [`Constraint::Flag`](crate::param::Constraint::Flag)).
    pub const fn conditional(name: &'static str, domain: Domain, flag: &'static str) -> Self {
        TerminalDecl {
            name,
            domain,
            condition: Some(flag),
        }
    }
    /// The name as a usage line shows it: `[heat]` when conditional.
    pub fn usage_name(&self) -> String {
        match self.condition {
            Some(_) => format!("[{}]", self.name),
            None => self.name.to_string(),
        }
    }
}

/// An internal unknown declaration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalDecl {
    /// Name (`i` for a branch current).
    pub name: &'static str,
    /// Its nature (sets the Newton tolerance).
    pub nature: Nature,
}

impl InternalDecl {
    /// An internal unknown of `nature`.
    pub const fn new(name: &'static str, nature: Nature) -> Self {
        InternalDecl { name, nature }
    }
}

/// A named output quantity of a component (`soc`, `i`, `temperature`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantityDecl {
    /// Name, lower case.
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// One line of documentation.
    pub doc: &'static str,
}

impl QuantityDecl {
    /// A quantity.
    pub const fn new(name: &'static str, unit: &'static str, doc: &'static str) -> Self {
        QuantityDecl { name, unit, doc }
    }
}

/// How a component connects two of its terminals, for the structural
/// checks run before a simulation (floating nodes, loops of ideal across
/// sources, cut-sets of through sources).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BranchKind {
    /// A finite conductance: a DC path (resistor, diode, switch, damper).
    Conductive,
    /// Open at DC, a path in transient (capacitor, heat capacitor).
    Capacitive,
    /// A short at DC whose through variable is a state (inductor, spring).
    Inductive,
    /// An ideal across source or constraint (voltage source, E, H, ideal gear).
    AcrossSource,
    /// An ideal through source (current source, F, G, torque source).
    ThroughSource,
}

/// One connection between terminals `a` and `b` (terminal indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Branch {
    /// First terminal.
    pub a: usize,
    /// Second terminal.
    pub b: usize,
    /// Its kind.
    pub kind: BranchKind,
}

impl Branch {
    /// Stands for the reference node in place of a terminal index (an
    /// inertia or a heat capacitor stores against the reference).
    pub const REFERENCE: usize = usize::MAX;

    /// A branch of `kind` between terminals `a` and `b`.
    pub const fn new(a: usize, b: usize, kind: BranchKind) -> Self {
        Branch { a, b, kind }
    }
}

/// Everything about a component type, once: what `rcfsim components`
/// shows, what the netlist checks a line against, what the circuit numbers.
#[derive(Debug, Clone, Copy)]
pub struct Descriptor {
    /// Type name (`resistor`), the `A`-element keyword.
    pub type_name: &'static str,
    /// The SPICE element letter, if it has one.
    pub letter: Option<char>,
    /// What it is, in a line.
    pub doc: &'static str,
    /// Terminals in connection order (conditional ones included).
    pub terminals: &'static [TerminalDecl],
    /// Internal unknowns (the `y` of RCF).
    pub internals: &'static [InternalDecl],
    /// Parameters.
    pub params: &'static [ParamSpec],
    /// Output quantities (`NAME.QUANTITY`).
    pub quantities: &'static [QuantityDecl],
}

impl Descriptor {
    /// A descriptor with no terminals, internals, parameters or quantities
    /// (the base of a `const` built with struct-update syntax).
    pub const EMPTY: Descriptor = Descriptor {
        type_name: "",
        letter: None,
        doc: "",
        terminals: &[],
        internals: &[],
        params: &[],
        quantities: &[],
    };

    /// The terminals present when the flag parameters named by the
    /// conditional terminals take the values `flag(name)`.
    pub fn present_terminals(&self, flag: impl Fn(&str) -> bool) -> Vec<TerminalDecl> {
        self.terminals
            .iter()
            .filter(|t| t.condition.is_none_or(&flag))
            .copied()
            .collect()
    }

    /// The names of the flag parameters that switch conditional terminals,
    /// in declaration order, each once.
    pub fn terminal_flags(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = Vec::new();
        for f in self.terminals.iter().filter_map(|t| t.condition) {
            if !v.contains(&f) {
                v.push(f);
            }
        }
        v
    }

    /// Quantity `name` (lower case) by index.
    pub fn quantity_index(&self, name: &str) -> Option<usize> {
        self.quantities.iter().position(|q| q.name == name)
    }
}

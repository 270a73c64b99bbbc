//! The component registry: the extension point between a component library
//! and the netlist. A [`Registry`] is a value: [`Registry::builtin`] holds
//! this library's types, and a user's crate adds its own with
//! [`Registry::register`] before handing the registry to the elaborator and
//! the command line (`rcfsim::cli::main_with`). Every entry is a
//! [`Descriptor`] (terminals, parameter table, quantities), which feeds the
//! netlist elaborator, `rcfsim components` and `docs/components.md`, and a
//! constructor from the parameter table for `A` elements:
//!
//! ```text
//! Aname node1 node2 … type key=value …
//! ```
//!
//! SPICE's own letters (`R C L K V I E G F H D S`) keep their SPICE syntax;
//! the elaborator builds those, and the entries of the types that need it
//! (a coupling `K`, a source with its waveform) have no constructor.

use rcfsim_core::component::{Descriptor, FromParams};
use rcfsim_core::error::BuildError;
use rcfsim_core::param::ParamValues;
use rcfsim_core::Circuit;
use thiserror::Error;

/// Builds one instance into a circuit: the entry's descriptor (a family
/// sharing one implementation tells its members apart by it), the instance
/// name, node names, resolved parameters. Returns the component's index.
pub type BuildFn = fn(&mut Circuit, &'static Descriptor, &str, &[&str], &ParamValues) -> Result<usize, BuildError>;

/// One registered component type.
#[derive(Clone, Copy)]
pub struct Entry {
    /// What the type is (type name, SPICE letter, terminals, parameters,
    /// quantities).
    pub descriptor: &'static Descriptor,
    /// Constructor from the parameter table, for `A` elements (`None` for
    /// types that need SPICE's own syntax, such as a coupling `K`).
    pub build: Option<BuildFn>,
    /// The section of the catalogue it is listed in.
    pub section: &'static str,
}

/// Why a type cannot be registered.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum RegistryError {
    /// The type name is taken.
    #[error("component type '{0}' is already registered")]
    DuplicateType(&'static str),
    /// The SPICE letter is taken (or is `A`, the letter of every registered type).
    #[error("SPICE letter '{letter}' of '{type_name}' is already used")]
    DuplicateLetter {
        /// The new type.
        type_name: &'static str,
        /// Its letter.
        letter: char,
    },
    /// A conditional terminal names a flag the parameter table lacks.
    #[error(
        "'{type_name}': conditional terminal '{terminal}' is switched by '{flag}', which is not a flag parameter \
         of the type"
    )]
    MissingFlag {
        /// The type.
        type_name: &'static str,
        /// The terminal.
        terminal: &'static str,
        /// Its flag.
        flag: &'static str,
    },
}

/// The component types a netlist may use, by section.
#[derive(Clone, Default)]
pub struct Registry {
    entries: Vec<Entry>,
}

/// The constructor of a [`FromParams`] type.
fn build<T: FromParams>(
    c: &mut Circuit,
    _: &'static Descriptor,
    name: &str,
    nodes: &[&str],
    p: &ParamValues,
) -> Result<usize, BuildError> {
    c.add(T::from_params(name, p)?, nodes)
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Register type `T` in `section`.
    pub fn register<T: FromParams>(&mut self, section: &'static str) -> Result<&mut Self, RegistryError> {
        self.register_entry(Entry {
            descriptor: T::DESCRIPTOR,
            build: Some(build::<T>),
            section,
        })
    }

    /// Register an entry: a member of a family sharing one implementation
    /// (its own descriptor and constructor), or a type with SPICE syntax
    /// only (`build: None`).
    pub fn register_entry(&mut self, e: Entry) -> Result<&mut Self, RegistryError> {
        let d = e.descriptor;
        if self.find(d.type_name).is_some() {
            return Err(RegistryError::DuplicateType(d.type_name));
        }
        if let Some(l) = d.letter {
            if l.eq_ignore_ascii_case(&'A') || self.by_letter(l).is_some() {
                return Err(RegistryError::DuplicateLetter {
                    type_name: d.type_name,
                    letter: l,
                });
            }
        }
        for t in d.terminals {
            if let Some(flag) = t.condition {
                let is_flag = d
                    .params
                    .iter()
                    .any(|p| p.name == flag && p.constraint == rcfsim_core::param::Constraint::Flag);
                if !is_flag {
                    return Err(RegistryError::MissingFlag {
                        type_name: d.type_name,
                        terminal: t.name,
                        flag,
                    });
                }
            }
        }
        self.entries.push(e);
        Ok(self)
    }

    /// Every registered type, in registration order.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The type named `name` (case-insensitive).
    pub fn find(&self, name: &str) -> Option<&Entry> {
        self.entries
            .iter()
            .find(|e| e.descriptor.type_name.eq_ignore_ascii_case(name))
    }

    /// The type with SPICE letter `letter`.
    pub fn by_letter(&self, letter: char) -> Option<&Entry> {
        let l = letter.to_ascii_uppercase();
        self.entries.iter().find(|e| e.descriptor.letter == Some(l))
    }

    /// The type names, for a did-you-mean.
    pub fn type_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.entries.iter().map(|e| e.descriptor.type_name)
    }

    /// The types section by section, sections in the order they were first
    /// used.
    pub fn sections(&self) -> Vec<(&'static str, Vec<&Entry>)> {
        let mut out: Vec<(&'static str, Vec<&Entry>)> = Vec::new();
        for e in &self.entries {
            match out.iter_mut().find(|(s, _)| *s == e.section) {
                Some((_, v)) => v.push(e),
                None => out.push((e.section, vec![e])),
            }
        }
        out
    }

    /// This library's component types, as the Modelica Standard Library
    /// lays them out per domain (basic elements, sources, sensors).
    pub fn builtin() -> Self {
        let mut r = Registry::new();
        crate::builtin::register_all(&mut r)
            .expect("the built-in types have distinct names and letters and their flags");
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rcfsim_core::component::TerminalDecl;
    use rcfsim_core::domain::Domain;
    use rcfsim_core::param::{ParamDefault, ParamSpec};

    #[test]
    fn builtin_registers_every_type_once() {
        let r = Registry::builtin();
        let mut names: Vec<&str> = r.type_names().collect();
        let n = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), n, "a type name is registered twice");
        assert!(r.find("RESISTOR").is_some() && r.by_letter('r').is_some());
    }

    static BAD: Descriptor = Descriptor {
        type_name: "bad_port",
        terminals: &[TerminalDecl::conditional("heat", Domain::Thermal, "heat")],
        params: &[ParamSpec::new(
            "heat",
            "1",
            ParamDefault::Value(0.0),
            "not declared as a flag",
        )],
        ..Descriptor::EMPTY
    };

    #[test]
    fn rejects_duplicates_and_unflagged_conditional_terminals() {
        let mut r = Registry::builtin();
        let dup = *r.find("resistor").unwrap();
        assert_eq!(
            r.register_entry(dup).err(),
            Some(RegistryError::DuplicateType("resistor"))
        );
        let e = Entry {
            descriptor: &BAD,
            build: None,
            section: "Test",
        };
        assert!(matches!(
            r.register_entry(e),
            Err(RegistryError::MissingFlag { flag: "heat", .. })
        ));
    }
}

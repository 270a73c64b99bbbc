//! Declarative parameter tables (after ngspice's `IFparm`): one table per
//! component type feeds the netlist parser, `rcfsim components` and the
//! generated docs.

use crate::component::{QuantityDecl, TerminalDecl};
use crate::error::BuildError;

/// What values a parameter accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Constraint {
    /// Any finite number.
    Any,
    /// Strictly positive.
    Positive,
    /// Zero or positive.
    NonNegative,
    /// Within `[lo, hi]`.
    Range(f64, f64),
    /// A word or a quoted string, not a number (a column name).
    Text,
    /// A data file, relative to the deck line that names it.
    File,
}

impl Constraint {
    fn check(self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err("a finite number".into());
        }
        match self {
            Constraint::Any => Ok(()),
            Constraint::Positive if v > 0.0 => Ok(()),
            Constraint::Positive => Err("a positive value".into()),
            Constraint::NonNegative if v >= 0.0 => Ok(()),
            Constraint::NonNegative => Err("a value ≥ 0".into()),
            Constraint::Range(lo, hi) if (lo..=hi).contains(&v) => Ok(()),
            Constraint::Range(lo, hi) => Err(format!("a value in [{lo}, {hi}]")),
            Constraint::Text => Err("a name, not a number".into()),
            Constraint::File => Err("a file name, not a number".into()),
        }
    }
}

/// Default of a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Default {
    /// This value.
    Value(f64),
    /// Must be given.
    Required,
    /// Optional without a value (the component decides, e.g. an `ic`).
    Unset,
}

/// One parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Canonical name, lower case.
    pub name: &'static str,
    /// Other accepted names.
    pub aliases: &'static [&'static str],
    /// SI unit.
    pub unit: &'static str,
    /// Default.
    pub default: Default,
    /// Accepted values.
    pub constraint: Constraint,
    /// One line of documentation.
    pub doc: &'static str,
}

impl ParamSpec {
    /// A parameter with a default value and no constraint.
    pub const fn new(name: &'static str, unit: &'static str, default: Default, doc: &'static str) -> Self {
        ParamSpec {
            name,
            aliases: &[],
            unit,
            default,
            constraint: Constraint::Any,
            doc,
        }
    }
    /// With aliases.
    pub const fn aliases(mut self, a: &'static [&'static str]) -> Self {
        self.aliases = a;
        self
    }
    /// With a constraint.
    pub const fn constraint(mut self, c: Constraint) -> Self {
        self.constraint = c;
        self
    }
    /// True for a text or file parameter.
    pub fn is_text(&self) -> bool {
        matches!(self.constraint, Constraint::Text | Constraint::File)
    }
    /// True if `name` names this parameter.
    pub fn matches(&self, name: &str) -> bool {
        self.name.eq_ignore_ascii_case(name) || self.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))
    }
}

/// Everything `rcfsim components` shows about a component type.
#[derive(Debug, Clone, Copy)]
pub struct ComponentInfo {
    /// Type name (`resistor`).
    pub type_name: &'static str,
    /// The SPICE element letter, if it has one.
    pub letter: Option<char>,
    /// What it is.
    pub doc: &'static str,
    /// Terminals.
    pub terminals: &'static [TerminalDecl],
    /// Parameters.
    pub params: &'static [ParamSpec],
    /// Output quantities.
    pub quantities: &'static [QuantityDecl],
}

/// Resolved parameter values, in table order.
#[derive(Debug, Clone)]
pub struct ParamValues {
    specs: &'static [ParamSpec],
    values: Vec<Option<f64>>,
    texts: Vec<Option<String>>,
    given: Vec<bool>,
}

impl ParamValues {
    /// Resolve `given` (name, value) pairs against `specs` for component
    /// `component`: unknown names, bad values and missing required
    /// parameters are errors.
    pub fn resolve(specs: &'static [ParamSpec], component: &str, given: &[(&str, f64)]) -> Result<Self, BuildError> {
        Self::resolve_with_text(specs, component, given, &[])
    }

    /// [`ParamValues::resolve`] with text and file parameters too (file
    /// names already resolved to paths by the caller).
    pub fn resolve_with_text(
        specs: &'static [ParamSpec],
        component: &str,
        given: &[(&str, f64)],
        texts: &[(&str, String)],
    ) -> Result<Self, BuildError> {
        let mut text_vals: Vec<Option<String>> = vec![None; specs.len()];
        for (name, t) in texts {
            let k = find_param(specs, component, name)?;
            if !specs[k].is_text() {
                return Err(BuildError::BadParameter {
                    component: component.to_string(),
                    param: specs[k].name.to_string(),
                    value: f64::NAN,
                    expected: format!("expected a number, not '{t}'"),
                });
            }
            text_vals[k] = Some(t.clone());
        }
        let mut p = Self::resolve_numbers(specs, component, given, &text_vals)?;
        p.texts = text_vals;
        Ok(p)
    }

    fn resolve_numbers(
        specs: &'static [ParamSpec],
        component: &str,
        given: &[(&str, f64)],
        texts: &[Option<String>],
    ) -> Result<Self, BuildError> {
        let mut values: Vec<Option<f64>> = specs
            .iter()
            .map(|s| match s.default {
                Default::Value(v) => Some(v),
                _ => None,
            })
            .collect();
        let mut is_given = vec![false; specs.len()];
        for &(name, v) in given {
            let k = find_param(specs, component, name)?;
            specs[k]
                .constraint
                .check(v)
                .map_err(|expected| BuildError::BadParameter {
                    component: component.to_string(),
                    param: specs[k].name.to_string(),
                    value: v,
                    expected: format!("expected {expected}"),
                })?;
            values[k] = Some(v);
            is_given[k] = true;
        }
        for (k, s) in specs.iter().enumerate() {
            if s.default == Default::Required && values[k].is_none() && texts[k].is_none() {
                return Err(BuildError::BadParameter {
                    component: component.to_string(),
                    param: s.name.to_string(),
                    value: f64::NAN,
                    expected: "this parameter is required".into(),
                });
            }
        }
        Ok(ParamValues {
            specs,
            values,
            texts: vec![None; specs.len()],
            given: is_given,
        })
    }

    fn idx(&self, name: &str) -> usize {
        self.specs
            .iter()
            .position(|s| s.name == name)
            .unwrap_or_else(|| panic!("parameter '{name}' is not in its own table"))
    }

    /// Value of a parameter that has a default or is required.
    pub fn get(&self, name: &str) -> f64 {
        self.values[self.idx(name)].unwrap_or_else(|| panic!("parameter '{name}' has no default"))
    }

    /// Value of an optional parameter.
    pub fn opt(&self, name: &str) -> Option<f64> {
        self.values[self.idx(name)]
    }

    /// A text or file parameter (a file as a path).
    pub fn text(&self, name: &str) -> Option<&str> {
        self.texts[self.idx(name)].as_deref()
    }

    /// True when the user gave the parameter.
    pub fn given(&self, name: &str) -> bool {
        let k = self.idx(name);
        self.given[k] || self.texts[k].is_some()
    }
}

/// The index of parameter `name` in `specs`, or an error with a "did you
/// mean" and the list of parameters.
fn find_param(specs: &[ParamSpec], component: &str, name: &str) -> Result<usize, BuildError> {
    specs
        .iter()
        .position(|s| s.matches(name))
        .ok_or_else(|| BuildError::Reference {
            component: component.to_string(),
            message: format!(
                "unknown parameter '{name}'{} (parameters: {})",
                suggest(name, specs.iter().map(|s| s.name))
                    .map(|s| format!(", did you mean '{s}'?"))
                    .unwrap_or_default(),
                specs.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
            ),
        })
}

/// The closest candidate to `name` by edit distance, if reasonably close.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let name = name.to_ascii_lowercase();
    candidates
        .into_iter()
        .map(|c| (levenshtein(&name, &c.to_ascii_lowercase()), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    static SPECS: [ParamSpec; 2] = [
        ParamSpec::new("r", "Ohm", Default::Required, "resistance")
            .aliases(&["resistance"])
            .constraint(Constraint::Positive),
        ParamSpec::new("tc1", "1/K", Default::Value(0.0), "temperature coefficient"),
    ];

    #[test]
    fn resolves_aliases_defaults_and_rejects_bad_values() {
        let p = ParamValues::resolve(&SPECS, "R1", &[("resistance", 5.0)]).unwrap();
        assert_eq!(p.get("r"), 5.0);
        assert_eq!(p.get("tc1"), 0.0);
        assert!(ParamValues::resolve(&SPECS, "R1", &[("r", -1.0)]).is_err());
        assert!(ParamValues::resolve(&SPECS, "R1", &[]).is_err());
        let e = ParamValues::resolve(&SPECS, "R1", &[("r", 1.0), ("tc", 1.0)]).unwrap_err();
        assert!(e.to_string().contains("did you mean 'tc1'"), "{e}");
    }
}

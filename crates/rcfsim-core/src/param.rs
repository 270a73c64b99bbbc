//! Declarative parameter tables (after ngspice's `IFparm`): one table per
//! component type, in its [`Descriptor`](crate::descriptor::Descriptor),
//! feeds the netlist parser, `rcfsim components` and the generated docs,
//! and is the one place a value is validated ([`check_param`] for a value
//! given in Rust, [`ParamValues::resolve`] for a netlist line).

use crate::error::BuildError;
use crate::suggest::suggest;

/// What values a parameter accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Constraint {
    /// Any finite number.
    Any,
    /// Strictly positive.
    Positive,
    /// Zero or positive.
    NonNegative,
    /// Not zero (a resistance, which may be negative).
    NonZero,
    /// Within `[lo, hi]`.
    Range(f64, f64),
    /// 0 or 1: a switch, such as the flag of a conditional terminal.
    Flag,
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
            Constraint::NonZero if v != 0.0 => Ok(()),
            Constraint::NonZero => Err("a non-zero value".into()),
            Constraint::Flag if v == 0.0 || v == 1.0 => Ok(()),
            Constraint::Flag => Err("0 or 1".into()),
            Constraint::Range(lo, hi) if (lo..=hi).contains(&v) => Ok(()),
            Constraint::Range(lo, hi) => Err(format!("a value in [{lo}, {hi}]")),
            Constraint::Text => Err("a name, not a number".into()),
            Constraint::File => Err("a file name, not a number".into()),
        }
    }
}

/// Default of a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamDefault {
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
    pub default: ParamDefault,
    /// Accepted values.
    pub constraint: Constraint,
    /// One line of documentation.
    pub doc: &'static str,
}

impl ParamSpec {
    /// A parameter with a default value and no constraint.
    pub const fn new(name: &'static str, unit: &'static str, default: ParamDefault, doc: &'static str) -> Self {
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
    /// A 0/1 switch, off by default (the flag of a conditional terminal:
    /// `heat=1`).
    pub const fn flag(name: &'static str, doc: &'static str) -> Self {
        ParamSpec::new(name, "1", ParamDefault::Value(0.0), doc).constraint(Constraint::Flag)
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
        // Empty when no text is given (most components): read as all `None`.
        let mut text_vals: Vec<Option<String>> = if texts.is_empty() {
            Vec::new()
        } else {
            vec![None; specs.len()]
        };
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
                ParamDefault::Value(v) => Some(v),
                _ => None,
            })
            .collect();
        let mut is_given = vec![false; specs.len()];
        for &(name, v) in given {
            let k = find_param(specs, component, name)?;
            check_param(specs, component, name, v)?;
            values[k] = Some(v);
            is_given[k] = true;
        }
        for (k, s) in specs.iter().enumerate() {
            if s.default == ParamDefault::Required && values[k].is_none() && texts.get(k).is_none_or(Option::is_none) {
                return Err(BuildError::MissingParameter {
                    component: component.to_string(),
                    param: s.name.to_string(),
                });
            }
        }
        Ok(ParamValues {
            specs,
            values,
            texts: Vec::new(),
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
        self.texts.get(self.idx(name)).and_then(Option::as_deref)
    }

    /// A flag parameter ([`Constraint::Flag`]).
    pub fn flag(&self, name: &str) -> bool {
        self.get(name) != 0.0
    }

    /// True when the user gave the parameter.
    pub fn given(&self, name: &str) -> bool {
        let k = self.idx(name);
        self.given[k] || self.texts.get(k).is_some_and(Option::is_some)
    }
}

/// Check `value` for parameter `param` of `component` against its table
/// entry: what a constructor called from Rust does, so that the table's
/// constraint is the one validation of a value.
pub fn check_param(specs: &[ParamSpec], component: &str, param: &str, value: f64) -> Result<f64, BuildError> {
    let k = find_param(specs, component, param)?;
    specs[k]
        .constraint
        .check(value)
        .map_err(|expected| BuildError::BadParameter {
            component: component.to_string(),
            param: specs[k].name.to_string(),
            value,
            expected: format!("expected {expected}"),
        })?;
    Ok(value)
}

/// Check an optional value ([`check_param`] when it is given).
pub fn check_opt(
    specs: &[ParamSpec],
    component: &str,
    param: &str,
    value: Option<f64>,
) -> Result<Option<f64>, BuildError> {
    value.map(|v| check_param(specs, component, param, v)).transpose()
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

#[cfg(test)]
mod tests {
    use super::*;
    static SPECS: [ParamSpec; 2] = [
        ParamSpec::new("r", "Ohm", ParamDefault::Required, "resistance")
            .aliases(&["resistance"])
            .constraint(Constraint::Positive),
        ParamSpec::new("tc1", "1/K", ParamDefault::Value(0.0), "temperature coefficient"),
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

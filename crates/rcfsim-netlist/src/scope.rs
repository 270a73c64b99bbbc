//! [`Scope`]: parameter values, chained from a subcircuit instance out to
//! the deck's global `.param`s.

use crate::deck::ParamDef;
use crate::error::ParseError;
use crate::expr::EvalError;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// Parameter values visible at one level, over an optional enclosing
/// scope. Names are case-insensitive (kept in ASCII lower case); a name
/// defined here hides the same name further out.
///
/// ```
/// use rcfsim_netlist::Scope;
/// let mut global = Scope::new();
/// global.set("vdd", 12.0);
/// global.set("r", 1e3);
/// let mut instance = global.child();
/// instance.set("R", 50.0);
/// assert_eq!(instance.get("r"), Some(50.0));
/// assert_eq!(instance.get("VDD"), Some(12.0));
/// assert_eq!(global.get("r"), Some(1e3));
/// ```
#[derive(Debug, Clone, Default)]
pub struct Scope<'p> {
    vars: BTreeMap<String, f64>,
    parent: Option<&'p Scope<'p>>,
}

impl Scope<'static> {
    /// An empty outermost scope.
    pub fn new() -> Self {
        Scope::default()
    }
}

impl<'p> Scope<'p> {
    /// An empty scope whose lookups fall back to `self`.
    pub fn child(&self) -> Scope<'_> {
        Scope {
            vars: BTreeMap::new(),
            parent: Some(self),
        }
    }

    /// The enclosing scope.
    pub fn parent(&self) -> Option<&Scope<'p>> {
        self.parent
    }

    /// Define or redefine `name` at this level.
    pub fn set(&mut self, name: &str, value: f64) {
        self.vars.insert(name.to_ascii_lowercase(), value);
    }

    /// The value of `name` here or in an enclosing scope.
    pub fn get(&self, name: &str) -> Option<f64> {
        let key = if name.bytes().any(|b| b.is_ascii_uppercase()) {
            Cow::Owned(name.to_ascii_lowercase())
        } else {
            Cow::Borrowed(name)
        };
        let mut scope = Some(self);
        while let Some(s) = scope {
            if let Some(&v) = s.vars.get(key.as_ref()) {
                return Some(v);
            }
            scope = s.parent;
        }
        None
    }

    /// True when `name` is defined at this level (not counting enclosing ones).
    pub fn defines(&self, name: &str) -> bool {
        self.vars.contains_key(&name.to_ascii_lowercase())
    }

    /// The names defined at this level, sorted.
    pub fn local_names(&self) -> impl Iterator<Item = &str> {
        self.vars.keys().map(String::as_str)
    }

    /// Every visible name, sorted, each once (for "did you mean").
    pub fn names(&self) -> Vec<&str> {
        let mut names = Vec::new();
        let mut scope = Some(self);
        while let Some(s) = scope {
            names.extend(s.local_names());
            scope = s.parent;
        }
        names.sort_unstable();
        names.dedup();
        names
    }

    /// Evaluate parameter definitions into this scope.
    ///
    /// The order of the definitions does not matter: each is evaluated
    /// once the definitions it refers to are (`.param b={2*a} a=1k` works).
    /// A name defined twice takes its last definition. A name used in a
    /// definition refers to a definition in the same list if there is one,
    /// else to this scope and its parents; a definition that refers to
    /// itself, directly or not, is a [`EvalError::Cycle`]. Errors are
    /// located at the offending definition's value.
    pub fn define_all<'d>(&mut self, defs: impl IntoIterator<Item = &'d ParamDef>) -> Result<(), ParseError> {
        let mut pending: Vec<&ParamDef> = Vec::new();
        for def in defs {
            pending.retain(|p| !p.name.eq_ignore_ascii_case(&def.name));
            pending.push(def);
        }
        while !pending.is_empty() {
            let names: Vec<String> = pending.iter().map(|d| d.name.to_ascii_lowercase()).collect();
            let (ready, waiting): (Vec<&ParamDef>, Vec<&ParamDef>) = pending
                .into_iter()
                .partition(|d| d.expr.params().iter().all(|p| !names.iter().any(|n| n == p)));
            if ready.is_empty() {
                return Err(cycle(&waiting));
            }
            for def in ready {
                let value = def.expr.eval(self).map_err(|e| e.at(def.value_span))?;
                self.set(&def.name, value);
            }
            pending = waiting;
        }
        Ok(())
    }
}

/// The cycle among `pending`, each of which refers to another of them.
fn cycle(pending: &[&ParamDef]) -> ParseError {
    let find = |name: &str| pending.iter().position(|d| d.name.eq_ignore_ascii_case(name));
    let mut path = vec![0];
    let mut current = 0;
    loop {
        let next = pending[current]
            .expr
            .params()
            .into_iter()
            .find_map(&find)
            .unwrap_or(current);
        if let Some(k) = path.iter().position(|&i| i == next) {
            let names = path[k..]
                .iter()
                .chain([&next])
                .map(|&i| pending[i].name.to_ascii_lowercase())
                .collect();
            return EvalError::Cycle { names }.at(pending[next].value_span);
        }
        path.push(next);
        current = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Expr;
    use crate::source::{SourceFile, SourceMap, Span};

    fn defs(list: &[(&str, &str)]) -> Vec<ParamDef> {
        let id = SourceMap::new().add(SourceFile::new("t", ""));
        list.iter()
            .enumerate()
            .map(|(i, (name, value))| ParamDef {
                name: name.to_string(),
                expr: Expr::parse(value).unwrap(),
                span: Span::new(id, i + 1, 1),
                value_span: Span::new(id, i + 1, 5),
            })
            .collect()
    }

    #[test]
    fn chains_in_any_order_and_last_wins() {
        let mut s = Scope::new();
        s.define_all(&defs(&[("c", "b + 1"), ("b", "2 * a"), ("a", "1k"), ("A", "2k")]))
            .unwrap();
        assert_eq!(s.get("a"), Some(2e3));
        assert_eq!(s.get("b"), Some(4e3));
        assert_eq!(s.get("c"), Some(4001.0));
    }

    #[test]
    fn child_scope_sees_and_shadows_parent() {
        let mut global = Scope::new();
        global.define_all(&defs(&[("r", "1k"), ("vdd", "12")])).unwrap();
        let mut inst = global.child();
        inst.define_all(&defs(&[("r", "vdd * 10"), ("g", "1 / r")])).unwrap();
        assert_eq!(inst.get("r"), Some(120.0));
        assert_eq!(inst.get("g"), Some(1.0 / 120.0));
        assert_eq!(global.get("r"), Some(1e3));
        assert!(inst.defines("g") && !global.defines("g"));
        assert_eq!(inst.names(), ["g", "r", "vdd"]);
        assert!(inst.parent().is_some());
    }

    #[test]
    fn cycles_and_unknown_names() {
        let mut s = Scope::new();
        let e = s
            .define_all(&defs(&[("x", "1"), ("a", "b"), ("b", "c + x"), ("c", "a")]))
            .unwrap_err();
        let ParseError::Eval { error, span } = e else {
            panic!("{e:?}")
        };
        assert_eq!(error.to_string(), "parameters defined in a cycle: a -> b -> c -> a");
        assert_eq!(span.line, 2);
        let e = Scope::new().define_all(&defs(&[("a", "a + 1")])).unwrap_err();
        assert!(e.to_string().contains("a -> a"), "{e}");
        let e = Scope::new()
            .define_all(&defs(&[("width", "1"), ("w", "widht * 2")]))
            .unwrap_err();
        assert_eq!(e.to_string(), "unknown parameter 'widht', did you mean 'width'?");
        assert_eq!(e.span().unwrap().col, 5);
    }
}

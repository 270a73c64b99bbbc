//! [`Scope`]: parameter values, chained from a subcircuit instance out to
//! the deck's global `.param`s.

use crate::deck::ParamDef;
use crate::error::ParseError;
use crate::expr::EvalError;
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::rc::Rc;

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
///
/// An instance's scope either borrows its parent ([`Scope::child`]) or
/// shares it ([`Scope::shared_child`]): the elaborator keeps the scopes of
/// the subcircuit instances it is expanding on a heap stack of its own,
/// not on the call stack.
#[derive(Debug, Clone, Default)]
pub struct Scope<'p> {
    vars: BTreeMap<String, f64>,
    parent: Parent<'p>,
}

/// Where a [`Scope`]'s lookups go on to.
#[derive(Debug, Clone, Default)]
enum Parent<'p> {
    /// The outermost scope.
    #[default]
    None,
    /// A borrowed enclosing scope.
    Borrowed(&'p Scope<'p>),
    /// A shared enclosing scope.
    Shared(Rc<Scope<'static>>),
}

impl Scope<'static> {
    /// An empty outermost scope.
    pub fn new() -> Self {
        Scope::default()
    }

    /// An empty scope whose lookups fall back to `parent`, which it shares.
    ///
    /// ```
    /// use rcfsim_netlist::Scope;
    /// use std::rc::Rc;
    /// let mut global = Scope::new();
    /// global.set("vdd", 12.0);
    /// let global = Rc::new(global);
    /// let mut instance = Scope::shared_child(&global);
    /// instance.set("r", 50.0);
    /// assert_eq!(instance.get("vdd"), Some(12.0));
    /// assert_eq!(instance.parent().and_then(|p| p.get("r")), None);
    /// ```
    pub fn shared_child(parent: &Rc<Scope<'static>>) -> Scope<'static> {
        Scope {
            vars: BTreeMap::new(),
            parent: Parent::Shared(Rc::clone(parent)),
        }
    }
}

impl<'p> Scope<'p> {
    /// An empty scope whose lookups fall back to `self`.
    pub fn child(&self) -> Scope<'_> {
        Scope {
            vars: BTreeMap::new(),
            parent: Parent::Borrowed(self),
        }
    }

    /// The enclosing scope.
    pub fn parent(&self) -> Option<&Scope<'p>> {
        match &self.parent {
            Parent::None => None,
            Parent::Borrowed(p) => Some(p),
            Parent::Shared(p) => Some(p),
        }
    }

    /// Define or redefine `name` at this level.
    pub fn set(&mut self, name: &str, value: f64) {
        self.vars.insert(name.to_ascii_lowercase(), value);
    }

    /// Give `name` (lower case, defined at this level) a new value without
    /// allocating; false when it is not defined here.
    pub fn update(&mut self, name: &str, value: f64) -> bool {
        match self.vars.get_mut(name) {
            Some(v) => {
                *v = value;
                true
            }
            None => false,
        }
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
            scope = s.parent();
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
            scope = s.parent();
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
    ///
    /// The work is linear in the size of the definitions (plus a sort):
    /// each definition is evaluated once, in dependency order: by its level
    /// (1 for one that refers to no other definition of the list, else one
    /// more than the highest level it refers to), then by its place in the
    /// list. When several definitions fail, the first in that order is
    /// reported; a cycle only once every definition outside it is evaluated.
    pub fn define_all<'d>(&mut self, defs: impl IntoIterator<Item = &'d ParamDef>) -> Result<(), ParseError> {
        // One definition per name.
        let mut seen: HashMap<String, &ParamDef> = HashMap::new();
        let mut all: Vec<&ParamDef> = Vec::new();
        for def in defs {
            if let Some(first) = seen.insert(def.name.to_ascii_lowercase(), def) {
                return Err(ParseError::DuplicateParam {
                    span: def.span,
                    name: def.name.clone(),
                    first: first.span,
                });
            }
            all.push(def);
        }
        let defs = all;
        let index: HashMap<String, usize> = defs
            .iter()
            .enumerate()
            .map(|(k, d)| (d.name.to_ascii_lowercase(), k))
            .collect();
        // Kahn's algorithm over "refers to": `waiting[k]` counts the
        // definitions of the list that `k` still waits for, `users[j]` the
        // definitions that refer to `j`.
        let mut waiting = vec![0usize; defs.len()];
        let mut users: Vec<Vec<usize>> = vec![Vec::new(); defs.len()];
        for (k, d) in defs.iter().enumerate() {
            for p in d.expr.params() {
                if let Some(&j) = index.get(p) {
                    waiting[k] += 1;
                    users[j].push(k);
                }
            }
        }
        let mut level = vec![0usize; defs.len()];
        let mut ready: Vec<usize> = (0..defs.len()).filter(|&k| waiting[k] == 0).collect();
        let mut order: Vec<usize> = Vec::with_capacity(defs.len());
        while let Some(j) = ready.pop() {
            order.push(j);
            for &k in &users[j] {
                level[k] = level[k].max(level[j] + 1);
                waiting[k] -= 1;
                if waiting[k] == 0 {
                    ready.push(k);
                }
            }
        }
        order.sort_unstable_by_key(|&k| (level[k], k));
        for &k in &order {
            let def = defs[k];
            let value = def.expr.eval(self).map_err(|e| e.at(def.value_span))?;
            self.set(&def.name, value);
        }
        if order.len() < defs.len() {
            let stuck: Vec<&ParamDef> = (0..defs.len()).filter(|&k| waiting[k] > 0).map(|k| defs[k]).collect();
            return Err(cycle(&stuck));
        }
        Ok(())
    }
}

/// The cycle among `pending`, each of which refers to another of them
/// (linear in their size: a 4,000-long cycle is found as fast as a short one).
fn cycle(pending: &[&ParamDef]) -> ParseError {
    let index: HashMap<String, usize> = pending
        .iter()
        .enumerate()
        .map(|(k, d)| (d.name.to_ascii_lowercase(), k))
        .collect();
    // Where each definition is on the path, once visited.
    let mut on_path: Vec<Option<usize>> = vec![None; pending.len()];
    let mut path = vec![0];
    on_path[0] = Some(0);
    let mut current = 0;
    loop {
        let next = pending[current]
            .expr
            .params()
            .into_iter()
            .find_map(|p| index.get(p).copied())
            .unwrap_or(current);
        if let Some(k) = on_path[next] {
            let names = path[k..]
                .iter()
                .chain([&next])
                .map(|&i| pending[i].name.to_ascii_lowercase())
                .collect();
            return EvalError::Cycle { names }.at(pending[next].value_span);
        }
        on_path[next] = Some(path.len());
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
    fn chains_in_any_order() {
        let mut s = Scope::new();
        s.define_all(&defs(&[("c", "b + 1"), ("b", "2 * a"), ("A", "2k")]))
            .unwrap();
        assert_eq!(s.get("a"), Some(2e3));
        assert_eq!(s.get("b"), Some(4e3));
        assert_eq!(s.get("c"), Some(4001.0));
    }

    /// A name defined twice (ignoring case) is an error at the second,
    /// naming the first: a second `.param` used to win silently.
    #[test]
    fn a_name_defined_twice_is_an_error() {
        let e = Scope::new()
            .define_all(&defs(&[("a", "1"), ("b", "a * 10"), ("A", "2")]))
            .unwrap_err();
        assert_eq!(e.span().unwrap().line, 3, "{e}");
        assert!(
            e.to_string()
                .starts_with("parameter 'A' is defined twice (first at line 1)"),
            "{e}"
        );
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
    fn errors_come_in_dependency_order() {
        // `b` waits for `c`; `x` needs nothing and fails first: the order
        // of the rounds of the resolution before it was made linear.
        let e = Scope::new()
            .define_all(&defs(&[("b", "c / 0"), ("x", "1 / 0"), ("c", "1")]))
            .unwrap_err();
        assert_eq!(e.span().unwrap().line, 2, "{e}");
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

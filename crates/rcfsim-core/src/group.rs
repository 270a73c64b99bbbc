//! Component storage: components of one concrete type live together in a
//! `Vec<T>`, so the per-iteration loops dispatch once per type and walk
//! contiguous memory (as SPICE walks its per-model instance lists). A
//! global index (insertion order) maps to `(group, position)`.

use crate::component::Load;
use crate::error::ComponentError;
use crate::instance::Instance;
use std::any::{Any, TypeId};
use std::collections::HashMap;

trait Group: Send {
    fn get(&self, i: usize) -> &dyn Instance;
    fn get_mut(&mut self, i: usize) -> &mut dyn Instance;
    fn load(&mut self, l: &mut Load<'_>, rhs_only: bool) -> Result<(), (usize, ComponentError)>;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

struct Typed<T: Instance> {
    items: Vec<T>,
    global: Vec<usize>,
}

impl<T: Instance + 'static> Group for Typed<T> {
    fn get(&self, i: usize) -> &dyn Instance {
        &self.items[i]
    }
    fn get_mut(&mut self, i: usize) -> &mut dyn Instance {
        &mut self.items[i]
    }
    fn load(&mut self, l: &mut Load<'_>, rhs_only: bool) -> Result<(), (usize, ComponentError)> {
        for (k, c) in self.items.iter_mut().enumerate() {
            if rhs_only && !c.needs_rhs_load() {
                continue;
            }
            c.load(l).map_err(|e| (self.global[k], e))?;
        }
        Ok(())
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// All components of a circuit.
#[derive(Default)]
pub struct Components {
    groups: Vec<Box<dyn Group>>,
    index: Vec<(usize, usize)>,
    by_type: HashMap<TypeId, usize>,
}

impl Components {
    /// Add a wired component (stored with its kind).
    pub(crate) fn push<T: Instance + 'static>(&mut self, c: T) -> usize {
        let id = self.index.len();
        let g = *self.by_type.entry(TypeId::of::<T>()).or_insert_with(|| {
            self.groups.push(Box::new(Typed::<T> {
                items: Vec::new(),
                global: Vec::new(),
            }));
            self.groups.len() - 1
        });
        let typed = self.groups[g]
            .as_any_mut()
            .downcast_mut::<Typed<T>>()
            .expect("a group holds the type it is registered for");
        typed.items.push(c);
        typed.global.push(id);
        self.index.push((g, typed.items.len() - 1));
        id
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Component `i` (insertion order).
    pub fn get(&self, i: usize) -> &dyn Instance {
        let (g, k) = self.index[i];
        self.groups[g].get(k)
    }

    /// Component `i`, mutable.
    pub fn get_mut(&mut self, i: usize) -> &mut dyn Instance {
        let (g, k) = self.index[i];
        self.groups[g].get_mut(k)
    }

    /// All components in insertion order.
    pub fn iter(&self) -> impl Iterator<Item = &dyn Instance> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// Load every component (or, with `rhs_only`, those that add to `b`).
    /// On failure, the component's index and error.
    pub(crate) fn load_all(&mut self, l: &mut Load<'_>, rhs_only: bool) -> Result<(), (usize, ComponentError)> {
        for g in &mut self.groups {
            g.load(l, rhs_only)?;
        }
        Ok(())
    }
}

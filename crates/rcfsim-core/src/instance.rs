//! A component in a circuit, as the simulator drives it.
//!
//! A [`Component`] is added to a [`Circuit`](crate::Circuit) unwired (an
//! [`Unwired`]: its descriptor and terminals are known, it has no slots).
//! [`Circuit::build`](crate::Circuit::build) calls its `setup` once and
//! keeps it with its wiring as a [`Wired`], which the simulator sees through
//! the object-safe [`Instance`] trait: the hooks of the type's [`Hooks`]
//! table, each with an `has_…` answered by whether the entry is there.

use crate::component::{
    Accept, Branch, Component, Descriptor, Hooks, InternalDecl, Load, QuantityDecl, Setup, TerminalDecl, View,
};
use crate::error::{BuildError, ComponentError};
use std::any::Any;

/// A wired component, as the simulator, the structural checks and the
/// output see it.
pub trait Instance: Send {
    /// Instance name.
    fn name(&self) -> &str;
    /// The type's descriptor.
    fn descriptor(&self) -> &'static Descriptor;
    /// Type name (`resistor`).
    fn type_name(&self) -> &'static str {
        self.descriptor().type_name
    }
    /// The present terminals.
    fn terminals(&self) -> &[TerminalDecl];
    /// Internal unknowns.
    fn internals(&self) -> &'static [InternalDecl] {
        self.descriptor().internals
    }
    /// Output quantities.
    fn quantities(&self) -> &'static [QuantityDecl] {
        self.descriptor().quantities
    }
    /// See [`Component::topology`].
    fn topology(&self) -> Vec<Branch>;
    /// See [`Component::is_linear`].
    fn is_linear(&self) -> bool;
    /// See [`Component::needs_rhs_load`].
    fn needs_rhs_load(&self) -> bool;
    /// See [`Component::load`].
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError>;
    /// True when the type has [`Hooks::accept`].
    fn has_accept(&self) -> bool;
    /// [`Hooks::accept`].
    fn accept(&mut self, a: &mut Accept<'_>);
    /// True when the type has [`Hooks::settle`].
    fn has_settle(&self) -> bool;
    /// [`Hooks::settle`] (false when absent).
    fn settle(&mut self, v: &View<'_>) -> bool;
    /// True when the type has [`Hooks::converged`].
    fn has_converged(&self) -> bool;
    /// [`Hooks::converged`] (true when absent).
    fn converged(&self, v: &View<'_>) -> bool;
    /// [`Hooks::truncation_error`].
    fn truncation_error(&self, v: &View<'_>) -> Option<f64>;
    /// True when the type has [`Hooks::next_breakpoint`].
    fn has_breakpoints(&self) -> bool;
    /// [`Hooks::next_breakpoint`].
    fn next_breakpoint(&self, t: f64) -> Option<f64>;
    /// True when the type has [`Hooks::event_time`].
    fn has_events(&self) -> bool;
    /// [`Hooks::event_time`].
    fn event_time(&self, v: &View<'_>) -> Option<f64>;
    /// True when the type has [`Hooks::max_step`].
    fn has_max_step(&self) -> bool;
    /// [`Hooks::max_step`].
    fn max_step(&self, v: &View<'_>) -> Option<f64>;
    /// True when the type has [`Hooks::observe`].
    fn has_observe(&self) -> bool;
    /// [`Hooks::observe`].
    fn observe(&mut self, v: &View<'_>);
    /// [`Hooks::warnings`]: each warning through `report` (nothing when
    /// absent).
    fn warnings(&self, report: &mut dyn FnMut(String));
    /// See [`Component::quantity`].
    fn quantity(&self, k: usize, v: &View<'_>) -> f64;
    /// See [`Component::stored_energy`].
    fn stored_energy(&self, v: &View<'_>) -> f64;
    /// See [`Component::dissipated_power`].
    fn dissipated_power(&self, v: &View<'_>) -> f64;
    /// See [`Component::supplied_power`].
    fn supplied_power(&self, v: &View<'_>) -> f64;
    /// The component itself, for a downcast to its concrete type.
    fn as_any(&self) -> &dyn Any;
}

/// A component with the wiring its setup returned.
pub struct Wired<C: Component> {
    /// The component.
    pub component: C,
    /// Its wiring.
    pub wiring: C::Wiring,
}

impl<C: Component> Wired<C> {
    const H: Hooks<C> = C::HOOKS;
}

impl<C: Component> Instance for Wired<C> {
    #[inline]
    fn name(&self) -> &str {
        self.component.name()
    }
    #[inline]
    fn descriptor(&self) -> &'static Descriptor {
        self.component.descriptor()
    }
    fn terminals(&self) -> &[TerminalDecl] {
        self.component.terminals()
    }
    fn topology(&self) -> Vec<Branch> {
        self.component.topology()
    }
    fn is_linear(&self) -> bool {
        self.component.is_linear()
    }
    #[inline]
    fn needs_rhs_load(&self) -> bool {
        self.component.needs_rhs_load()
    }
    #[inline]
    fn load(&mut self, l: &mut Load<'_>) -> Result<(), ComponentError> {
        self.component.load(&self.wiring, l)
    }
    fn has_accept(&self) -> bool {
        Self::H.accept.is_some()
    }
    fn accept(&mut self, a: &mut Accept<'_>) {
        if let Some(f) = Self::H.accept {
            f(&mut self.component, &self.wiring, a)
        }
    }
    fn has_settle(&self) -> bool {
        Self::H.settle.is_some()
    }
    fn settle(&mut self, v: &View<'_>) -> bool {
        Self::H.settle.is_some_and(|f| f(&mut self.component, &self.wiring, v))
    }
    fn has_converged(&self) -> bool {
        Self::H.converged.is_some()
    }
    fn converged(&self, v: &View<'_>) -> bool {
        Self::H.converged.is_none_or(|f| f(&self.component, &self.wiring, v))
    }
    fn truncation_error(&self, v: &View<'_>) -> Option<f64> {
        Self::H
            .truncation_error
            .and_then(|f| f(&self.component, &self.wiring, v))
    }
    fn has_breakpoints(&self) -> bool {
        Self::H.next_breakpoint.is_some()
    }
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        Self::H.next_breakpoint.and_then(|f| f(&self.component, t))
    }
    fn has_events(&self) -> bool {
        Self::H.event_time.is_some()
    }
    fn event_time(&self, v: &View<'_>) -> Option<f64> {
        Self::H.event_time.and_then(|f| f(&self.component, &self.wiring, v))
    }
    fn has_max_step(&self) -> bool {
        Self::H.max_step.is_some()
    }
    fn max_step(&self, v: &View<'_>) -> Option<f64> {
        Self::H.max_step.and_then(|f| f(&self.component, &self.wiring, v))
    }
    fn has_observe(&self) -> bool {
        Self::H.observe.is_some()
    }
    fn observe(&mut self, v: &View<'_>) {
        if let Some(f) = Self::H.observe {
            f(&mut self.component, &self.wiring, v)
        }
    }
    fn warnings(&self, report: &mut dyn FnMut(String)) {
        if let Some(f) = Self::H.warnings {
            f(&self.component, report)
        }
    }
    fn quantity(&self, k: usize, v: &View<'_>) -> f64 {
        self.component.quantity(&self.wiring, k, v)
    }
    fn stored_energy(&self, v: &View<'_>) -> f64 {
        self.component.stored_energy(&self.wiring, v)
    }
    fn dissipated_power(&self, v: &View<'_>) -> f64 {
        self.component.dissipated_power(&self.wiring, v)
    }
    fn supplied_power(&self, v: &View<'_>) -> f64 {
        self.component.supplied_power(&self.wiring, v)
    }
    fn as_any(&self) -> &dyn Any {
        &self.component
    }
}

/// A component added to a circuit and not yet wired.
pub(crate) trait Unwired: Send {
    fn name(&self) -> &str;
    fn descriptor(&self) -> &'static Descriptor;
    fn terminals(&self) -> &[TerminalDecl];
    fn topology(&self) -> Vec<Branch>;
    fn as_any(&self) -> &dyn Any;
    /// Run the component's setup; the wiring, boxed until [`Unwired::wire`].
    fn setup(&self, s: &mut Setup<'_>) -> Result<Box<dyn Any + Send>, BuildError>;
    /// Keep the component with its wiring in the typed groups.
    fn wire(self: Box<Self>, wiring: Box<dyn Any + Send>, comps: &mut crate::group::Components) -> usize;
}

impl<C: Component> Unwired for C {
    fn name(&self) -> &str {
        Component::name(self)
    }
    fn descriptor(&self) -> &'static Descriptor {
        Component::descriptor(self)
    }
    fn terminals(&self) -> &[TerminalDecl] {
        Component::terminals(self)
    }
    fn topology(&self) -> Vec<Branch> {
        Component::topology(self)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn setup(&self, s: &mut Setup<'_>) -> Result<Box<dyn Any + Send>, BuildError> {
        Ok(Box::new(Component::setup(self, s)?))
    }
    fn wire(self: Box<Self>, wiring: Box<dyn Any + Send>, comps: &mut crate::group::Components) -> usize {
        let wiring = *wiring
            .downcast::<C::Wiring>()
            .expect("the wiring is the one this component's setup returned");
        comps.push(Wired {
            component: *self,
            wiring,
        })
    }
}

//! Shared stamps, for every domain: a two-terminal conductance serves the
//! resistor, the damper and the thermal conductor alike; a through source
//! the current source, the torque source and the heat-flow source.

use crate::component::{Load, Setup, View};
use crate::matrix::{Slot, Unknown};

/// A conductance `g` between `a` and `b`: the through variable into `a` is
/// `g·(x_a − x_b)` and into `b` its negative.
#[derive(Debug, Clone, Copy)]
pub struct Conductance {
    /// Terminals.
    pub a: Unknown,
    /// Terminals.
    pub b: Unknown,
    slots: [Slot; 4],
}

impl Conductance {
    /// Reserve the four entries.
    pub fn reserve(s: &mut Setup<'_>, a: Unknown, b: Unknown) -> Self {
        Conductance {
            a,
            b,
            slots: [s.slot(a, a), s.slot(a, b), s.slot(b, a), s.slot(b, b)],
        }
    }
    /// Stamp conductance `g`.
    #[inline]
    pub fn stamp(&self, l: &mut Load<'_>, g: f64) {
        if l.matrix_wanted() {
            l.add_g(self.slots[0], g);
            l.add_g(self.slots[1], -g);
            l.add_g(self.slots[2], -g);
            l.add_g(self.slots[3], g);
        }
    }
    /// Stamp the linearisation of a nonlinear through variable `i(x_a − x_b)`
    /// at the present iterate: `i ≈ i₀ + g·(v − v₀)`, so `G = g`,
    /// `b = g·v₀ − i₀` at `a` and its negative at `b`.
    #[inline]
    pub fn stamp_linearized(&self, l: &mut Load<'_>, i0: f64, g: f64, v0: f64) {
        self.stamp(l, g);
        let ieq = g * v0 - i0;
        l.add_b(self.a, ieq);
        l.add_b(self.b, -ieq);
    }
    /// The across value `x_a − x_b` at the present iterate.
    #[inline]
    pub fn across(&self, l: &Load<'_>) -> f64 {
        l.x(self.a) - l.x(self.b)
    }
    /// The across value `x_a − x_b` in a view (hooks, outputs).
    #[inline]
    pub fn across_in(&self, v: &View<'_>) -> f64 {
        v.across(self.a, self.b)
    }
}

/// One linearised row `f(x) = 0` (or a through variable `f(x)` into the
/// row's node) at the present iterate: `G = ∂f/∂xₖ` at each slot and
/// `b = Σ ∂f/∂xₖ·xₖ − f`, for `terms` = (slot, `∂f/∂xₖ`, `xₖ`). The
/// battery's charge and voltage rows, a thermistor, a heat port.
#[inline]
pub fn linearized_row(l: &mut Load<'_>, row: Unknown, f: f64, terms: &[(Slot, f64, f64)]) {
    let mut b = -f;
    for &(s, d, x) in terms {
        l.add_g(s, d);
        b += d * x;
    }
    l.add_b(row, b);
}

/// A through source: `value` flows from `a` through the source to `b`
/// (SPICE's current-source convention: it leaves node `a`, enters node `b`).
#[inline]
pub fn through_source(l: &mut Load<'_>, a: Unknown, b: Unknown, value: f64) {
    l.add_b(a, -value);
    l.add_b(b, value);
}

/// An across constraint with its branch unknown `j` (an ideal voltage, speed
/// or temperature source): `x_a − x_b = value`, and `j` flows into `a`,
/// through the element, out of `b`.
#[derive(Debug, Clone, Copy)]
pub struct AcrossConstraint {
    /// Terminals.
    pub a: Unknown,
    /// Terminals.
    pub b: Unknown,
    /// Branch unknown.
    pub j: Unknown,
    slots: [Slot; 4],
}

impl AcrossConstraint {
    /// Reserve the entries.
    pub fn reserve(s: &mut Setup<'_>, a: Unknown, b: Unknown, j: Unknown) -> Self {
        AcrossConstraint {
            a,
            b,
            j,
            slots: [s.slot(a, j), s.slot(b, j), s.slot(j, a), s.slot(j, b)],
        }
    }
    /// Stamp the incidence entries (constant) and the right-hand side
    /// `value` of the constraint row.
    #[inline]
    pub fn stamp(&self, l: &mut Load<'_>, value: f64) {
        if l.matrix_wanted() {
            l.add_g(self.slots[0], 1.0);
            l.add_g(self.slots[1], -1.0);
            l.add_g(self.slots[2], 1.0);
            l.add_g(self.slots[3], -1.0);
        }
        l.add_b(self.j, value);
    }
}

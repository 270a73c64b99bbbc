//! [`UnderVoltage`]: a map machine's inverter below its minimum DC voltage.
//!
//! A machine drawing a set power `P` from its bus draws `i = P/v`. Pushed
//! past its source's maximum power point (600 W from 12 V behind 0.1 Ω,
//! whose maximum is 360 W at 6 V) the constant-power branch has no
//! solution, and a current held at `P/v_min` below `v_min` found one at a
//! negative bus voltage (−48 V, 600 A). Below `v_min` the inverter is
//! therefore a constant impedance, as power-system load models convert a
//! constant-power load below their minimum voltage (PSS/E, PowerFactory,
//! Simscape's dynamic load): the torque and the power scale by
//!
//! ```text
//! s(v) = (v/v_min)²,   i = s·P/v = P·v/v_min²,   τ = s·τ_cmd
//! ```
//!
//! continuous with the constant-power law at `v_min` (`i = P/v_min`, full
//! torque there), falling to nothing with the voltage, and linear in `v`:
//! against a 12 V, 0.1 Ω source the bus settles at `v = E/(1 + R·P/v_min²)`,
//! never below zero.
//!
//! Which law holds is a discrete state, switched where the accepted bus
//! voltage crosses `v_min` (as the limiters' regions and the battery's
//! direction are): Newton sees one smooth law within a step. A step whose
//! solution lands on the other side is redone from its start in the other
//! state; at a fold (a demand passing the maximum power point) the bus
//! jumps there, with no crossing in between to locate. While healthy, an
//! iterate below `v_min` draws `P/v_min` as before (a Newton aid, never an
//! accepted point). The machine notes the first accepted time below `v_min`
//! and the lowest voltage, and warns once after the run.

use rcfsim_core::table::short;

/// The derating of a machine's DC-side power below `v_min`, and what the
/// accepted points showed of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnderVoltage {
    v_min: f64,
    /// The first accepted time below `v_min`.
    first: Option<f64>,
    /// The lowest DC voltage seen at an accepted point below `v_min`.
    lowest: f64,
}

impl UnderVoltage {
    /// Constant power at and above `v_min` (V, positive), a constant
    /// impedance below.
    pub fn new(v_min: f64) -> Self {
        UnderVoltage {
            v_min,
            first: None,
            lowest: f64::INFINITY,
        }
    }
    /// The voltage below which the power is derated.
    pub fn v_min(&self) -> f64 {
        self.v_min
    }
    /// Whether the law below `v_min` holds at the DC voltage `v`.
    #[inline]
    pub fn below(&self, v: f64) -> bool {
        v < self.v_min
    }
    /// `(s, ds/dv) = ((v/v_min)², 2·v/v_min²)`, the scale of the torque and
    /// the power below `v_min`.
    #[inline]
    pub fn scale(&self, v: f64) -> (f64, f64) {
        let g = v / (self.v_min * self.v_min);
        (g * v, 2.0 * g)
    }
    /// The DC voltage `v` of an accepted point at time `t`.
    #[inline]
    pub fn see(&mut self, v: f64, t: f64) {
        if self.below(v) {
            if self.first.is_none() {
                self.first = Some(t);
            }
            self.lowest = self.lowest.min(v);
        }
    }
    /// The first accepted time below `v_min`, if any.
    pub fn first(&self) -> Option<f64> {
        self.first
    }
    /// The lowest DC voltage seen below `v_min` (+∞ while none).
    pub fn lowest(&self) -> f64 {
        self.lowest
    }
    /// The warning, if the voltage fell below `v_min`.
    pub fn warning(&self) -> Option<String> {
        let t = self.first?;
        Some(format!(
            "DC voltage below v_min = {} V (first at t = {} s; lowest {} V): its torque and power were derated by \
             (v/v_min)², a constant impedance (a load beyond its source's maximum power point?)",
            short(self.v_min),
            short(t),
            short(self.lowest),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::UnderVoltage;

    #[test]
    fn scale_is_one_at_v_min_and_its_slope_the_derivative() {
        let u = UnderVoltage::new(2.0);
        assert_eq!(u.scale(2.0), (1.0, 1.0));
        assert_eq!(u.scale(1.0), (0.25, 0.5));
        assert_eq!(u.scale(0.0), (0.0, 0.0));
        assert!(u.below(1.999) && !u.below(2.0));
    }

    #[test]
    fn the_warning_gives_the_first_time_and_the_lowest_voltage() {
        let mut u = UnderVoltage::new(1.0);
        u.see(12.0, 0.0);
        assert_eq!(u.warning(), None);
        u.see(0.7, 0.61);
        u.see(0.196721, 0.7);
        u.see(0.6, 0.8);
        let w = u.warning().unwrap();
        assert!(
            w.starts_with("DC voltage below v_min = 1 V (first at t = 0.61 s; lowest 0.196721 V)"),
            "{w}"
        );
    }
}

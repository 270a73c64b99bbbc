//! Physical domains and the nature of each unknown.
//!
//! Every terminal belongs to one domain. A domain has an *across* variable
//! (measured between a node and the reference node `0`) and a *through*
//! variable (flowing into a terminal; positive **into** the component).
//!
//! | domain        | across             | through        |
//! |---------------|--------------------|----------------|
//! | electrical    | voltage, V         | current, A     |
//! | rotational    | angular speed, rad/s | torque, N·m |
//! | translational | linear speed, m/s  | force, N       |
//! | thermal       | temperature, K     | heat flow, W   |
//! | signal        | value, 1           | (none; 1)      |

use std::fmt;

/// A physical domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Domain {
    /// Voltage (V) and current (A).
    Electrical,
    /// Angular speed (rad/s) and torque (N·m).
    Rotational,
    /// Linear speed (m/s) and force (N).
    Translational,
    /// Temperature (K) and heat flow (W).
    Thermal,
    /// Dimensionless control signals. A signal node carries a value; a
    /// block output drives it like an ideal source.
    Signal,
}

impl Domain {
    /// All domains, in a stable order.
    pub const ALL: [Domain; 5] = [
        Domain::Electrical,
        Domain::Rotational,
        Domain::Translational,
        Domain::Thermal,
        Domain::Signal,
    ];

    /// Lower-case name used in messages and netlists.
    pub fn name(self) -> &'static str {
        match self {
            Domain::Electrical => "electrical",
            Domain::Rotational => "rotational",
            Domain::Translational => "translational",
            Domain::Thermal => "thermal",
            Domain::Signal => "signal",
        }
    }

    /// SI unit of the across variable.
    pub fn across_unit(self) -> &'static str {
        match self {
            Domain::Electrical => "V",
            Domain::Rotational => "rad/s",
            Domain::Translational => "m/s",
            Domain::Thermal => "K",
            Domain::Signal => "1",
        }
    }

    /// SI unit of the through variable.
    pub fn through_unit(self) -> &'static str {
        match self {
            Domain::Electrical => "A",
            Domain::Rotational => "N*m",
            Domain::Translational => "N",
            Domain::Thermal => "W",
            Domain::Signal => "1",
        }
    }

    /// Where the operating point's Newton iteration starts an across
    /// unknown: 0, but 293.15 K for temperatures (a temperature-dependent
    /// model evaluated at 0 K is far off its range).
    pub fn initial_guess(self) -> f64 {
        match self {
            Domain::Thermal => 293.15,
            _ => 0.0,
        }
    }

    /// Default absolute Newton tolerance of the across variable
    /// (SPICE's `vntol` for the electrical domain).
    pub fn across_abstol(self) -> f64 {
        match self {
            Domain::Electrical => 1e-6,
            Domain::Rotational => 1e-6,
            Domain::Translational => 1e-6,
            Domain::Thermal => 1e-6,
            Domain::Signal => 1e-9,
        }
    }

    /// Default absolute Newton tolerance of the through variable
    /// (SPICE's `abstol` for the electrical domain).
    pub fn through_abstol(self) -> f64 {
        match self {
            Domain::Electrical => 1e-12,
            Domain::Rotational => 1e-9,
            Domain::Translational => 1e-9,
            Domain::Thermal => 1e-9,
            Domain::Signal => 1e-9,
        }
    }
}

impl fmt::Display for Domain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which variable of its domain an unknown is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variable {
    /// A node's across variable.
    Across,
    /// A through variable kept as an unknown (a voltage-source or inductor
    /// current, a machine torque).
    Through,
}

/// The nature of one unknown of the global system: its domain and variable.
/// It selects the Newton tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Nature {
    /// Domain of the unknown.
    pub domain: Domain,
    /// Across or through.
    pub variable: Variable,
}

impl Nature {
    /// An across variable of `domain`.
    pub const fn across(domain: Domain) -> Self {
        Nature {
            domain,
            variable: Variable::Across,
        }
    }
    /// A through variable of `domain`.
    pub const fn through(domain: Domain) -> Self {
        Nature {
            domain,
            variable: Variable::Through,
        }
    }
    /// Default absolute tolerance for this nature.
    pub fn abstol(self) -> f64 {
        match self.variable {
            Variable::Across => self.domain.across_abstol(),
            Variable::Through => self.domain.through_abstol(),
        }
    }
    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self.variable {
            Variable::Across => self.domain.across_unit(),
            Variable::Through => self.domain.through_unit(),
        }
    }
}

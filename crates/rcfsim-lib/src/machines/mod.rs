//! Electric machines: one file each.
//!
//! - [`DcMachine`] (`dc`): armature R, L, back-EMF and torque constants,
//!   rotor inertia and friction; a conditional heat port.
//! - [`MapMachine`] (`map`): a torque source within its torque and power
//!   limits, its bus power from an efficiency map or a constant.
//! - [`Pmsm`] (`pmsm`): the PMSM dq model behind an averaged inverter; a
//!   conditional heat port. The inverter's conduction and switching
//!   losses are `inverter`'s.
//! - [`Foc`] (`foc`): field-oriented control of the PMSM (MTPA, dq current
//!   PIs by bandwidth, decoupling, voltage limit), a signal block.
//!
//! Below its `v_min` a map machine is a constant impedance, its torque and
//! power derated by `(v/v_min)²` ([`UnderVoltage`], `undervoltage`), and it
//! warns once after the run. The PMSM's inverter is bounded by its bus
//! already (`|v_dq| ≤ v_dc/√3` with `vlimit=1`).
//!
//! The heat ports are Modelica's conditional heat ports: the terminal
//! `heat`, present with the flag parameter `heat=1`
//! ([`HeatPort`](crate::generic::HeatPort)).

mod dc;
mod foc;
mod inverter;
mod map;
mod pmsm;
mod undervoltage;

pub use dc::{DcMachine, DcMachineWiring};
pub use foc::{Foc, FocWiring, MtpaRefs};
pub use map::{MapMachine, MapMachineWiring};
pub use pmsm::{Pmsm, PmsmWiring};
pub use undervoltage::UnderVoltage;

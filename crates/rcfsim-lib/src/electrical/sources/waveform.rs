//! SPICE time functions for the independent sources: DC, PULSE, SIN, PWL,
//! EXP.

use std::f64::consts::PI;

/// A time function with SPICE semantics. Every field is explicit: the
/// netlist layer fills SPICE's defaults (which depend on `TSTEP` and
/// `TSTOP`) before constructing it.
#[derive(Debug, Clone, PartialEq)]
pub enum Waveform {
    /// A constant.
    Dc(f64),
    /// `PULSE(V1 V2 TD TR TF PW PER)`.
    Pulse {
        /// Initial value.
        v1: f64,
        /// Pulsed value.
        v2: f64,
        /// Delay.
        td: f64,
        /// Rise time.
        tr: f64,
        /// Fall time.
        tf: f64,
        /// Pulse width.
        pw: f64,
        /// Period.
        per: f64,
    },
    /// `SIN(VO VA FREQ TD THETA PHASE)`, phase in degrees.
    Sin {
        /// Offset.
        vo: f64,
        /// Amplitude.
        va: f64,
        /// Frequency (Hz).
        freq: f64,
        /// Delay.
        td: f64,
        /// Damping factor (1/s).
        theta: f64,
        /// Phase (degrees).
        phase: f64,
    },
    /// `PWL(T1 V1 T2 V2 …)`: linear between the points, constant outside.
    Pwl(Vec<(f64, f64)>),
    /// `EXP(V1 V2 TD1 TAU1 TD2 TAU2)`.
    Exp {
        /// Initial value.
        v1: f64,
        /// Target value.
        v2: f64,
        /// Rise delay.
        td1: f64,
        /// Rise time constant.
        tau1: f64,
        /// Fall delay.
        td2: f64,
        /// Fall time constant.
        tau2: f64,
    },
}

impl Waveform {
    /// Check the waveform's numbers; `Err` says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Waveform::Dc(v) if v.is_finite() => Ok(()),
            Waveform::Dc(_) => Err("DC value must be finite".into()),
            Waveform::Pulse {
                v1,
                v2,
                td,
                tr,
                tf,
                pw,
                per,
            } => {
                if !finite(&[*v1, *v2, *td, *tr, *tf, *pw, *per]) {
                    return Err("PULSE values must be finite".into());
                }
                if *tr <= 0.0 || *tf <= 0.0 {
                    return Err("PULSE rise and fall times must be positive".into());
                }
                if *pw < 0.0 || *td < 0.0 {
                    return Err("PULSE width and delay must not be negative".into());
                }
                if *per < tr + pw + tf {
                    return Err("PULSE period must be at least TR + PW + TF".into());
                }
                Ok(())
            }
            Waveform::Sin {
                vo,
                va,
                freq,
                td,
                theta,
                phase,
            } => {
                if !finite(&[*vo, *va, *freq, *td, *theta, *phase]) {
                    return Err("SIN values must be finite".into());
                }
                if *freq < 0.0 {
                    return Err("SIN frequency must not be negative".into());
                }
                Ok(())
            }
            Waveform::Pwl(pts) => {
                if pts.is_empty() {
                    return Err("PWL needs at least one (time, value) pair".into());
                }
                if !pts.iter().all(|(t, v)| t.is_finite() && v.is_finite()) {
                    return Err("PWL values must be finite".into());
                }
                if pts.windows(2).any(|w| w[1].0 < w[0].0) {
                    return Err("PWL times must not decrease".into());
                }
                Ok(())
            }
            Waveform::Exp {
                v1,
                v2,
                td1,
                tau1,
                td2,
                tau2,
            } => {
                if !finite(&[*v1, *v2, *td1, *tau1, *td2, *tau2]) {
                    return Err("EXP values must be finite".into());
                }
                if *tau1 <= 0.0 || *tau2 <= 0.0 {
                    return Err("EXP time constants must be positive".into());
                }
                Ok(())
            }
        }
    }

    /// Value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Waveform::Dc(v) => *v,
            Waveform::Pulse {
                v1,
                v2,
                td,
                tr,
                tf,
                pw,
                per,
            } => {
                if t <= *td {
                    return *v1;
                }
                let tt = (t - td) % per;
                if tt < *tr {
                    v1 + (v2 - v1) * tt / tr
                } else if tt <= tr + pw {
                    *v2
                } else if tt < tr + pw + tf {
                    v2 + (v1 - v2) * (tt - tr - pw) / tf
                } else {
                    *v1
                }
            }
            Waveform::Sin {
                vo,
                va,
                freq,
                td,
                theta,
                phase,
            } => {
                let ph = phase * PI / 180.0;
                if t <= *td {
                    vo + va * ph.sin()
                } else {
                    let s = t - td;
                    vo + va * (-s * theta).exp() * (2.0 * PI * freq * s + ph).sin()
                }
            }
            Waveform::Pwl(pts) => {
                let k = pts.partition_point(|&(tk, _)| tk <= t);
                if k == 0 {
                    pts[0].1
                } else if k == pts.len() {
                    pts[k - 1].1
                } else {
                    let (t0, v0) = pts[k - 1];
                    let (t1, v1) = pts[k];
                    if t1 == t0 {
                        v1
                    } else {
                        v0 + (v1 - v0) * (t - t0) / (t1 - t0)
                    }
                }
            }
            Waveform::Exp {
                v1,
                v2,
                td1,
                tau1,
                td2,
                tau2,
            } => {
                let mut v = *v1;
                if t > *td1 {
                    v += (v2 - v1) * (1.0 - (-(t - td1) / tau1).exp());
                }
                if t > *td2 {
                    v += (v1 - v2) * (1.0 - (-(t - td2) / tau2).exp());
                }
                v
            }
        }
    }

    /// True when the waveform has corners.
    pub fn has_breakpoints(&self) -> bool {
        !matches!(self, Waveform::Dc(_))
    }

    /// First corner strictly after `t`.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        match self {
            Waveform::Dc(_) => None,
            Waveform::Pulse {
                td, tr, tf, pw, per, ..
            } => {
                let offs = [0.0, *tr, tr + pw, tr + pw + tf];
                let k0 = if t <= *td { 0.0 } else { ((t - td) / per).floor() };
                for k in [k0, k0 + 1.0] {
                    for o in offs {
                        let b = td + k * per + o;
                        if b > t {
                            return Some(b);
                        }
                    }
                }
                None
            }
            Waveform::Sin { td, .. } => (*td > t).then_some(*td),
            Waveform::Pwl(pts) => pts.get(pts.partition_point(|p| p.0 <= t)).map(|p| p.0),
            Waveform::Exp { td1, td2, .. } => [*td1, *td2].into_iter().filter(|&b| b > t).reduce(f64::min),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pulse_follows_spice_definition() {
        let w = Waveform::Pulse {
            v1: 0.0,
            v2: 1.0,
            td: 1.0,
            tr: 0.5,
            tf: 0.5,
            pw: 1.0,
            per: 4.0,
        };
        assert_eq!(w.value(0.5), 0.0);
        assert_eq!(w.value(1.25), 0.5);
        assert_eq!(w.value(2.0), 1.0);
        assert_eq!(w.value(2.75), 0.5);
        assert_eq!(w.value(4.0), 0.0);
        assert_eq!(w.value(5.25), 0.5);
        assert_eq!(w.next_breakpoint(0.0), Some(1.0));
        assert_eq!(w.next_breakpoint(1.0), Some(1.5));
        assert_eq!(w.next_breakpoint(3.0), Some(5.0));
    }

    #[test]
    fn pwl_interpolates_and_holds() {
        let w = Waveform::Pwl(vec![(1.0, 2.0), (3.0, 4.0)]);
        assert_eq!(w.value(0.0), 2.0);
        assert_eq!(w.value(2.0), 3.0);
        assert_eq!(w.value(9.0), 4.0);
        assert_eq!(w.next_breakpoint(1.0), Some(3.0));
        assert!(Waveform::Pwl(vec![(1.0, 0.0), (0.5, 1.0)]).validate().is_err());
    }

    #[test]
    fn sin_and_exp() {
        let s = Waveform::Sin {
            vo: 1.0,
            va: 2.0,
            freq: 1.0,
            td: 0.0,
            theta: 0.0,
            phase: 90.0,
        };
        assert!((s.value(0.0) - 3.0).abs() < 1e-12);
        assert!((s.value(0.5) + 1.0).abs() < 1e-12);
        let e = Waveform::Exp {
            v1: 0.0,
            v2: 1.0,
            td1: 0.0,
            tau1: 1.0,
            td2: 10.0,
            tau2: 1.0,
        };
        assert!((e.value(1.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
    }
}

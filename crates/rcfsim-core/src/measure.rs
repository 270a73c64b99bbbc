//! Measurements over a transient's output rows, as ngspice's `.meas tran`
//! computes them, streamed: each [`Measurement`] sees the rows as they are
//! written (time and the values of its signals) and keeps only what it
//! needs, so a measure over a 6M-row run costs no memory.
//!
//! - `FIND y AT=t`: `y` linearly interpolated at `t`;
//! - `WHEN y=level [RISE|FALL|CROSS=n|LAST] [TD=d]`: the time of the `n`th
//!   crossing (linear interpolation between the rows around it);
//! - `FIND y WHEN z=level …`: `y` at that time;
//! - `MAX|MIN|PP|AVG|RMS|INTEG y [FROM=t1] [TO=t2]`: over the window, with
//!   the window's ends interpolated; `AVG`, `RMS` and `INTEG` by the
//!   trapezoidal rule;
//! - `TRIG … TARG …`: the target crossing's time less the trigger's.
//!
//! The netlist layer parses `.meas` lines into these and evaluates the
//! expressions of the signals per row; `PARAM='…'` measures combine
//! results afterwards (they need no rows).

use thiserror::Error;

/// Which crossings of a level count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edge {
    /// Upward crossings.
    Rise,
    /// Downward crossings.
    Fall,
    /// Both.
    Cross,
}

/// Which of the counted crossings is meant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nth {
    /// The `n`th (1-based).
    Number(u32),
    /// The last one in the run.
    Last,
}

/// A crossing condition: `y = level`, counting `edge` crossings after
/// `td`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct When {
    /// The level.
    pub level: f64,
    /// Which crossings count.
    pub edge: Edge,
    /// Which one.
    pub nth: Nth,
    /// Crossings before this time do not count (ngspice's `TD`).
    pub td: f64,
}

impl When {
    /// The first crossing of `level` in either direction.
    pub fn cross(level: f64) -> When {
        When {
            level,
            edge: Edge::Cross,
            nth: Nth::Number(1),
            td: 0.0,
        }
    }
}

/// A statistic over a window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stat {
    /// Largest value.
    Max,
    /// Smallest value.
    Min,
    /// Largest less smallest.
    Pp,
    /// Time average.
    Avg,
    /// Root mean square.
    Rms,
    /// Time integral.
    Integ,
}

/// What a measurement computes (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// `FIND y AT=t` (signal 0).
    FindAt(f64),
    /// `WHEN y=…` (signal 0): a time.
    When(When),
    /// `FIND y WHEN z=…`: `y` is signal 0, `z` signal 1.
    FindWhen(When),
    /// A statistic of signal 0 over `[from, to]`.
    Stat {
        /// Which.
        stat: Stat,
        /// Window start (`None`: the first row).
        from: Option<f64>,
        /// Window end (`None`: the last row).
        to: Option<f64>,
    },
    /// `TRIG` on signal 0, `TARG` on signal 1: the time between.
    TrigTarg(When, When),
}

/// Why a measurement has no value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeasureError {
    /// The time asked for is outside the run.
    #[error("time {0:e} s is outside the run")]
    OutOfRange(f64),
    /// The crossing never happened.
    #[error("{what} never crossed {level:e} as asked")]
    NoCrossing {
        /// `trigger`, `target` or `signal`.
        what: &'static str,
        /// The level.
        level: f64,
    },
    /// The window holds no time (FROM ≥ TO, or outside the run).
    #[error("the window [{from:e}, {to:e}] s holds no part of the run")]
    EmptyWindow {
        /// Start.
        from: f64,
        /// End.
        to: f64,
    },
}

/// A crossing counter over one signal.
#[derive(Debug, Clone, Copy)]
struct Crossings {
    when: When,
    count: u32,
    /// The time of the counted crossing that answers (the `n`th, or the
    /// latest for `LAST`).
    found: Option<f64>,
}

impl Crossings {
    fn new(when: When) -> Self {
        Crossings {
            when,
            count: 0,
            found: None,
        }
    }
    fn done(&self) -> bool {
        matches!(self.when.nth, Nth::Number(_)) && self.found.is_some()
    }
    /// The segment from `(t0, y0)` to `(t1, y1)`: a crossing in it, if one
    /// counts (a crossing exactly at `t0` belongs to the segment before).
    fn segment(&mut self, t0: f64, y0: f64, t1: f64, y1: f64) -> Option<f64> {
        if self.done() {
            return None;
        }
        let (d0, d1) = (y0 - self.when.level, y1 - self.when.level);
        let rising = d0 < 0.0 && d1 >= 0.0;
        let falling = d0 > 0.0 && d1 <= 0.0;
        let counts = match self.when.edge {
            Edge::Rise => rising,
            Edge::Fall => falling,
            Edge::Cross => rising || falling,
        };
        if !counts {
            return None;
        }
        // y − level goes linearly from d0 to d1 (d0 ≠ 0 here).
        let t = t0 + (t1 - t0) * d0 / (d0 - d1);
        if t < self.when.td {
            return None;
        }
        self.count += 1;
        match self.when.nth {
            Nth::Number(n) if self.count == n => self.found = Some(t),
            Nth::Last => self.found = Some(t),
            Nth::Number(_) => {}
        }
        self.found.filter(|&f| f == t)
    }
}

/// The running state of one measurement.
#[derive(Debug, Clone)]
pub struct Measurement {
    kind: Kind,
    /// The previous row: time and the signals' values.
    prev: Option<(f64, [f64; 2])>,
    first_t: f64,
    /// `FindAt`, `FindWhen`: the value found.
    value: Option<f64>,
    a: Option<Crossings>,
    b: Option<Crossings>,
    /// `Stat`: the extreme values, the integrals of y and y², the time
    /// covered.
    max: f64,
    min: f64,
    int: f64,
    int2: f64,
    covered: f64,
    seen: bool,
}

impl Measurement {
    /// A measurement of `kind`.
    pub fn new(kind: Kind) -> Self {
        let (a, b) = match kind {
            Kind::When(w) | Kind::FindWhen(w) => (Some(Crossings::new(w)), None),
            Kind::TrigTarg(t, g) => (Some(Crossings::new(t)), Some(Crossings::new(g))),
            _ => (None, None),
        };
        Measurement {
            kind,
            prev: None,
            first_t: f64::NAN,
            value: None,
            a,
            b,
            max: f64::NEG_INFINITY,
            min: f64::INFINITY,
            int: 0.0,
            int2: 0.0,
            covered: 0.0,
            seen: false,
        }
    }

    /// How many signals it reads (1 or 2).
    pub fn signals(&self) -> usize {
        match self.kind {
            Kind::FindWhen(_) | Kind::TrigTarg(..) => 2,
            _ => 1,
        }
    }

    /// The next row: time `t` and the values of its signals (as many as
    /// [`Measurement::signals`]; the rest ignored).
    pub fn push(&mut self, t: f64, y: &[f64]) {
        let y = [y[0], y.get(1).copied().unwrap_or(f64::NAN)];
        let Some((t0, y0)) = self.prev.replace((t, y)) else {
            self.first_t = t;
            self.first_row(t, y);
            return;
        };
        if t <= t0 {
            return;
        }
        match self.kind {
            Kind::FindAt(at) => {
                if self.value.is_none() && at > t0 && at <= t {
                    self.value = Some(lerp(t0, y0[0], t, y[0], at));
                }
            }
            Kind::When(_) => {
                if let Some(c) = self.a.as_mut() {
                    c.segment(t0, y0[0], t, y[0]);
                }
            }
            Kind::FindWhen(_) => {
                if let Some(c) = self.a.as_mut() {
                    if let Some(tc) = c.segment(t0, y0[1], t, y[1]) {
                        self.value = Some(lerp(t0, y0[0], t, y[0], tc));
                    }
                }
            }
            Kind::TrigTarg(..) => {
                if let Some(c) = self.a.as_mut() {
                    c.segment(t0, y0[0], t, y[0]);
                }
                if let Some(c) = self.b.as_mut() {
                    c.segment(t0, y0[1], t, y[1]);
                }
            }
            Kind::Stat { from, to, .. } => {
                // The part of [t0, t] inside the window, its ends interpolated.
                let lo = from.map_or(t0, |f| f.max(t0));
                let hi = to.map_or(t, |e| e.min(t));
                if hi >= lo {
                    let (ya, yb) = (lerp(t0, y0[0], t, y[0], lo), lerp(t0, y0[0], t, y[0], hi));
                    self.extreme(ya);
                    self.extreme(yb);
                    let h = hi - lo;
                    self.int += 0.5 * h * (ya + yb);
                    // ∫y² over a linear piece, exactly: h·(ya² + ya·yb + yb²)/3.
                    self.int2 += h * (ya * ya + ya * yb + yb * yb) / 3.0;
                    self.covered += h;
                }
            }
        }
    }

    fn first_row(&mut self, t: f64, y: [f64; 2]) {
        match self.kind {
            Kind::FindAt(at) if at == t => self.value = Some(y[0]),
            Kind::Stat { from, to, .. } => {
                let inside = from.is_none_or(|f| f <= t) && to.is_none_or(|e| e >= t);
                if inside {
                    self.extreme(y[0]);
                }
            }
            _ => {}
        }
    }

    fn extreme(&mut self, y: f64) {
        self.max = self.max.max(y);
        self.min = self.min.min(y);
        self.seen = true;
    }

    /// The result after the last row.
    pub fn finish(&self) -> Result<f64, MeasureError> {
        let last_t = self.prev.map_or(f64::NAN, |(t, _)| t);
        match self.kind {
            Kind::FindAt(at) => self.value.ok_or(MeasureError::OutOfRange(at)),
            Kind::When(w) => self.a.and_then(|c| c.found).ok_or(MeasureError::NoCrossing {
                what: "signal",
                level: w.level,
            }),
            Kind::FindWhen(w) => {
                // The value where the crossing was found; LAST: re-derived
                // as the latest (value is overwritten at every one).
                self.value.ok_or(MeasureError::NoCrossing {
                    what: "signal",
                    level: w.level,
                })
            }
            Kind::TrigTarg(tw, gw) => {
                let trig = self.a.and_then(|c| c.found).ok_or(MeasureError::NoCrossing {
                    what: "trigger",
                    level: tw.level,
                })?;
                let targ = self.b.and_then(|c| c.found).ok_or(MeasureError::NoCrossing {
                    what: "target",
                    level: gw.level,
                })?;
                Ok(targ - trig)
            }
            Kind::Stat { stat, from, to } => {
                let empty = || MeasureError::EmptyWindow {
                    from: from.unwrap_or(self.first_t),
                    to: to.unwrap_or(last_t),
                };
                if !self.seen {
                    return Err(empty());
                }
                match stat {
                    Stat::Max => Ok(self.max),
                    Stat::Min => Ok(self.min),
                    Stat::Pp => Ok(self.max - self.min),
                    Stat::Integ => Ok(self.int),
                    Stat::Avg | Stat::Rms if self.covered <= 0.0 => Err(empty()),
                    Stat::Avg => Ok(self.int / self.covered),
                    Stat::Rms => Ok((self.int2 / self.covered).sqrt()),
                }
            }
        }
    }
}

/// `y` at `t` on the line through `(t0, y0)` and `(t1, y1)`.
fn lerp(t0: f64, y0: f64, t1: f64, y1: f64, t: f64) -> f64 {
    if t == t1 {
        return y1;
    }
    if t == t0 {
        return y0;
    }
    y0 + (y1 - y0) * (t - t0) / (t1 - t0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Feed `f(t)` at `n + 1` rows on `[0, stop]`.
    fn run(kind: Kind, n: usize, stop: f64, f: impl Fn(f64) -> [f64; 2]) -> Result<f64, MeasureError> {
        let mut m = Measurement::new(kind);
        for k in 0..=n {
            let t = stop * k as f64 / n as f64;
            m.push(t, &f(t));
        }
        m.finish()
    }

    fn one(f: impl Fn(f64) -> f64) -> impl Fn(f64) -> [f64; 2] {
        move |t| [f(t), 0.0]
    }

    #[test]
    fn statistics_of_a_sine_match_their_integrals() {
        // sin(2π·50·t) over 0..40 ms (two periods), 4,001 rows: the
        // trapezoidal errors are O(h²) ≈ (1e-5·2π·50)²/12 of the amplitude.
        let f = one(|t| (2.0 * PI * 50.0 * t).sin());
        let stat = |stat, from, to| run(Kind::Stat { stat, from, to }, 4000, 0.04, &f).unwrap();
        assert!(stat(Stat::Avg, None, None).abs() < 1e-9);
        assert!((stat(Stat::Rms, None, None) - 0.5f64.sqrt()).abs() < 1e-6);
        assert!((stat(Stat::Max, None, None) - 1.0).abs() < 1e-6);
        assert!((stat(Stat::Pp, None, None) - 2.0).abs() < 1e-6);
        // Half a period from 0 to 10 ms: ∫sin = 2/ω, average 2/π.
        let w = 2.0 * PI * 50.0;
        assert!((stat(Stat::Integ, Some(0.0), Some(0.01)) - 2.0 / w).abs() < 1e-8);
        assert!((stat(Stat::Avg, Some(0.0), Some(0.01)) - 2.0 / PI).abs() < 1e-6);
        // A window whose ends fall between rows (rows every 10 µs): its ends
        // interpolated, not rounded to rows (which would be off by ~2e-6).
        let exact = ((w * 0.001234).cos() - (w * 0.009876).cos()) / w;
        assert!(
            (stat(Stat::Integ, Some(0.001234), Some(0.009876)) - exact).abs() < 1e-7,
            "{exact}"
        );
    }

    #[test]
    fn a_ramp_is_integrated_exactly() {
        // Linear pieces are exact for INTEG, AVG and (∫y² per piece) RMS.
        let f = one(|t| 3.0 * t + 1.0);
        let integ = run(
            Kind::Stat {
                stat: Stat::Integ,
                from: Some(0.25),
                to: Some(0.75),
            },
            10,
            1.0,
            &f,
        );
        assert!((integ.unwrap() - (1.5 * (0.75f64.powi(2) - 0.25f64.powi(2)) + 0.5)).abs() < 1e-14);
        let rms = run(
            Kind::Stat {
                stat: Stat::Rms,
                from: None,
                to: None,
            },
            7,
            1.0,
            &f,
        )
        .unwrap();
        // ∫(3t+1)² on [0,1] = ((4)³ − 1)/9 = 7.
        assert!((rms - 7f64.sqrt()).abs() < 1e-14, "{rms}");
    }

    #[test]
    fn crossings_are_counted_and_interpolated() {
        // sin(2πt) crosses 0.5 rising at 1/12 + k and falling at 5/12 + k.
        let f = one(|t| (2.0 * PI * t).sin());
        let when = |edge, nth, td| {
            run(
                Kind::When(When {
                    level: 0.5,
                    edge,
                    nth,
                    td,
                }),
                3000,
                3.0,
                &f,
            )
            .unwrap()
        };
        let tol = 2e-6; // linear interpolation between rows 1 ms apart
        assert!((when(Edge::Rise, Nth::Number(2), 0.0) - (1.0 + 1.0 / 12.0)).abs() < tol);
        assert!((when(Edge::Fall, Nth::Number(1), 0.0) - 5.0 / 12.0).abs() < tol);
        assert!((when(Edge::Cross, Nth::Number(3), 0.0) - (1.0 + 1.0 / 12.0)).abs() < tol);
        assert!((when(Edge::Rise, Nth::Last, 0.0) - (2.0 + 1.0 / 12.0)).abs() < tol);
        assert!((when(Edge::Rise, Nth::Number(1), 1.5) - (2.0 + 1.0 / 12.0)).abs() < tol);
        let never = run(Kind::When(When::cross(2.0)), 100, 1.0, &f);
        assert!(matches!(never, Err(MeasureError::NoCrossing { .. })));
    }

    #[test]
    fn find_at_and_find_when_and_trig_targ() {
        // y = t², z = t: FIND y WHEN z=0.3 is 0.09 (linear between rows:
        // within h²/4), FIND y AT=0.5 is 0.25 ± h²/4.
        let f = |t: f64| [t * t, t];
        let h2 = 1e-6;
        let at = run(Kind::FindAt(0.5), 1000, 1.0, f).unwrap();
        assert!((at - 0.25).abs() < h2, "{at}");
        let fw = run(Kind::FindWhen(When::cross(0.3)), 1000, 1.0, f).unwrap();
        assert!((fw - 0.09).abs() < h2, "{fw}");
        // From z = 0.2 to y = 0.49 (t = 0.7): 0.5 s.
        let tt = run(Kind::TrigTarg(When::cross(0.2), When::cross(0.49)), 1000, 1.0, |t| {
            [t, t * t]
        })
        .unwrap();
        assert!((tt - 0.5).abs() < 1e-6, "{tt}");
        assert!(matches!(
            run(Kind::FindAt(2.0), 10, 1.0, f),
            Err(MeasureError::OutOfRange(_))
        ));
        assert_eq!(run(Kind::FindAt(0.0), 10, 1.0, f).unwrap(), 0.0);
    }
}

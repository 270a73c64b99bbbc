//! The recorder: probe values at accepted points, the output times
//! (`start`, then every `step` up to `stop`), and the rows sent to the sink.
//!
//! Fixed stepping lands on every output time, so a row is the probes at
//! the step's end ([`Recorder::write_landed`]). Adaptive steps pass output
//! times: the rows are interpolated from the last three accepted points
//! ([`Recorder::write_interpolated`]). Buffers are sized at
//! [`Recorder::begin`]; recording allocates nothing after it.

use crate::component::View;
use crate::error::SimError;
use crate::group::Components;
use crate::record::{eval, Column, Sink};
use crate::sim::columns::non_finite_output;
use crate::sim::grid::Grid;
use crate::sim::newton::all_finite_probe;
use crate::sim::UnknownInfo;

/// Probe values and output times of a transient run.
#[derive(Debug, Default)]
pub(crate) struct Recorder {
    /// The probes at the last evaluation, or an interpolated row.
    row: Vec<f64>,
    /// Probe values at the last three accepted points, newest first.
    hist: [Vec<f64>; 3],
    hist_t: [f64; 3],
    hist_len: usize,
    /// The output times, `k·step` from the step counter.
    grid: Grid,
    /// First and last output time.
    start: f64,
    stop: f64,
    /// Times this close count as equal.
    snap: f64,
    /// Index of the next output time, `k·step`.
    k: u64,
    /// That time, `grid.at(k)` (kept with `k`: a division per change, not
    /// per question).
    t_k: f64,
}

impl Recorder {
    /// Size the buffers for `ncols` probes and clear the history.
    pub fn begin(&mut self, ncols: usize) {
        self.row = vec![0.0; ncols];
        self.hist = [vec![0.0; ncols], vec![0.0; ncols], vec![0.0; ncols]];
        self.hist_len = 0;
    }

    /// Set the output times: every `step` from `start` to `stop`, the
    /// first one after 0 next; times within `snap` are equal.
    pub fn grid(&mut self, step: f64, start: f64, stop: f64, snap: f64) {
        (self.grid, self.start, self.stop, self.snap) = (Grid::new(step), start, stop, snap);
        self.k = 1;
        self.t_k = self.grid.at(1);
    }

    /// On to the next output time.
    fn advance(&mut self) {
        self.k += 1;
        self.t_k = self.grid.at(self.k);
    }

    /// The probes' values (after [`Recorder::eval`] or an interpolation).
    pub fn row(&self) -> &[f64] {
        &self.row
    }

    /// Evaluate the probes at the solution `v`. A value that is not finite
    /// (a quantity that divides by a vanishing mass, say, while the
    /// unknowns stay finite) is an error: the index of the first such
    /// column.
    pub fn eval(&mut self, cols: &[Column], v: &View<'_>, comps: &Components) -> Result<(), usize> {
        for (b, c) in self.row.iter_mut().zip(cols) {
            *b = eval(&c.probe, v, comps);
        }
        self.check_row()
    }

    /// The index of the row's first value that is not finite, if any (a
    /// vectorised test, then the search).
    fn check_row(&self) -> Result<(), usize> {
        if all_finite_probe(&self.row).is_finite() {
            return Ok(());
        }
        Err(self.row.iter().position(|v| !v.is_finite()).unwrap_or(0))
    }

    /// Keep the present row as the accepted point at `t`.
    pub fn push(&mut self, t: f64) {
        self.hist.rotate_right(1);
        self.hist_t.rotate_right(1);
        self.hist[0].copy_from_slice(&self.row);
        self.hist_t[0] = t;
        self.hist_len = (self.hist_len + 1).min(3);
    }

    /// The next output time (the stepping must land on it in fixed mode).
    pub fn next_output(&self) -> f64 {
        self.t_k.min(self.stop)
    }

    /// Whether a step ending at `t` lands on the next output time.
    pub fn lands(&self, t: f64) -> bool {
        (t - self.next_output()).abs() <= Grid::tol(self.snap, t)
    }

    /// After a step that ended at `t`: if it landed on the next output
    /// time, write the present row there (unless before `start`).
    pub fn write_landed(&mut self, t: f64, sink: &mut dyn Sink) -> Result<(), SimError> {
        let t_out = self.next_output();
        if self.lands(t) {
            if t_out >= self.start - self.snap {
                sink.row(t_out, &self.row)?;
            }
            self.advance();
        }
        Ok(())
    }

    /// The run stops at the accepted point `t` (a stop condition): its row,
    /// unless it was just written as an output time (after
    /// [`write_landed`](Recorder::write_landed) or
    /// [`write_interpolated`](Recorder::write_interpolated)).
    pub fn write_stop(&mut self, t: f64, sink: &mut dyn Sink) -> Result<(), SimError> {
        if self.k > 1 && (self.grid.at(self.k - 1) - t).abs() <= Grid::tol(self.snap, t) {
            return Ok(());
        }
        // Adaptive stepping keeps the accepted point in the history (the
        // row may hold an interpolation); fixed stepping in the row.
        let row = if self.hist_len > 0 && self.hist_t[0] == t {
            &self.hist[0]
        } else {
            &self.row
        };
        if t >= self.start - self.snap {
            sink.row(t, row)?;
        }
        Ok(())
    }

    /// Skip the output times a step to `t` passed without landing on them
    /// (none in fixed stepping, where every output time is a stopping point).
    pub fn skip_passed(&mut self, t: f64) {
        let tol = Grid::tol(self.snap, t);
        while self.t_k <= t + tol && self.t_k <= self.stop {
            self.advance();
        }
    }

    /// After an accepted step to `t_new` (pushed with [`Recorder::push`]):
    /// write every output time in `(t, t_new]`, interpolated; a value
    /// that is not finite (an interpolation that overflowed) is an error
    /// naming the column.
    pub fn write_interpolated(
        &mut self,
        t_new: f64,
        last_disc_t: f64,
        sink: &mut dyn Sink,
        (cols, unknowns, comps): (&[Column], &[UnknownInfo], &Components),
    ) -> Result<(), SimError> {
        loop {
            let t_out = self.t_k;
            let tol = Grid::tol(self.snap, t_out);
            if t_out > t_new + tol || t_out > self.stop + tol {
                break;
            }
            if t_out >= self.start - tol {
                self.interpolate(t_out.min(self.stop), last_disc_t);
                if let Err(k) = self.check_row() {
                    return Err(non_finite_output(t_out.min(self.stop), &cols[k], unknowns, comps));
                }
                sink.row(t_out.min(self.stop), &self.row)?;
            }
            self.advance();
        }
        Ok(())
    }

    /// Write into the row the probe values interpolated at `t` from the
    /// recorded accepted points: quadratic (Lagrange) where three points lie
    /// after the last discontinuity, else linear.
    pub fn interpolate(&mut self, t: f64, last_disc_t: f64) {
        let ts = self.hist_t;
        let len = self.hist_len;
        let quad = len >= 3 && ts[2] >= last_disc_t - 1e-300 && ts[1] > last_disc_t;
        let quad = quad && ts[1] >= last_disc_t;
        if (t - ts[0]).abs() <= 1e-15 * t.abs().max(1.0) || len < 2 {
            self.row.copy_from_slice(&self.hist[0]);
            return;
        }
        if quad {
            let (t0, t1, t2) = (ts[0], ts[1], ts[2]);
            let l0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2));
            let l1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2));
            let l2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1));
            for k in 0..self.row.len() {
                self.row[k] = l0 * self.hist[0][k] + l1 * self.hist[1][k] + l2 * self.hist[2][k];
            }
        } else {
            let (t0, t1) = (ts[0], ts[1]);
            let w = (t - t1) / (t0 - t1);
            for k in 0..self.row.len() {
                self.row[k] = w * self.hist[0][k] + (1.0 - w) * self.hist[1][k];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::MemorySink;

    /// Two probes, `p(t) = 2 − t + 3t²` and `1 + 4t`, recorded at `ts`.
    fn recorded(ts: &[f64]) -> Recorder {
        let mut r = Recorder::default();
        r.begin(2);
        for &t in ts {
            r.row.copy_from_slice(&[2.0 - t + 3.0 * t * t, 1.0 + 4.0 * t]);
            r.push(t);
        }
        r
    }

    /// Three points after the last discontinuity: the quadratic is
    /// reproduced exactly (to rounding) between them and beyond the newest.
    #[test]
    fn quadratic_interpolation_is_exact_for_a_parabola() {
        let mut r = recorded(&[0.1, 0.35, 0.5]);
        for t in [0.1, 0.2, 0.37, 0.45, 0.5] {
            r.interpolate(t, 0.0);
            let want = 2.0 - t + 3.0 * t * t;
            assert!((r.row()[0] - want).abs() < 1e-14, "t = {t}: {} vs {want}", r.row()[0]);
            assert!((r.row()[1] - (1.0 + 4.0 * t)).abs() < 1e-14);
        }
    }

    /// A discontinuity at the middle point: only the two points after it
    /// are used (linear), which is exact for the linear probe and misses
    /// the parabola by its chord error `3·(t − t₁)(t₀ − t)`.
    #[test]
    fn linear_after_a_discontinuity() {
        let mut r = recorded(&[0.1, 0.35, 0.5]);
        let t = 0.4;
        r.interpolate(t, 0.35);
        let chord = 3.0 * (t - 0.35) * (0.5 - t);
        assert!((r.row()[0] - (2.0 - t + 3.0 * t * t + chord)).abs() < 1e-14);
        assert!((r.row()[1] - (1.0 + 4.0 * t)).abs() < 1e-14);
        // One point only: the row is that point.
        let mut r = recorded(&[0.5]);
        r.interpolate(0.3, 0.0);
        assert_eq!(r.row(), &[2.0 - 0.5 + 0.75, 3.0]);
    }

    /// Output every 0.1 from 0.15 to 0.45 while steps end at 0.13, 0.32 and
    /// 0.5: the rows at 0.2, 0.3 (in the second step) and 0.4 (in the
    /// third); none before `start`, and none at a `stop` that is not an
    /// output time (as the adaptive driver has always done).
    #[test]
    fn interpolated_rows_at_the_output_times() {
        let mut r = recorded(&[0.0]);
        r.grid(0.1, 0.15, 0.45, 1e-12);
        let mut sink = MemorySink::default();
        let (cols, comps): (Vec<Column>, _) = (Vec::new(), Components::default());
        for t in [0.13, 0.32, 0.5] {
            r.row.copy_from_slice(&[2.0 - t + 3.0 * t * t, 1.0 + 4.0 * t]);
            r.push(t);
            r.write_interpolated(t, 0.0, &mut sink, (&cols, &[], &comps)).unwrap();
        }
        let want_t = [0.2, 0.3, 0.4];
        assert_eq!(sink.time.len(), want_t.len(), "{:?}", sink.time);
        for (k, (&t, &w)) in sink.time.iter().zip(&want_t).enumerate() {
            assert!((t - w).abs() < 1e-15, "{t} vs {w}");
            assert!((sink.data[2 * k] - (2.0 - w + 3.0 * w * w)).abs() < 1e-13);
            assert!((sink.data[2 * k + 1] - (1.0 + 4.0 * w)).abs() < 1e-13);
        }
    }

    /// Landing: a row only at an output time (within `snap`), the next
    /// output time then advances; passed times are skipped.
    #[test]
    fn rows_where_the_steps_land() {
        let mut r = recorded(&[0.0]);
        r.grid(0.5, 0.0, 1.2, 1e-9);
        let mut sink = MemorySink::default();
        r.write_landed(0.25, &mut sink).unwrap();
        assert_eq!(r.next_output(), 0.5);
        r.write_landed(0.5 + 1e-10, &mut sink).unwrap();
        assert_eq!(r.next_output(), 1.0);
        r.skip_passed(1.1);
        assert_eq!(r.next_output(), 1.2, "1.5 clipped to stop");
        r.write_landed(1.2, &mut sink).unwrap();
        assert_eq!(sink.time, vec![0.5, 1.2]);
    }
}

//! Times on a fixed grid, from the step counter: `t_k = k·h`, never
//! accumulated (an accumulated time drifts by an ulp a step, and from some
//! `k` on a row is missed). Where `h` is a short decimal (`m·10⁻ᵉ` exactly,
//! as a user writes `0.0025` or `1e-4`), `t_k = (k·m)/10ᵉ`: the double
//! nearest the decimal `k·h`, so the 525th output of `1e-4` prints as
//! `0.0525`, not `0.052500000000000005`.

/// Integers up to 2⁵³ are exact in an `f64`.
const EXACT_INT: u64 = 1 << 53;

/// A fixed grid of step `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Grid {
    h: f64,
    /// `h = num / den` exactly, `den` a power of ten (≤ 10²²: exact), when
    /// there is such a short form; `num = 0` when there is not.
    num: u64,
    den: f64,
}

impl Default for Grid {
    fn default() -> Self {
        Grid::new(1.0)
    }
}

impl Grid {
    /// The grid of step `h` (positive and finite).
    pub fn new(h: f64) -> Grid {
        let mut den = 1.0f64;
        for _ in 0..=22 {
            let m = (h * den).round();
            if m >= 1.0 && m < EXACT_INT as f64 && m / den == h {
                return Grid { h, num: m as u64, den };
            }
            den *= 10.0;
        }
        Grid { h, num: 0, den: 1.0 }
    }

    /// `t_k = k·h`.
    #[inline]
    pub fn at(&self, k: u64) -> f64 {
        match k.checked_mul(self.num) {
            Some(n) if self.num > 0 && n <= EXACT_INT => n as f64 / self.den,
            _ => k as f64 * self.h,
        }
    }

    /// The tolerance within which two times of this grid near `t` are the
    /// same: `snap`, or a few ulps of `t` where those are larger (a
    /// breakpoint computed by a source, `td + n·per`, and the grid time
    /// `k·h` may differ by an ulp at a large `t`).
    #[inline]
    pub fn tol(snap: f64, t: f64) -> f64 {
        snap.max(8.0 * f64::EPSILON * t.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_steps_give_the_decimal_times() {
        let g = Grid::new(1e-4);
        assert_eq!(g.at(525), 0.0525);
        assert_ne!(525.0 * 1e-4, 0.0525, "the naive product is the noisy one");
        // Every row of a 6M-row run (600 s at 0.1 ms) is the decimal k·10⁻⁴
        // as the parser reads it back.
        for k in (0..=6_000_000u64).step_by(997).chain([5_120_000, 6_000_000]) {
            let want: f64 = format!("{k}e-4").parse().unwrap();
            assert_eq!(g.at(k), want, "k = {k}");
        }
        assert_eq!(Grid::new(0.1).at(3), 0.3);
    }

    #[test]
    fn steps_without_a_short_decimal_form_use_the_product() {
        let h = 1.0 / 3.0;
        let g = Grid::new(h);
        assert_eq!(g.at(7), 7.0 * h);
        let h = std::f64::consts::PI * 1e-3;
        assert_eq!(Grid::new(h).at(1000), 1000.0 * h);
    }

    #[test]
    fn the_tolerance_grows_with_the_time() {
        assert_eq!(Grid::tol(1e-13, 1.0), 1e-13);
        // At 512 s an ulp (1.1e-13) exceeds 1e-9 of a 0.1 ms step.
        assert!(Grid::tol(1e-13, 512.0) > 2.0 * 512.0 * f64::EPSILON);
    }
}

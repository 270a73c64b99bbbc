//! The tyre: Pacejka's magic formula (seed thesis eq. 4-15) with the road
//! presets of table 4-3, and the regularised slip it is evaluated at.

/// Pacejka's magic formula `μ(s) = D·sin(C·atan(B·s − E·(B·s − atan(B·s))))`
/// (seed thesis eq. 4-15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pacejka {
    /// Stiffness factor B.
    pub b: f64,
    /// Shape factor C.
    pub c: f64,
    /// Peak factor D.
    pub d: f64,
    /// Curvature factor E.
    pub e: f64,
}

impl Pacejka {
    /// The road presets of the seed thesis's table 4-3.
    pub const PRESETS: [(&'static str, Pacejka); 4] = [
        (
            "dry",
            Pacejka {
                b: 10.0,
                c: 1.9,
                d: 1.0,
                e: 0.97,
            },
        ),
        (
            "wet",
            Pacejka {
                b: 12.0,
                c: 2.3,
                d: 0.82,
                e: 1.0,
            },
        ),
        (
            "snow",
            Pacejka {
                b: 5.0,
                c: 2.0,
                d: 0.3,
                e: 1.0,
            },
        ),
        (
            "ice",
            Pacejka {
                b: 4.0,
                c: 2.0,
                d: 0.1,
                e: 1.0,
            },
        ),
    ];

    /// The preset named `road` (`dry`, `wet`, `snow`, `ice`; case-insensitive).
    pub fn road(road: &str) -> Option<Pacejka> {
        Self::PRESETS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(road))
            .map(|(_, p)| *p)
    }

    fn phi(&self, s: f64) -> (f64, f64) {
        let bs = self.b * s;
        let phi = bs - self.e * (bs - bs.atan());
        let dphi = self.b - self.e * (self.b - self.b / (1.0 + bs * bs));
        (phi, dphi)
    }

    /// `(μ(s), dμ/ds)`.
    pub fn mu(&self, s: f64) -> (f64, f64) {
        let (phi, dphi) = self.phi(s);
        let arg = self.c * phi.atan();
        (
            self.d * arg.sin(),
            self.d * arg.cos() * self.c / (1.0 + phi * phi) * dphi,
        )
    }

    /// The slip in [0, 1] where |μ| is largest, and that μ: where
    /// `C·atan(φ) = π/2` (then μ = D) if that happens below full slip, else 1.
    pub fn peak(&self) -> (f64, f64) {
        let target = if self.c > 1.0 {
            (std::f64::consts::FRAC_PI_2 / self.c).tan()
        } else {
            f64::INFINITY
        };
        if self.phi(1.0).0 <= target {
            return (1.0, self.mu(1.0).0);
        }
        // φ(s) increases for E ≤ 1: bisection.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.phi(mid).0 < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let s = 0.5 * (lo + hi);
        (s, self.mu(s).0)
    }
}

/// `(s, ∂s/∂ω, ∂s/∂v)` of the regularised slip
/// `s = (r·ω − v)/√(max(|r·ω|, |v|)² + v_min²)`.
pub(super) fn slip(r: f64, w: f64, v: f64, v_min: f64) -> (f64, f64, f64) {
    let a = r * w;
    let d = a - v;
    let (m, dm_da, dm_dv) = if a.abs() >= v.abs() {
        (a.abs(), a.signum(), 0.0)
    } else {
        (v.abs(), 0.0, v.signum())
    };
    let den = (m * m + v_min * v_min).sqrt();
    let dden = m / den;
    let s = d / den;
    let ds_da = 1.0 / den - d / (den * den) * dden * dm_da;
    let ds_dv = -1.0 / den - d / (den * den) * dden * dm_dv;
    (s, r * ds_da, ds_dv)
}

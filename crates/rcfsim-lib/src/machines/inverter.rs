//! The averaged losses of the PMSM's two-level three-phase IGBT inverter
//! (six IGBTs, six antiparallel diodes) under sine PWM, with their
//! partials: the formulas and their sources are in [`super::Pmsm`]'s
//! documentation and `docs/validation/inverter-losses.md`.

/// The averaged inverter's device and switching parameters (all 0: the
/// lossless inverter).
#[derive(Debug, Clone, Copy)]
pub(super) struct InverterLosses {
    pub(super) vce0: f64,
    pub(super) rce: f64,
    pub(super) vf0: f64,
    pub(super) rf: f64,
    pub(super) fsw: f64,
    pub(super) e_sw: f64,
    pub(super) e_rr: f64,
    pub(super) v_sw_ref: f64,
    pub(super) i_sw_ref: f64,
}

impl InverterLosses {
    pub(super) const LOSSLESS: Self = InverterLosses {
        vce0: 0.0,
        rce: 0.0,
        vf0: 0.0,
        rf: 0.0,
        fsw: 0.0,
        e_sw: 0.0,
        e_rr: 0.0,
        v_sw_ref: 600.0,
        i_sw_ref: 600.0,
    };
    /// Any loss at all (otherwise the inverter's path is today's lossless
    /// one, operation for operation).
    pub(super) fn any(&self) -> bool {
        self.vce0 != 0.0
            || self.rce != 0.0
            || self.vf0 != 0.0
            || self.rf != 0.0
            || self.fsw * (self.e_sw + self.e_rr) != 0.0
    }
    /// The smoothing of the peak current, `ε = 1e-3·i_sw_ref`.
    fn eps(&self) -> f64 {
        1e-3 * self.i_sw_ref
    }
    /// `(p_cond, p_sw)` and their partials over `(id, iq, vd, vq, vc)` at
    /// the applied voltages `(vd, vq)` on the (clamped) bus `vc`.
    pub(super) fn eval(&self, id: f64, iq: f64, vd: f64, vq: f64, vc: f64) -> InverterEval {
        use std::f64::consts::PI;
        let i2 = id * id + iq * iq;
        let eps = self.eps();
        let root = (i2 + eps * eps).sqrt();
        let is = root - eps;
        let dis = [id / root, iq / root];
        // k = m·cosφ·Î = 2·(v·i)/v_dc.
        let k = 2.0 * (vd * id + vq * iq) / vc;
        let dk = [2.0 * vd / vc, 2.0 * vq / vc, 2.0 * id / vc, 2.0 * iq / vc, -k / vc];
        let (v0s, v0d) = (self.vce0 + self.vf0, self.vce0 - self.vf0);
        let (rs, rd) = (self.rce + self.rf, self.rce - self.rf);
        let cond = 6.0 * (v0s * is / (2.0 * PI) + v0d * k / 8.0 + rs * i2 / 8.0 + rd * is * k / (3.0 * PI));
        let mut d_cond = [0.0; 5];
        for (c, d) in d_cond.iter_mut().enumerate() {
            let (dis_c, di2_c) = if c < 2 { (dis[c], 2.0 * [id, iq][c]) } else { (0.0, 0.0) };
            *d = 6.0
                * (v0s * dis_c / (2.0 * PI)
                    + v0d * dk[c] / 8.0
                    + rs * di2_c / 8.0
                    + rd * (dis_c * k + is * dk[c]) / (3.0 * PI));
        }
        let c_sw = 6.0 * self.fsw * (self.e_sw + self.e_rr) / (PI * self.i_sw_ref * self.v_sw_ref);
        let sw = c_sw * is * vc;
        let d_sw = [c_sw * dis[0] * vc, c_sw * dis[1] * vc, 0.0, 0.0, c_sw * is];
        InverterEval { cond, sw, d_cond, d_sw }
    }
}

/// The inverter's losses and their partials over `(id, iq, vd, vq, vc)`.
pub(super) struct InverterEval {
    pub(super) cond: f64,
    pub(super) sw: f64,
    pub(super) d_cond: [f64; 5],
    pub(super) d_sw: [f64; 5],
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inverter losses' analytic partials over (id, iq, vd, vq, vc)
    /// against central differences (1e-6 relative to the largest partial:
    /// the difference quotient's truncation at a 1e-4 relative step), at
    /// currents well above and down to a few ε, motoring and generating.
    #[test]
    fn inverter_loss_partials_match_central_differences() {
        let inv = InverterLosses {
            vce0: 0.9,
            rce: 2.5e-3,
            vf0: 0.7,
            rf: 1.2e-3,
            fsw: 10e3,
            e_sw: 20e-3,
            e_rr: 6e-3,
            v_sw_ref: 600.0,
            i_sw_ref: 100.0,
        };
        for x in [
            [-20.0, 50.0, -12.0, 60.0, 400.0],
            [-40.0, -80.0, -30.0, -20.0, 300.0],
            [0.3, -0.2, 5.0, 8.0, 250.0],
        ] {
            let e = inv.eval(x[0], x[1], x[2], x[3], x[4]);
            for k in 0..5 {
                let h = 1e-4 * x[k].abs().max(1.0);
                let (mut a, mut b) = (x, x);
                a[k] += h;
                b[k] -= h;
                let (ea, eb) = (
                    inv.eval(a[0], a[1], a[2], a[3], a[4]),
                    inv.eval(b[0], b[1], b[2], b[3], b[4]),
                );
                let fd_c = (ea.cond - eb.cond) / (2.0 * h);
                let fd_s = (ea.sw - eb.sw) / (2.0 * h);
                let sc = e.d_cond.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
                let ss = e.d_sw.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
                assert!(
                    (e.d_cond[k] - fd_c).abs() < 1e-6 * sc,
                    "{x:?} {k}: {} vs {fd_c}",
                    e.d_cond[k]
                );
                assert!(
                    (e.d_sw[k] - fd_s).abs() < 1e-6 * ss,
                    "{x:?} {k}: {} vs {fd_s}",
                    e.d_sw[k]
                );
            }
        }
    }
}

//! The exact Jacobian of the plant's right-hand side (docs/model.md, section 'Reduced dynamics'),
//! in forward mode: the directional derivative of the state derivative
//! `x' = f(x, torque)`, `x = (theta, thd, q, qd)`, `torque = u + tau_d (+ the built-in profile)`,
//! along a direction `(dx, dtorque)`, derived analytically from the expressions that
//! [`ArmModel::accelerations`] evaluates. No finite differences: the result is exact up to
//! rounding, and the tests compare it with central differences.
//!
//! With `A = Mee^-1 D` (dimensionless), `B = Mee^-1 K` (1/s^2), `g = Mee^-1 bv` (m/rad),
//! `beta = beta_s` (s):
//!
//! ```text
//! y      = thd^2 A q - B (q + beta qd)                    free modal accelerations (m/s^2)
//! m_eff  = I0 + q^T D q - bv^T g                          (kg m^2)
//! h      = 2 thd q^T D qd + bv^T y                        (N m)
//! thdd   = (torque - h) / m_eff                           (rad/s^2)
//! qdd    = y - g thdd                                     (m/s^2)
//!
//! dy     = 2 thd dthd A q + thd^2 A dq - B (dq + beta dqd)
//! dm_eff = 2 q^T D dq
//! dh     = 2 dthd q^T D qd + 2 thd (dq^T D qd + q^T D dqd) + bv^T dy
//! dthdd  = (dtorque - dh - thdd dm_eff) / m_eff
//! dqdd   = dy - g dthdd
//! ```
//!
//! and `d theta' = dthd`, `d q' = dqd`. `theta` enters nothing: the arm rotates in the horizontal
//! plane. Entries beyond `n_modes` are 0 in the result whatever the direction holds there.

use crate::{ArmModel, ArmState, Modal, MAX_MODES};

/// The state derivative `x' = (thd, thdd, qd, qdd)` as an [`ArmState`] whose fields hold the
/// rates of the corresponding state fields: `theta` holds `d theta/dt` (rad/s), `theta_dot`
/// holds `thdd` (rad/s^2), `q` holds `qd` (m/s) and `q_dot` holds `qdd` (m/s^2).
pub type StateRate = ArmState;

impl ArmModel {
    /// The right-hand side `x' = f(x, torque)` (docs/model.md, section 'Equations of
    /// motion') as a [`StateRate`]: `(thd, thdd, qd, qdd)` with `(thdd, qdd)` from
    /// [`ArmModel::accelerations`] (N m for `torque`).
    pub fn state_rate(&self, s: &ArmState, torque: f64) -> StateRate {
        let (theta_ddot, q_ddot) = self.accelerations(s, torque);
        let n = self.n_modes();
        let mut q_dot = [0.0; MAX_MODES];
        q_dot[..n].copy_from_slice(&s.q_dot[..n]);
        ArmState {
            theta: s.theta_dot,
            theta_dot: theta_ddot,
            q: q_dot,
            q_dot: q_ddot,
        }
    }

    /// The directional derivative `J (dx, dtorque)` of [`ArmModel::state_rate`] at
    /// `(s, torque)`, exact (the formulas of the module documentation): the rate of change of
    /// `x'` per unit step along the state direction `ds` (same units as the state) and the
    /// torque direction `dtorque` (N m).
    pub fn state_rate_derivative(
        &self,
        s: &ArmState,
        torque: f64,
        ds: &ArmState,
        dtorque: f64,
    ) -> StateRate {
        let n = self.n_modes();
        let beta = self.parameters().beta_s;
        let a = self.mee_inv_d();
        let b = self.mee_inv_k();
        let g = self.mee_inv_bv();
        let d = self.d();
        let bv = self.bv();
        let (thd, dthd) = (s.theta_dot, ds.theta_dot);
        let mat_vec = |m: &[[f64; MAX_MODES]; MAX_MODES], x: &Modal| -> Modal {
            let mut out = [0.0; MAX_MODES];
            for (out, row) in out.iter_mut().zip(m).take(n) {
                *out = row.iter().zip(x).take(n).map(|(m, x)| m * x).sum();
            }
            out
        };
        let dot =
            |x: &Modal, y: &Modal| -> f64 { x.iter().zip(y).take(n).map(|(x, y)| x * y).sum() };

        let (theta_ddot, _) = self.accelerations(s, torque);
        let m_eff = self.m_eff(&s.q);
        let a_q = mat_vec(a, &s.q);
        let a_dq = mat_vec(a, &ds.q);
        let mut elastic_direction = [0.0; MAX_MODES];
        for ((e, dq), dqd) in elastic_direction
            .iter_mut()
            .zip(&ds.q)
            .zip(&ds.q_dot)
            .take(n)
        {
            *e = dq + beta * dqd;
        }
        let b_dq = mat_vec(b, &elastic_direction);
        let mut dy = [0.0; MAX_MODES];
        for (((dy, a_q), a_dq), b_dq) in dy.iter_mut().zip(&a_q).zip(&a_dq).zip(&b_dq).take(n) {
            *dy = 2.0 * thd * dthd * a_q + thd * thd * a_dq - b_dq;
        }
        let d_q = mat_vec(d, &s.q);
        let d_qd = mat_vec(d, &s.q_dot);
        let dm_eff = 2.0 * dot(&d_q, &ds.q);
        let dh = 2.0 * dthd * dot(&d_q, &s.q_dot)
            + 2.0 * thd * (dot(&ds.q, &d_qd) + dot(&d_q, &ds.q_dot))
            + dot(bv, &dy);
        let dthdd = (dtorque - dh - theta_ddot * dm_eff) / m_eff;
        let mut dqdd = [0.0; MAX_MODES];
        let mut dqd = [0.0; MAX_MODES];
        for (((dqdd, dy), g), (dqd, rate)) in dqdd
            .iter_mut()
            .zip(&dy)
            .zip(g)
            .zip(dqd.iter_mut().zip(&ds.q_dot))
            .take(n)
        {
            *dqdd = dy - g * dthdd;
            *dqd = *rate;
        }
        ArmState {
            theta: dthd,
            theta_dot: dthdd,
            q: dqd,
            q_dot: dqdd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ArmParameters;

    #[test]
    fn the_rate_of_the_state_is_its_velocity_and_the_accelerations() {
        let model = ArmModel::new(&ArmParameters {
            n_modes: 2,
            ..ArmParameters::default()
        })
        .expect("valid");
        let s = ArmState {
            theta: 0.3,
            theta_dot: 0.1,
            q: [1e-4, -2e-5, 7.0, 7.0],
            q_dot: [3e-3, 1e-3, 7.0, 7.0],
        };
        let rate = model.state_rate(&s, 1e-3);
        let (thdd, qdd) = model.accelerations(&s, 1e-3);
        assert_eq!(rate.theta, 0.1);
        assert_eq!(rate.theta_dot, thdd);
        assert_eq!(rate.q, [3e-3, 1e-3, 0.0, 0.0]);
        assert_eq!(rate.q_dot, qdd);
        // The hub angle enters nothing; a torque step only changes the accelerations.
        let along_theta = ArmState {
            theta: 1.0,
            ..ArmState::default()
        };
        assert_eq!(
            model.state_rate_derivative(&s, 1e-3, &along_theta, 0.0),
            ArmState::default()
        );
        let torque_only = model.state_rate_derivative(&s, 1e-3, &ArmState::default(), 1.0);
        assert_eq!((torque_only.theta, torque_only.q), (0.0, [0.0; MAX_MODES]));
        assert!(
            (torque_only.theta_dot - 1.0 / model.m_eff(&s.q)).abs() < 1e-12 * torque_only.theta_dot
        );
    }
}

//! The plant's continuous-time interface: Model Exchange and the exact directional
//! derivatives (docs/fmi.md, "Model Exchange").
//!
//! The state vector is `x = (theta, theta_dot, q[1..4], q_dot[1..4])` (10 states whatever
//! `n_modes` is: FMI 2.0 fixes the number of states in the model description). The modes
//! beyond `n_modes` are inactive: they start at 0 and their derivatives are exactly 0, so a
//! solver keeps them at 0; a value an importer sets there (a finite-difference perturbation,
//! say) is kept as the state and influences no other variable. The derivatives are
//! `x' = (theta_dot, theta_ddot, q_dot, q_ddot)` of docs/model.md, section 'Reduced dynamics',
//! with the hub torque `u + tau_d + tau_profile(t)` at the time of the last `fmi2SetTime`.

use flexlink_model::{ArmModel, ArmState, StateRate, MAX_MODES};
use fmi2_export::{ContinuousModel, ValueReference};

use super::PlantFmu;
use crate::variables::vr;

/// Number of continuous states: `theta`, `theta_dot`, `q[1..4]`, `q_dot[1..4]`.
pub const STATES: usize = 2 + 2 * MAX_MODES;

/// `x` of an arm state (or `x'` of a [`StateRate`]), in state-vector order.
fn to_vector(s: &ArmState) -> [f64; STATES] {
    let mut x = [0.0; STATES];
    x[0] = s.theta;
    x[1] = s.theta_dot;
    x[2..2 + MAX_MODES].copy_from_slice(&s.q);
    x[2 + MAX_MODES..].copy_from_slice(&s.q_dot);
    x
}

/// The position of `vr` in the state vector, if it is a continuous state; derivatives of the
/// states map onto the same positions with [`derivative_position`].
fn state_position(vr: ValueReference) -> Option<usize> {
    match vr {
        vr::THETA => Some(0),
        vr::THETA_DOT => Some(1),
        v if (vr::Q_1..=vr::Q_4).contains(&v) => Some(2 + (v - vr::Q_1) as usize),
        v if (vr::Q_DOT_1..=vr::Q_DOT_4).contains(&v) => {
            Some(2 + MAX_MODES + (v - vr::Q_DOT_1) as usize)
        }
        _ => None,
    }
}

/// The position in the state vector of the state whose derivative `vr` is.
fn derivative_position(vr: ValueReference) -> Option<usize> {
    (vr::DER_THETA..vr::DER_THETA + STATES as ValueReference)
        .contains(&vr)
        .then(|| (vr - vr::DER_THETA) as usize)
}

/// `m x` over the leading `n` modes.
fn mat_vec(m: &[[f64; MAX_MODES]; MAX_MODES], x: &[f64; MAX_MODES], n: usize) -> [f64; MAX_MODES] {
    let mut out = [0.0; MAX_MODES];
    for (out, row) in out.iter_mut().zip(m).take(n) {
        *out = dot(row, x, n);
    }
    out
}

/// `x . y` over the leading `n` modes.
fn dot(x: &[f64; MAX_MODES], y: &[f64; MAX_MODES], n: usize) -> f64 {
    x.iter().zip(y).take(n).map(|(x, y)| x * y).sum()
}

impl PlantFmu {
    /// The hub torque `u + tau_d + tau_profile(t)` (N m) at the time of the last
    /// `fmi2SetTime`.
    fn torque_now(&self) -> f64 {
        self.u + self.tau_d + Self::built_in_disturbance(self.profile, self.time)
    }

    /// `x' = f(t, x, u)`, 0 before initialization.
    fn rate(&self) -> StateRate {
        self.arm.as_ref().map_or(ArmState::default(), |arm| {
            arm.state_rate(&self.observed.state, self.torque_now())
        })
    }

    /// Component `k` of `x' = f(t, x, u)` in state-vector order (the value of the table's
    /// `k`-th state derivative `der(...)`, in the units of the state per second); 0 before
    /// initialization.
    pub(crate) fn state_derivative(&self, k: usize) -> f64 {
        to_vector(&self.rate())[k]
    }

    /// The derivative of Real output `vr` along the state direction `ds` (the outputs of
    /// docs/model.md, section 'Outputs', are functions of the state alone; `tau_d_total` is
    /// the value at the last `fmi2SetTime` and the constants have derivative 0).
    fn output_derivative(&self, arm: &ArmModel, vr: ValueReference, ds: &ArmState) -> Option<f64> {
        let s = &self.observed.state;
        let n = arm.n_modes();
        let phi = arm.phi_tip();
        let d_q = mat_vec(arm.d(), &s.q, n);
        let (theta, thd) = (s.theta, s.theta_dot);
        let length = arm.parameters().length;
        let dw = dot(phi, &ds.q, n);
        let w = arm.tip_deflection(&s.q);
        let (sin, cos) = theta.sin_cos();
        Some(match vr {
            vr::W_TIP => dw,
            vr::W_TIP_DOT => dot(phi, &ds.q_dot, n),
            vr::X_TIP => (-length * sin - w * cos) * ds.theta - sin * dw,
            vr::Y_TIP => (length * cos - w * sin) * ds.theta + cos * dw,
            vr::ENERGY => {
                let k_q = mat_vec(arm.stiffness(), &s.q, n);
                let mee_qd = mat_vec(arm.mee(), &s.q_dot, n);
                let mut d_energy = arm.momentum(s) * ds.theta_dot;
                for i in 0..n {
                    d_energy += (thd * thd * d_q[i] + k_q[i]) * ds.q[i];
                    d_energy += (thd * arm.bv()[i] + mee_qd[i]) * ds.q_dot[i];
                }
                d_energy
            }
            vr::MOMENTUM => {
                arm.m_theta_theta(&s.q) * ds.theta_dot
                    + 2.0 * thd * dot(&d_q, &ds.q, n)
                    + dot(arm.bv(), &ds.q_dot, n)
            }
            vr::M_EFF | vr::M_THETA_THETA => 2.0 * dot(&d_q, &ds.q, n),
            vr::ELASTIC_ENERGY => {
                dot(&mat_vec(arm.stiffness(), &s.q, n), &ds.q, n)
                    + dot(&mat_vec(arm.mee(), &s.q_dot, n), &ds.q_dot, n)
            }
            vr::TAU_D_TOTAL | vr::M_THETA_Q1 | vr::M_Q1_Q1 | vr::OMEGA_1 | vr::TIP_COUPLING => 0.0,
            other => to_vector(ds)[state_position(other)?],
        })
    }
}

impl ContinuousModel for PlantFmu {
    fn set_time(&mut self, time: f64) {
        self.time = time;
        self.tau_d_total = self.tau_d_total_at(time);
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&to_vector(&self.observed.state));
    }

    /// Sets the state, and with it the outputs computed from it.
    fn set_continuous_states(&mut self, x: &[f64]) {
        let mut state = ArmState {
            theta: x[0],
            theta_dot: x[1],
            ..ArmState::default()
        };
        state.q.copy_from_slice(&x[2..2 + MAX_MODES]);
        state.q_dot.copy_from_slice(&x[2 + MAX_MODES..STATES]);
        self.set_state(state);
    }

    fn derivatives(&self, dx: &mut [f64]) {
        dx.copy_from_slice(&to_vector(&self.rate()));
    }

    /// The state derivatives through [`ArmModel::state_rate_derivative`] (exact, forward
    /// mode), the outputs through their gradients; the knowns `u` and `tau_d` both enter as
    /// the hub torque.
    fn directional_derivative(
        &self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), ValueReference> {
        let mut dx = [0.0; STATES];
        let mut dtorque = 0.0;
        for (&known, &dv) in knowns.iter().zip(dv_known) {
            match (known, state_position(known)) {
                (vr::U | vr::TAU_D, _) => dtorque += dv,
                (_, Some(k)) => dx[k] += dv,
                (other, None) => return Err(other),
            }
        }
        let ds = ArmState {
            theta: dx[0],
            theta_dot: dx[1],
            q: dx[2..2 + MAX_MODES].try_into().unwrap_or_default(),
            q_dot: dx[2 + MAX_MODES..].try_into().unwrap_or_default(),
        };
        let Some(arm) = self.arm.as_ref() else {
            dv_unknown.fill(0.0);
            return Ok(());
        };
        let d_rate = to_vector(&arm.state_rate_derivative(
            &self.observed.state,
            self.torque_now(),
            &ds,
            dtorque,
        ));
        for (slot, &unknown) in dv_unknown.iter_mut().zip(unknowns) {
            *slot = match derivative_position(unknown) {
                Some(k) => d_rate[k],
                None => self.output_derivative(arm, unknown, &ds).ok_or(unknown)?,
            };
        }
        Ok(())
    }
}

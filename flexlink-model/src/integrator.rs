//! Fixed-step explicit integration of the equations of motion of model.md section 1.

use crate::{ArmModel, ArmState};

/// Integration method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Classical 4th-order Runge–Kutta.
    Rk4,
}

/// Integrator settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    pub method: Method,
    /// Largest substep [s].
    pub max_substep: f64,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        IntegratorSettings {
            method: Method::Rk4,
            max_substep: 1e-5,
        }
    }
}

/// Advances `state` from `t0` to exactly `t0 + h` with `ceil(h / max_substep)` equal
/// substeps; `torque(t)` is the total hub torque (u held + tau_d(t)); returns the number
/// of right-hand-side evaluations.
pub fn advance<F: Fn(f64) -> f64 + ?Sized>(
    _model: &ArmModel,
    _state: &mut ArmState,
    _t0: f64,
    _h: f64,
    _torque: &F,
    _settings: &IntegratorSettings,
) -> u64 {
    todo!()
}

//! Fixed-step explicit Runge–Kutta integration of the equations of motion of model.md
//! section 1.

use crate::{ArmModel, ArmState, MAX_MODES};

/// Integration method (fixed step, explicit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Classical 4th-order Runge–Kutta, 4 right-hand-side evaluations per substep.
    Rk4,
    /// Butcher's 6th-order, 7-stage explicit Runge–Kutta method (Butcher, *Numerical
    /// Methods for Ordinary Differential Equations*), 7 evaluations per substep.
    Rk6,
}

impl Method {
    /// Right-hand-side evaluations per substep.
    pub fn stages(self) -> u64 {
        match self {
            Method::Rk4 => 4,
            Method::Rk6 => 7,
        }
    }
}

/// Integrator settings: the method and the largest substep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorSettings {
    pub method: Method,
    /// Largest substep [s]. A value that is not positive and finite makes
    /// [`advance`] take a single substep of the whole interval.
    pub max_substep: f64,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        IntegratorSettings {
            method: Method::Rk6,
            max_substep: 1e-4,
        }
    }
}

/// Number of equal substeps for an interval `h`: `ceil(|h| / max_substep)`, at least 1,
/// with a relative guard of 1e-9 so that ratios like `1.0000000000000002` from rounding
/// (e.g. `h = 3e-4`, `max_substep = 1e-4`) do not add a substep.
pub fn substep_count(h: f64, max_substep: f64) -> u64 {
    let ratio = (h / max_substep).abs();
    if !ratio.is_finite() {
        return 1;
    }
    let n = (ratio * (1.0 - 1e-9)).ceil();
    if n < 1.0 {
        1
    } else {
        n as u64
    }
}

/// Advances `state` from `t0` to exactly `t0 + h` with `ceil(h / max_substep)` equal
/// substeps ([`substep_count`]); `torque(t)` is the total hub torque (u held +
/// tau_d(t)); returns the number of right-hand-side evaluations.
///
/// Accepts closures directly (`&|t| u + tau_d(t)`) as well as `&dyn Fn(f64) -> f64`.
pub fn advance<F: Fn(f64) -> f64 + ?Sized>(
    model: &ArmModel,
    state: &mut ArmState,
    t0: f64,
    h: f64,
    torque: &F,
    settings: &IntegratorSettings,
) -> u64 {
    if h == 0.0 {
        return 0;
    }
    let substeps = substep_count(h, settings.max_substep);
    let dt = h / substeps as f64;
    for k in 0..substeps {
        let t = t0 + k as f64 * dt;
        match settings.method {
            Method::Rk4 => explicit_rk(model, state, t, dt, torque, &RK4),
            Method::Rk6 => explicit_rk(model, state, t, dt, torque, &RK6),
        }
    }
    substeps * settings.method.stages()
}

/// An explicit Butcher tableau with `S` stages (`a` strictly lower triangular).
struct Tableau<const S: usize> {
    a: [[f64; S]; S],
    b: [f64; S],
    c: [f64; S],
}

const RK4: Tableau<4> = Tableau {
    a: [
        [0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    b: [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    c: [0.0, 0.5, 0.5, 1.0],
};

const RK6: Tableau<7> = Tableau {
    a: [
        [0.0; 7],
        [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0, 0.0, 0.0],
        [
            -1.0 / 16.0,
            9.0 / 8.0,
            -3.0 / 16.0,
            -3.0 / 8.0,
            0.0,
            0.0,
            0.0,
        ],
        [0.0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 1.0 / 2.0, 0.0, 0.0],
        [
            9.0 / 44.0,
            -9.0 / 11.0,
            63.0 / 44.0,
            18.0 / 11.0,
            0.0,
            -16.0 / 11.0,
            0.0,
        ],
    ],
    b: [
        11.0 / 120.0,
        0.0,
        27.0 / 40.0,
        27.0 / 40.0,
        -4.0 / 15.0,
        -4.0 / 15.0,
        11.0 / 120.0,
    ],
    c: [
        0.0,
        1.0 / 3.0,
        2.0 / 3.0,
        1.0 / 3.0,
        1.0 / 2.0,
        1.0 / 2.0,
        1.0,
    ],
};

/// Time derivative of the state: `(thd, thdd, qd, qdd)`.
#[derive(Clone, Copy, Default)]
struct Rate {
    theta: f64,
    theta_dot: f64,
    q: [f64; MAX_MODES],
    q_dot: [f64; MAX_MODES],
}

#[inline(always)]
fn rate<F: Fn(f64) -> f64 + ?Sized>(model: &ArmModel, s: &ArmState, t: f64, torque: &F) -> Rate {
    let (theta_ddot, q_ddot) = model.accelerations(s, torque(t));
    Rate {
        theta: s.theta_dot,
        theta_dot: theta_ddot,
        q: s.q_dot,
        q_dot: q_ddot,
    }
}

/// `state + dt * sum_j weights[j] * rates[j]`, over the first `n` modes.
#[inline(always)]
fn combine<const S: usize>(
    state: &ArmState,
    dt: f64,
    weights: &[f64; S],
    rates: &[Rate; S],
    stages: usize,
    n: usize,
) -> ArmState {
    let mut out = *state;
    for j in 0..stages {
        let w = dt * weights[j];
        if w == 0.0 {
            continue;
        }
        let r = &rates[j];
        out.theta += w * r.theta;
        out.theta_dot += w * r.theta_dot;
        for i in 0..n {
            out.q[i] += w * r.q[i];
            out.q_dot[i] += w * r.q_dot[i];
        }
    }
    out
}

/// One explicit Runge–Kutta step of size `dt` from time `t`.
#[inline(always)]
fn explicit_rk<F: Fn(f64) -> f64 + ?Sized, const S: usize>(
    model: &ArmModel,
    state: &mut ArmState,
    t: f64,
    dt: f64,
    torque: &F,
    tableau: &Tableau<S>,
) {
    let n = model.n_modes();
    let mut rates = [Rate::default(); S];
    for stage in 0..S {
        let stage_state = combine(state, dt, &tableau.a[stage], &rates, stage, n);
        rates[stage] = rate(model, &stage_state, t + tableau.c[stage] * dt, torque);
    }
    *state = combine(state, dt, &tableau.b, &rates, S, n);
}

//! Fixed-step explicit Runge–Kutta integration of the equations of motion
//! (docs/model.md, section 'Equations of motion').

use crate::{ArmModel, ArmState, ModeCount, Modes, MAX_MODES};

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
    /// The Runge–Kutta method.
    pub method: Method,
    /// Largest substep (s). A value that is not positive and finite makes
    /// [`advance`] take a single substep of the whole interval.
    pub max_substep: f64,
}

impl Default for IntegratorSettings {
    /// Butcher's RK6 with a substep of `1e-4 / 3` s: 3 substeps (21 right-hand-side
    /// evaluations) per default communication step of `1e-4` s (docs/verification.md,
    /// section 'Sampling effects').
    ///
    /// Chosen as the least work that keeps the relative energy drift below `1e-9` over
    /// 10 s of free motion exercising the flexible modes (`theta_dot(0) = 0.1 rad/s`,
    /// `q_1(0) = 1e-4 m`, `u = tau_d = 0`, `beta_s = 0`, default parameters), measured
    /// with the example `work_precision` (maximum of `|E(t) - E(0)| / E(0)` sampled every
    /// `1e-4` s):
    ///
    /// | method, substep (s) | rhs evals per s simulated | N = 1   | N = 2   | N = 3   | N = 4   |
    /// |---------------------|---------------------------|---------|---------|---------|---------|
    /// | RK4, 1e-4           |  40 000                   | 1.2e-7  | 1.2e-6  | 7.1e-6  | 8.7e-6  |
    /// | RK4, 2.5e-5         | 160 000                   | 1.2e-10 | 1.2e-9  | 7.8e-9  | 3.2e-8  |
    /// | RK4, 1.25e-5        | 320 000                   | 3.7e-12 | 3.6e-11 | 2.4e-10 | 1.0e-9  |
    /// | RK4, 1e-5           | 400 000                   | 1.3e-12 | 1.2e-11 | 8.0e-11 | 3.3e-10 |
    /// | RK6, 1e-4           |  70 000                   | 8.9e-12 | 8.0e-10 | 3.7e-8  | 6.1e-7  |
    /// | RK6, 5e-5           | 140 000                   | 9.9e-14 | 6.3e-12 | 2.9e-10 | 4.3e-9  |
    /// | **RK6, 1e-4/3**     | 210 000                   | 1.6e-13 | 4.7e-13 | 1.7e-11 | 2.5e-10 |
    /// | RK6, 2.5e-5         | 280 000                   | 9.9e-14 | 1.8e-13 | 2.0e-12 | 3.4e-11 |
    ///
    /// The drift is set by the highest mode (`omega_4 = 4708 rad/s` for N = 4): RK4's
    /// per-step energy error scales as `(h omega)^6`, RK6's as `(h omega)^8`, so RK4 needs
    /// 10 substeps of `1e-5` s (400 000 evaluations per s, 1.9 times the work) for the same
    /// bound. One right-hand-side evaluation costs about 50-85 ns (N = 1..4) on the shared
    /// 2-core machine under load, i.e. about 11-18 µs of wall time per simulated ms
    /// (1.1-1.8 µs per `1e-4` s communication step) at these defaults. Where energy
    /// accuracy matters less, `Method::Rk4` with `max_substep = 1e-4` costs 4 evaluations
    /// per communication step.
    fn default() -> Self {
        IntegratorSettings {
            method: Method::Rk6,
            max_substep: 1e-4 / 3.0,
        }
    }
}

impl IntegratorSettings {
    /// The least work that keeps both the energy drift (table of [`Default`]) and the error of
    /// `theta` and `w_tip` at 10 s of the closed-loop bump (relative to each signal's range,
    /// against a 30-substep RK6 reference; `make bench`, `bench/work_precision.svg`) at most
    /// `1e-9`, for `n_modes` modes, with RK6:
    ///
    /// | N | max_substep (s) | substeps per 1e-4 s | energy drift | work-precision error |
    /// |---|-----------------|---------------------|--------------|----------------------|
    /// | 1 | 1e-4            | 1                   | 8.9e-12      | 1.5e-14              |
    /// | 2 | 5e-5            | 2                   | 6.3e-12      | 6.3e-12              |
    /// | 3 | 2e-5            | 5                   | < 2.0e-12    | not measured (as N = 4) |
    /// | 4 | 2e-5            | 5                   | < 3.4e-11    | 3.8e-10              |
    ///
    /// [`Default`] (RK6, `1e-4/3` s) meets the energy bound for every N but leaves `w_tip`
    /// at 8.3e-9 for N = 4, and is three times the work needed for N = 1.
    pub fn for_modes(n_modes: usize) -> Self {
        let max_substep = match n_modes {
            0 | 1 => 1e-4,
            2 => 5e-5,
            _ => 2e-5,
        };
        IntegratorSettings {
            method: Method::Rk6,
            max_substep,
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
/// tau_d(t)), a function of `t` alone, evaluated once per distinct stage time of each
/// substep; returns the number of right-hand-side evaluations. At the end, components below
/// 1e-150 are set to exactly 0 ([`ArmState::settle_at_rest`]).
///
/// Accepts closures directly (`&|t| u + tau_d(t)`) as well as `&dyn Fn(f64) -> f64`. The
/// substeps run with the model's mode count fixed at compile time ([`Modes`]), so only the
/// `2 + 2 N` active components are combined; the result is the same to the last bit as with
/// all `2 + 2 MAX_MODES`, whose inactive entries stay 0.
pub fn advance<F: Fn(f64) -> f64 + ?Sized>(
    model: &ArmModel,
    state: &mut ArmState,
    t0: f64,
    h: f64,
    torque: &F,
    settings: &IntegratorSettings,
) -> u64 {
    match model.n_modes() {
        1 => advance_with(model, state, t0, h, torque, settings, Modes::<1>),
        2 => advance_with(model, state, t0, h, torque, settings, Modes::<2>),
        3 => advance_with(model, state, t0, h, torque, settings, Modes::<3>),
        _ => advance_with(model, state, t0, h, torque, settings, Modes::<MAX_MODES>),
    }
}

/// [`advance`] with the mode count `n`, which must equal the model's.
fn advance_with<F: Fn(f64) -> f64 + ?Sized>(
    model: &ArmModel,
    state: &mut ArmState,
    t0: f64,
    h: f64,
    torque: &F,
    settings: &IntegratorSettings,
    n: impl ModeCount,
) -> u64 {
    if h == 0.0 {
        return 0;
    }
    let substeps = substep_count(h, settings.max_substep);
    let dt = h / substeps as f64;
    for k in 0..substeps {
        let t = t0 + k as f64 * dt;
        match settings.method {
            Method::Rk4 => explicit_rk(model, state, t, dt, torque, &RK4, n),
            Method::Rk6 => explicit_rk(model, state, t, dt, torque, &RK6, n),
        }
    }
    state.settle_at_rest();
    substeps * settings.method.stages()
}

/// An explicit Butcher tableau with `S` stages (`a` strictly lower triangular).
struct Tableau<const S: usize> {
    a: [[f64; S]; S],
    b: [f64; S],
    c: [f64; S],
    /// For each stage, the first stage at the same time `c` (itself if none is earlier): the
    /// stages that share one torque evaluation, found once at compile time.
    first_at_time: [usize; S],
}

impl<const S: usize> Tableau<S> {
    const fn new(a: [[f64; S]; S], b: [f64; S], c: [f64; S]) -> Self {
        let mut first_at_time = [0; S];
        let mut stage = 0;
        while stage < S {
            let mut earlier = 0;
            while c[earlier] != c[stage] {
                earlier += 1;
            }
            first_at_time[stage] = earlier;
            stage += 1;
        }
        Tableau {
            a,
            b,
            c,
            first_at_time,
        }
    }
}

const RK4: Tableau<4> = Tableau::new(
    [
        [0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ],
    [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    [0.0, 0.5, 0.5, 1.0],
);

const RK6: Tableau<7> = Tableau::new(
    [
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
    [
        11.0 / 120.0,
        0.0,
        27.0 / 40.0,
        27.0 / 40.0,
        -4.0 / 15.0,
        -4.0 / 15.0,
        11.0 / 120.0,
    ],
    [
        0.0,
        1.0 / 3.0,
        2.0 / 3.0,
        1.0 / 3.0,
        1.0 / 2.0,
        1.0 / 2.0,
        1.0,
    ],
);

/// The state `(theta, theta_dot, q, q_dot)` as one flat array.
type Flat = [f64; 2 + 2 * MAX_MODES];

const Q: usize = 2;
const Q_DOT: usize = 2 + MAX_MODES;

#[inline(always)]
fn flatten(s: &ArmState) -> Flat {
    let mut x = [0.0; 2 + 2 * MAX_MODES];
    x[0] = s.theta;
    x[1] = s.theta_dot;
    x[Q..Q_DOT].copy_from_slice(&s.q);
    x[Q_DOT..].copy_from_slice(&s.q_dot);
    x
}

#[inline(always)]
fn unflatten(x: &Flat) -> ArmState {
    let mut s = ArmState {
        theta: x[0],
        theta_dot: x[1],
        ..ArmState::default()
    };
    s.q.copy_from_slice(&x[Q..Q_DOT]);
    s.q_dot.copy_from_slice(&x[Q_DOT..]);
    s
}

/// `x += w r` on the active components of `n` modes: `theta`, `theta_dot`, `q[..n]`,
/// `q_dot[..n]`.
#[inline(always)]
fn add_scaled(x: &mut Flat, w: f64, r: &Flat, n: impl ModeCount) {
    x[0] += w * r[0];
    x[1] += w * r[1];
    for i in 0..n.get() {
        x[Q + i] += w * r[Q + i];
        x[Q_DOT + i] += w * r[Q_DOT + i];
    }
}

/// Time derivative `(thd, thdd, qd, qdd)` of the flat state under the hub torque `torque`
/// (docs/model.md, section 'Equations of motion').
#[inline(always)]
fn rate(model: &ArmModel, x: &Flat, torque: f64, n: impl ModeCount) -> Flat {
    let s = unflatten(x);
    let (theta_ddot, q_ddot) = model.accelerations_with(&s, torque, n);
    let mut r = [0.0; 2 + 2 * MAX_MODES];
    r[0] = s.theta_dot;
    r[1] = theta_ddot;
    r[Q..Q_DOT].copy_from_slice(&s.q_dot);
    r[Q_DOT..].copy_from_slice(&q_ddot);
    r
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
    n: impl ModeCount,
) {
    let x0 = flatten(state);
    let mut rates = [[0.0; 2 + 2 * MAX_MODES]; S];
    let mut torques = [0.0; S];
    for stage in 0..S {
        let mut x = x0;
        for (a, r) in tableau.a[stage].iter().zip(&rates).take(stage) {
            add_scaled(&mut x, dt * a, r, n);
        }
        // Stages at the same time share one torque evaluation (RK6 has 7 stages at 5 times).
        let first = tableau.first_at_time[stage];
        torques[stage] = if first < stage {
            torques[first]
        } else {
            torque(t + tableau.c[stage] * dt)
        };
        rates[stage] = rate(model, &x, torques[stage], n);
    }
    let mut x = x0;
    for (b, r) in tableau.b.iter().zip(&rates) {
        add_scaled(&mut x, dt * b, r, n);
    }
    *state = unflatten(&x);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ArmParameters;
    use std::cell::RefCell;

    #[test]
    fn substep_count_guards_rounding() {
        assert_eq!(substep_count(1e-4, 1e-4), 1);
        assert_eq!(substep_count(3e-4, 1e-4), 3);
        assert_eq!(substep_count(0.3, 0.1), 3);
        assert_eq!(substep_count(1e-4, 1e-4 / 3.0), 3);
        assert_eq!(substep_count(1e-3, 1e-4 / 3.0), 30);
        assert_eq!(substep_count(2.5e-4, 1e-4), 3);
        assert_eq!(substep_count(1.0001e-4, 1e-4), 2);
        assert_eq!(substep_count(1e-6, 1e-4), 1);
        assert_eq!(substep_count(0.0, 1e-4), 1);
        assert_eq!(substep_count(-2e-4, 1e-4), 2);
        assert_eq!(substep_count(1e-4, 0.0), 1);
        assert_eq!(substep_count(1e-4, f64::NAN), 1);
    }

    #[test]
    fn torque_is_sampled_on_the_stage_times_up_to_t0_plus_h() {
        let model = ArmModel::new(&ArmParameters::default()).expect("valid");
        // RK4 has its 4 stages at 3 distinct times, RK6 its 7 at 5: one torque per time.
        for (method, stages, times_per_substep) in [(Method::Rk4, 4, 3), (Method::Rk6, 7, 5)] {
            let times = RefCell::new(Vec::new());
            let torque = |t: f64| {
                times.borrow_mut().push(t);
                0.0
            };
            let settings = IntegratorSettings {
                method,
                max_substep: 0.4,
            };
            let mut state = ArmState::default();
            let evaluations = advance(&model, &mut state, 2.0, 1.0, &torque, &settings);
            assert_eq!(evaluations, 3 * stages);
            let times = times.into_inner();
            assert_eq!(times.len(), 3 * times_per_substep);
            for substep in times.chunks(times_per_substep) {
                let mut distinct = substep.to_vec();
                distinct.dedup();
                assert_eq!(
                    distinct, substep,
                    "a time asked twice in one substep: {times:?}"
                );
            }
            assert_eq!(times[0], 2.0);
            assert!((times[times.len() - 1] - 3.0).abs() < 1e-15);
            assert!(times.iter().all(|&t| (2.0..=3.0 + 1e-15).contains(&t)));
        }
        let mut state = ArmState::default();
        let evaluations = advance(
            &model,
            &mut state,
            0.0,
            0.0,
            &|_| 1.0,
            &IntegratorSettings::default(),
        );
        assert_eq!((evaluations, state), (0, ArmState::default()));
    }

    #[test]
    fn the_compile_time_mode_count_changes_no_bit() {
        for n_modes in 1..=MAX_MODES {
            let model = ArmModel::new(&ArmParameters {
                n_modes,
                ..ArmParameters::default()
            })
            .expect("valid");
            let mut q = [0.0; MAX_MODES];
            let mut q_dot = [0.0; MAX_MODES];
            for i in 0..n_modes {
                q[i] = 1e-3 / (i + 1) as f64;
                q_dot[i] = -0.2 * (i as f64 - 1.5);
            }
            let start = ArmState {
                theta: 0.3,
                theta_dot: 4.0,
                q,
                q_dot,
            };
            let torque = |t: f64| 0.5 + (30.0 * t).sin();
            for method in [Method::Rk4, Method::Rk6] {
                let settings = IntegratorSettings {
                    method,
                    max_substep: 2e-5,
                };
                let (mut fixed, mut counted) = (start, start);
                advance(&model, &mut fixed, 0.0, 1e-2, &torque, &settings);
                advance_with(&model, &mut counted, 0.0, 1e-2, &torque, &settings, n_modes);
                assert_ne!(fixed, start);
                assert_eq!(fixed, counted, "N = {n_modes}, {method:?}");
            }
        }
    }

    /// Global error of one 2-ms run against a fine reference, for a nonlinear motion
    /// (fast rotation, large deflection, torque varying in time, N = 2).
    fn global_error(method: Method, max_substep: f64) -> f64 {
        let model = ArmModel::new(&ArmParameters {
            n_modes: 2,
            ..ArmParameters::default()
        })
        .expect("valid");
        let run = |method, max_substep| {
            let mut state = ArmState {
                theta: 0.1,
                theta_dot: 20.0,
                q: [1e-2, -2e-3, 0.0, 0.0],
                q_dot: [0.5, 1.0, 0.0, 0.0],
            };
            let settings = IntegratorSettings {
                method,
                max_substep,
            };
            advance(
                &model,
                &mut state,
                0.0,
                2e-3,
                &|t| 0.01 * (3000.0 * t).sin(),
                &settings,
            );
            state
        };
        let reference = run(Method::Rk6, 2e-6);
        let state = run(method, max_substep);
        (state.q[0] - reference.q[0]).abs() + (state.theta_dot - reference.theta_dot).abs() * 1e-3
    }

    #[test]
    fn observed_orders_of_accuracy_are_4_and_6() {
        for (method, order) in [(Method::Rk4, 4.0), (Method::Rk6, 6.0)] {
            let coarse = global_error(method, 1e-4);
            let fine = global_error(method, 5e-5);
            let observed = (coarse / fine).log2();
            assert!(
                (observed - order).abs() < 0.3,
                "{method:?}: observed order {observed} ({coarse:e} -> {fine:e})"
            );
        }
    }
}

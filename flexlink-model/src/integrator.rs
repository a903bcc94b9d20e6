//! Fixed-step explicit Runge–Kutta integration of the equations of motion
//! (docs/model.md, section 'Equations of motion').

use crate::model::settle_at_rest;
use crate::{ArmModel, ArmState, Modes, MAX_MODES};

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
    /// | 1 | 1e-4            | 1                   | 8.9e-12      | 2.1e-13 (rounding)   |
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
    let guarded = ratio * (1.0 - 1e-9);
    if guarded <= 1.0 {
        // One substep (the communication step at most the largest substep), without the
        // library call of `ceil`: `ceil(guarded) <= 1` here.
        return 1;
    }
    guarded.ceil() as u64
}

/// Advances `state` from `t0` to exactly `t0 + h` with `ceil(h / max_substep)` equal
/// substeps ([`substep_count`]); `torque(t)` is the total hub torque (u held +
/// tau_d(t)), a function of `t` alone, evaluated once per distinct stage time of each
/// substep; returns the number of right-hand-side evaluations. At the end, components below
/// 1e-150 are set to exactly 0 ([`ArmState::settle_at_rest`]).
///
/// Accepts closures directly (`&|t| u + tau_d(t)`) as well as `&dyn Fn(f64) -> f64`. The
/// substeps run on the `2 + 2 N` active components only, in fixed-size arrays of the model's
/// mode count `N` ([`Modes`]), with every stage of the tableau written out; each component is
/// combined with the same operations in the same order as a loop over the whole tableau (every
/// coefficient, zeros included), so the result is the same to the last bit (a test compares
/// it with that loop over all `2 + 2 MAX_MODES` components).
pub fn advance<F: Fn(f64) -> f64 + ?Sized>(
    model: &ArmModel,
    state: &mut ArmState,
    t0: f64,
    h: f64,
    torque: &F,
    settings: &IntegratorSettings,
) -> u64 {
    let substeps = substep_count(h, settings.max_substep);
    advance_in_substeps(model, state, t0, h, substeps, torque, settings.method)
}

/// [`advance`] with `method` and the number of substeps given: `substeps` equal substeps of
/// `dt = h / substeps` (s) from `t0` to `t0 + h`, for a caller that has the
/// [`substep_count`] of `h` already (the plant FMU, which refuses a step that needs too many,
/// so that the count is not computed twice). `substeps` must be at least 1 unless `h = 0`,
/// which takes no substep; returns the number of right-hand-side evaluations.
pub fn advance_in_substeps<F: Fn(f64) -> f64 + ?Sized>(
    model: &ArmModel,
    state: &mut ArmState,
    t0: f64,
    h: f64,
    substeps: u64,
    torque: &F,
    method: Method,
) -> u64 {
    match model.n_modes() {
        1 => advance_fixed::<F, 1>(model, state, t0, h, substeps, torque, method),
        2 => advance_fixed::<F, 2>(model, state, t0, h, substeps, torque, method),
        3 => advance_fixed::<F, 3>(model, state, t0, h, substeps, torque, method),
        _ => advance_fixed::<F, MAX_MODES>(model, state, t0, h, substeps, torque, method),
    }
}

/// [`advance_in_substeps`] with the mode count `N`, which must equal the model's.
fn advance_fixed<F: Fn(f64) -> f64 + ?Sized, const N: usize>(
    model: &ArmModel,
    state: &mut ArmState,
    t0: f64,
    h: f64,
    substeps: u64,
    torque: &F,
    method: Method,
) -> u64 {
    if h == 0.0 {
        return 0;
    }
    let dt = h / substeps as f64;
    let mut x = Phase::<N>::of(state);
    // `k as f64` for the substep k, counted in floating point (exact below 2^53).
    let mut k = 0.0;
    for _ in 0..substeps {
        let t = t0 + k * dt;
        x = match method {
            Method::Rk4 => rk4_step(model, &x, t, dt, torque),
            Method::Rk6 => rk6_step(model, &x, t, dt, torque),
        };
        k += 1.0;
    }
    // `ArmState::settle_at_rest` on the active components (the others are 0).
    x.settle_at_rest();
    x.store(state);
    substeps * method.stages()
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

/// The active components `(theta, theta_dot, q[..N], q_dot[..N])` of a state, or of its time
/// derivative `(thd, thdd, qd, qdd)`.
#[derive(Clone, Copy)]
struct Phase<const N: usize> {
    theta: f64,
    theta_dot: f64,
    q: [f64; N],
    q_dot: [f64; N],
}

impl<const N: usize> Phase<N> {
    #[inline(always)]
    fn of(s: &ArmState) -> Self {
        let mut x = Phase {
            theta: s.theta,
            theta_dot: s.theta_dot,
            q: [0.0; N],
            q_dot: [0.0; N],
        };
        x.q.copy_from_slice(&s.q[..N]);
        x.q_dot.copy_from_slice(&s.q_dot[..N]);
        x
    }

    /// [`ArmState::settle_at_rest`] on these components.
    #[inline(always)]
    fn settle_at_rest(&mut self) {
        settle_at_rest(&mut self.theta);
        settle_at_rest(&mut self.theta_dot);
        self.q
            .iter_mut()
            .chain(self.q_dot.iter_mut())
            .for_each(settle_at_rest);
    }

    /// Writes the active components into `s`; the others are left as they are (0).
    #[inline(always)]
    fn store(&self, s: &mut ArmState) {
        s.theta = self.theta;
        s.theta_dot = self.theta_dot;
        s.q[..N].copy_from_slice(&self.q);
        s.q_dot[..N].copy_from_slice(&self.q_dot);
    }

    /// `x + sum_j (dt a_j) r_j` for the stage terms `(a_j, r_j)` in their order: each component
    /// as `x += (dt a_j) r_j`, one term after the other.
    #[inline(always)]
    fn plus<const K: usize>(&self, dt: f64, terms: [(f64, &Phase<N>); K]) -> Self {
        let mut x = *self;
        for (a, r) in terms {
            let w = dt * a;
            x.theta += w * r.theta;
            x.theta_dot += w * r.theta_dot;
            for i in 0..N {
                x.q[i] += w * r.q[i];
                x.q_dot[i] += w * r.q_dot[i];
            }
        }
        x
    }
}

/// Time derivative `(thd, thdd, qd, qdd)` of `x` under the hub torque `torque`
/// (docs/model.md, section 'Equations of motion').
#[inline(always)]
fn rate<const N: usize>(model: &ArmModel, x: &Phase<N>, torque: f64) -> Phase<N> {
    let mut s = ArmState {
        theta: x.theta,
        theta_dot: x.theta_dot,
        ..ArmState::default()
    };
    x.store(&mut s);
    let (theta_ddot, q_ddot) = model.accelerations_with(&s, torque, Modes::<N>);
    let mut r = Phase {
        theta: x.theta_dot,
        theta_dot: theta_ddot,
        q: x.q_dot,
        q_dot: [0.0; N],
    };
    r.q_dot.copy_from_slice(&q_ddot[..N]);
    r
}

/// One classical RK4 step of size `dt` from time `t`; stages 1 and 2 share the time
/// `t + dt/2` and so one torque evaluation.
#[inline(always)]
fn rk4_step<F: Fn(f64) -> f64 + ?Sized, const N: usize>(
    model: &ArmModel,
    x0: &Phase<N>,
    t: f64,
    dt: f64,
    torque: &F,
) -> Phase<N> {
    let (a, b, c) = (&RK4.a, &RK4.b, &RK4.c);
    let r0 = rate(model, x0, torque(t + c[0] * dt));
    let tau1 = torque(t + c[1] * dt);
    let r1 = rate(model, &x0.plus(dt, [(a[1][0], &r0)]), tau1);
    let r2 = rate(model, &x0.plus(dt, [(a[2][0], &r0), (a[2][1], &r1)]), tau1);
    let tau3 = torque(t + c[3] * dt);
    let x3 = x0.plus(dt, [(a[3][0], &r0), (a[3][1], &r1), (a[3][2], &r2)]);
    let r3 = rate(model, &x3, tau3);
    x0.plus(dt, [(b[0], &r0), (b[1], &r1), (b[2], &r2), (b[3], &r3)])
}

/// One step of Butcher's RK6 of size `dt` from time `t`; its 7 stages lie at 5 times (stage
/// 3 at the time of stage 1, stage 5 at that of stage 4), one torque evaluation each.
#[inline(always)]
fn rk6_step<F: Fn(f64) -> f64 + ?Sized, const N: usize>(
    model: &ArmModel,
    x0: &Phase<N>,
    t: f64,
    dt: f64,
    torque: &F,
) -> Phase<N> {
    let (a, b, c) = (&RK6.a, &RK6.b, &RK6.c);
    let r0 = rate(model, x0, torque(t + c[0] * dt));
    let tau1 = torque(t + c[1] * dt);
    let r1 = rate(model, &x0.plus(dt, [(a[1][0], &r0)]), tau1);
    let tau2 = torque(t + c[2] * dt);
    let r2 = rate(model, &x0.plus(dt, [(a[2][0], &r0), (a[2][1], &r1)]), tau2);
    let x3 = x0.plus(dt, [(a[3][0], &r0), (a[3][1], &r1), (a[3][2], &r2)]);
    let r3 = rate(model, &x3, tau1);
    let tau4 = torque(t + c[4] * dt);
    let x4 = x0.plus(
        dt,
        [
            (a[4][0], &r0),
            (a[4][1], &r1),
            (a[4][2], &r2),
            (a[4][3], &r3),
        ],
    );
    let r4 = rate(model, &x4, tau4);
    let x5 = x0.plus(
        dt,
        [
            (a[5][0], &r0),
            (a[5][1], &r1),
            (a[5][2], &r2),
            (a[5][3], &r3),
            (a[5][4], &r4),
        ],
    );
    let r5 = rate(model, &x5, tau4);
    let tau6 = torque(t + c[6] * dt);
    let x6 = x0.plus(
        dt,
        [
            (a[6][0], &r0),
            (a[6][1], &r1),
            (a[6][2], &r2),
            (a[6][3], &r3),
            (a[6][4], &r4),
            (a[6][5], &r5),
        ],
    );
    let r6 = rate(model, &x6, tau6);
    x0.plus(
        dt,
        [
            (b[0], &r0),
            (b[1], &r1),
            (b[2], &r2),
            (b[3], &r3),
            (b[4], &r4),
            (b[5], &r5),
            (b[6], &r6),
        ],
    )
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
        // Either side of the guard, next to one substep.
        assert_eq!(substep_count(1e-4 * (1.0 + 2e-9), 1e-4), 2);
        assert_eq!(substep_count(1e-4 * (1.0 + 5e-10), 1e-4), 1);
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

    /// The straightforward form the written-out stages must equal to the bit: every component
    /// of all `2 + 2 MAX_MODES`, every tableau entry (zeros included), in loops over the stages.
    fn tableau_loop<const S: usize>(
        model: &ArmModel,
        state: &mut ArmState,
        t0: f64,
        h: f64,
        torque: &dyn Fn(f64) -> f64,
        settings: &IntegratorSettings,
        tableau: &Tableau<S>,
    ) {
        const L: usize = 2 + 2 * MAX_MODES;
        let flat = |s: &ArmState| {
            let mut x = [0.0; L];
            x[0] = s.theta;
            x[1] = s.theta_dot;
            x[2..2 + MAX_MODES].copy_from_slice(&s.q);
            x[2 + MAX_MODES..].copy_from_slice(&s.q_dot);
            x
        };
        let unflat = |x: &[f64; L]| {
            let mut s = ArmState {
                theta: x[0],
                theta_dot: x[1],
                ..ArmState::default()
            };
            s.q.copy_from_slice(&x[2..2 + MAX_MODES]);
            s.q_dot.copy_from_slice(&x[2 + MAX_MODES..]);
            s
        };
        let substeps = substep_count(h, settings.max_substep);
        let dt = h / substeps as f64;
        for k in 0..substeps {
            let t = t0 + k as f64 * dt;
            let x0 = flat(state);
            let mut rates = [[0.0; L]; S];
            for stage in 0..S {
                let mut x = x0;
                for (a, r) in tableau.a[stage].iter().zip(&rates).take(stage) {
                    for (xi, ri) in x.iter_mut().zip(r) {
                        *xi += dt * a * ri;
                    }
                }
                let s = unflat(&x);
                let (theta_ddot, q_ddot) =
                    model.accelerations(&s, torque(t + tableau.c[stage] * dt));
                let mut r = [0.0; L];
                r[0] = s.theta_dot;
                r[1] = theta_ddot;
                r[2..2 + MAX_MODES].copy_from_slice(&s.q_dot);
                r[2 + MAX_MODES..].copy_from_slice(&q_ddot);
                rates[stage] = r;
            }
            let mut x = x0;
            for (b, r) in tableau.b.iter().zip(&rates) {
                for (xi, ri) in x.iter_mut().zip(r) {
                    *xi += dt * b * ri;
                }
            }
            *state = unflat(&x);
        }
        state.settle_at_rest();
    }

    #[test]
    fn the_written_out_stages_give_the_bits_of_the_tableau_loop() {
        let bits = |s: &ArmState| {
            let mut v = vec![s.theta.to_bits(), s.theta_dot.to_bits()];
            v.extend(s.q.iter().chain(&s.q_dot).map(|x| x.to_bits()));
            v
        };
        for n_modes in 1..=MAX_MODES {
            let model = ArmModel::new(&ArmParameters {
                n_modes,
                beta_s: 1e-4,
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
                let (mut written_out, mut looped) = (start, start);
                for k in 0..20 {
                    let t = k as f64 * 1e-3;
                    advance(&model, &mut written_out, t, 1e-3, &torque, &settings);
                    match method {
                        Method::Rk4 => {
                            tableau_loop(&model, &mut looped, t, 1e-3, &torque, &settings, &RK4)
                        }
                        Method::Rk6 => {
                            tableau_loop(&model, &mut looped, t, 1e-3, &torque, &settings, &RK6)
                        }
                    }
                }
                assert_ne!(written_out, start);
                assert_eq!(
                    bits(&written_out),
                    bits(&looped),
                    "N = {n_modes}, {method:?}"
                );
            }
        }
    }

    #[test]
    fn the_shared_stage_times_are_those_of_the_tableaus() {
        // rk4_step and rk6_step evaluate the torque once per distinct time and reuse it for
        // the stages at the same time: stage 2 of RK4 at stage 1's, stages 3 and 5 of RK6 at
        // stages 1 and 4.
        let distinct = |c: &[f64]| {
            let mut v = c.to_vec();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v.len()
        };
        assert_eq!((RK4.c[2], distinct(&RK4.c)), (RK4.c[1], 3));
        assert_eq!(
            (RK6.c[3], RK6.c[5], distinct(&RK6.c)),
            (RK6.c[1], RK6.c[4], 5)
        );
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

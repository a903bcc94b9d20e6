//! The arm model of docs/model.md, section 'Plant': constant Ritz integrals and the equations
//! of motion.

use nalgebra::{DMatrix, SymmetricEigen};

use crate::basis::CantileverMode;
use crate::quadrature::{gauss_legendre, integrate, POINTS};
use crate::{ArmParameters, Modal, ParameterError, MAX_MODES};

/// An `N x N` matrix over the modes, zero-padded to `MAX_MODES`.
type ModalMatrix = [[f64; MAX_MODES]; MAX_MODES];

/// State of the arm (docs/model.md, section 'Plant'): hub angle `theta` (rad), its rate, modal
/// coordinates `q` (m) (tip-normalised, so `q_1` is the tip deflection for `N = 1`) and
/// their rates. Entries beyond `n_modes` must be 0 (the model ignores them and the
/// integrator leaves them at 0). `repr(C)`: the fields lie in declaration order, the order of
/// the plant FMU's state outputs, so that a Get of all of them reads one block.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C)]
pub struct ArmState {
    /// Hub angle `theta` (rad).
    pub theta: f64,
    /// Hub rate `thd` (rad/s).
    pub theta_dot: f64,
    /// Modal coordinates `q` (m).
    pub q: Modal,
    /// Modal rates `qd` (m/s).
    pub q_dot: Modal,
}

/// Below this magnitude (in SI units) a state component counts as exactly at rest
/// ([`ArmState::settle_at_rest`]).
pub const AT_REST: f64 = 1e-150;

impl ArmState {
    /// Sets every component whose magnitude is below [`AT_REST`] (1e-150, far beyond any
    /// physical meaning) to exactly 0. An arm the controller brings to rest then reaches rest
    /// instead of decaying on into subnormal floating-point numbers (below 2.2e-308), whose
    /// arithmetic is one to two orders of magnitude slower on common processors; squares and
    /// products of two components stay in the normal range. Components beyond the model's
    /// modes are 0 already.
    #[inline]
    pub fn settle_at_rest(&mut self) {
        settle_at_rest(&mut self.theta);
        settle_at_rest(&mut self.theta_dot);
        self.q
            .iter_mut()
            .chain(self.q_dot.iter_mut())
            .for_each(settle_at_rest);
    }
}

/// Sets `x` to exactly 0 if its magnitude is below [`AT_REST`] ([`ArmState::settle_at_rest`]).
#[inline(always)]
pub(crate) fn settle_at_rest(x: &mut f64) {
    if x.abs() < AT_REST {
        *x = 0.0;
    }
}

/// Reduced (collocated) dynamics `m_eff thdd + h = u + tau_d` (docs/model.md,
/// section 'Reduced dynamics').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reduced {
    /// `m_eff = I0 + q^T D q - bv^T Mee^-1 bv` (kg m^2).
    pub m_eff: f64,
    /// `h = 2 thd q^T D qd + bv^T Mee^-1 (thd^2 D q - K q - Cs qd)` (N m).
    pub h: f64,
}

/// The state-dependent outputs a verifier reads at every communication point
/// ([`ArmModel::observed_outputs`], docs/model.md, section 'Outputs').
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ObservedOutputs {
    /// Tip deflection `w_tip = phi(L)^T q` (m).
    pub w_tip: f64,
    /// Mass-matrix entry `M_thth = I0 + q^T D q` (kg m^2).
    pub m_theta_theta: f64,
    /// Effective inertia `m_eff = M_thth - bv^T Mee^-1 bv` (kg m^2).
    pub m_eff: f64,
    /// Elastic energy `E_el = 1/2 q^T K q + 1/2 qd^T Mee qd` (J).
    pub elastic_energy: f64,
}

/// The arm of docs/model.md, section 'Plant', with its constant integrals precomputed.
///
/// `D`, `Mee`, `bv`, `K` do not depend on the state, so the hot path
/// ([`ArmModel::accelerations`], [`ArmModel::reduced`]) solves `M(q) a = f` by a Schur
/// complement with the precomputed `Mee^-1` (docs/model.md, section 'Reduced dynamics': only
/// the scalar `I0 + q^T D q` changes per evaluation), on fixed arrays, without allocation.
#[derive(Clone, Debug)]
pub struct ArmModel {
    params: ArmParameters,
    i0: f64,
    d: ModalMatrix,
    mee: ModalMatrix,
    bv: Modal,
    stiffness: ModalMatrix,
    phi_tip: Modal,
    /// `Mee^-1 D`.
    mee_inv_d: ModalMatrix,
    /// `Mee^-1 K`.
    mee_inv_k: ModalMatrix,
    /// `g = Mee^-1 bv`.
    mee_inv_bv: Modal,
    /// `bv^T Mee^-1 bv`.
    bv_mee_inv_bv: f64,
}

/// The modal integrals of docs/model.md, section 'Energy integrals', for the beam alone (no
/// payload), per unit `rho` resp. `EI`: `int phi phi^T`, `int x phi`, `int phi'' phi''^T`.
struct BeamIntegrals {
    mass: ModalMatrix,
    first_moment: Modal,
    bending: ModalMatrix,
}

fn beam_integrals(modes: &[CantileverMode], length: f64) -> BeamIntegrals {
    let (nodes, weights) = gauss_legendre(POINTS);
    let quad = |f: &dyn Fn(f64) -> f64| integrate(&nodes, &weights, 0.0, length, f);
    let mut out = BeamIntegrals {
        mass: [[0.0; MAX_MODES]; MAX_MODES],
        first_moment: [0.0; MAX_MODES],
        bending: [[0.0; MAX_MODES]; MAX_MODES],
    };
    for (i, mi) in modes.iter().enumerate() {
        out.first_moment[i] = quad(&|x| x * mi.value(x));
        for (j, mj) in modes.iter().enumerate().skip(i) {
            let mass = quad(&|x| mi.value(x) * mj.value(x));
            let bending = quad(&|x| mi.curvature(x) * mj.curvature(x));
            out.mass[i][j] = mass;
            out.mass[j][i] = mass;
            out.bending[i][j] = bending;
            out.bending[j][i] = bending;
        }
    }
    out
}

/// Inverse of the leading `n x n` block of a symmetric positive definite matrix, by
/// Cholesky; `None` if it is not positive definite.
fn spd_inverse(m: &ModalMatrix, n: usize) -> Option<ModalMatrix> {
    let inverse = DMatrix::from_fn(n, n, |i, j| m[i][j]).cholesky()?.inverse();
    let mut out = [[0.0; MAX_MODES]; MAX_MODES];
    for (i, row) in out.iter_mut().enumerate().take(n) {
        for (j, entry) in row.iter_mut().enumerate().take(n) {
            *entry = 0.5 * (inverse[(i, j)] + inverse[(j, i)]);
        }
    }
    Some(out)
}

fn mat_mul(a: &ModalMatrix, b: &ModalMatrix, n: usize) -> ModalMatrix {
    let mut out = [[0.0; MAX_MODES]; MAX_MODES];
    for i in 0..n {
        for j in 0..n {
            out[i][j] = (0..n).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

/// The number of active modes: a `usize` known at run time, or [`Modes<N>`] known at compile
/// time, for which the modal loops below are fully unrolled. Both give the same sums in the same
/// order, so the results are bit-identical.
pub trait ModeCount: Copy {
    /// The number of active modes N (1 to 4).
    fn get(self) -> usize;
}

impl ModeCount for usize {
    #[inline(always)]
    fn get(self) -> usize {
        self
    }
}

/// `N` active modes, fixed at compile time (the integrator's hot path, see
/// [`crate::integrator::advance`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Modes<const N: usize>;

impl<const N: usize> ModeCount for Modes<N> {
    #[inline(always)]
    fn get(self) -> usize {
        N
    }
}

/// `a x` over the leading `n` entries.
#[inline(always)]
fn mat_vec(a: &ModalMatrix, x: &Modal, n: impl ModeCount) -> Modal {
    let n = n.get();
    let mut out = [0.0; MAX_MODES];
    for i in 0..n {
        let mut acc = 0.0;
        for j in 0..n {
            acc += a[i][j] * x[j];
        }
        out[i] = acc;
    }
    out
}

/// `x . y` over the leading `n` entries.
#[inline(always)]
fn dot(x: &Modal, y: &Modal, n: impl ModeCount) -> f64 {
    let mut acc = 0.0;
    for i in 0..n.get() {
        acc += x[i] * y[i];
    }
    acc
}

/// Evaluates `$body` with `$n` bound to `$model`'s mode count as a compile-time [`Modes<N>`],
/// so that the modal loops in `$body` are unrolled, without bounds checks or temporaries
/// (the sums are those of the run-time count, in the same order: the same bits).
macro_rules! with_mode_count {
    ($model:expr, |$n:ident| $body:expr) => {
        match $model.n_modes() {
            1 => {
                let $n = Modes::<1>;
                $body
            }
            2 => {
                let $n = Modes::<2>;
                $body
            }
            3 => {
                let $n = Modes::<3>;
                $body
            }
            _ => {
                let $n = Modes::<MAX_MODES>;
                $body
            }
        }
    };
}

fn all_finite(values: impl IntoIterator<Item = f64>) -> bool {
    values.into_iter().all(f64::is_finite)
}

impl ArmModel {
    /// Builds the model of docs/model.md, section 'Plant', for `p`: validates the parameters
    /// (`n_modes` in `1..=4`; `rho`, `L`, `EI`, `Iz` finite and `> 0`; `m_p`, `J_p`,
    /// `beta_s` finite and `>= 0`) and computes `I0`, `D`, `Mee`, `bv`, `K` (section
    /// 'Energy integrals') by Gauss–Legendre quadrature, then `Mee^-1` for the Schur complement.
    ///
    /// Parameters that are valid individually but overflow the integrals (e.g. `EI = 1e308`)
    /// are reported against the parameter that scales the overflowing quantity.
    pub fn new(p: &ArmParameters) -> Result<ArmModel, ParameterError> {
        p.validate()?;
        let n = p.n_modes;
        let length = p.length;
        let modes: Vec<CantileverMode> = (0..n).map(|i| CantileverMode::new(i, length)).collect();
        let beam = beam_integrals(&modes, length);

        let mut phi_tip = [0.0; MAX_MODES];
        let mut slope_tip = [0.0; MAX_MODES];
        for (i, mode) in modes.iter().enumerate() {
            phi_tip[i] = mode.value(length);
            slope_tip[i] = mode.slope(length);
        }

        let i0 = p.iz + p.rho * length.powi(3) / 3.0 + p.m_p * length * length + p.j_p;
        let mut d = [[0.0; MAX_MODES]; MAX_MODES];
        let mut mee = [[0.0; MAX_MODES]; MAX_MODES];
        let mut stiffness = [[0.0; MAX_MODES]; MAX_MODES];
        let mut bv = [0.0; MAX_MODES];
        for i in 0..n {
            bv[i] =
                p.rho * beam.first_moment[i] + p.m_p * length * phi_tip[i] + p.j_p * slope_tip[i];
            for j in 0..n {
                d[i][j] = p.rho * beam.mass[i][j] + p.m_p * phi_tip[i] * phi_tip[j];
                mee[i][j] = d[i][j] + p.j_p * slope_tip[i] * slope_tip[j];
                stiffness[i][j] = p.ei * beam.bending[i][j];
            }
        }

        let overflow = |parameter: &'static str, value: f64| ParameterError {
            parameter,
            value,
            reason: "the model's integrals overflow for this value",
        };
        if !all_finite(stiffness.iter().flatten().copied()) {
            return Err(overflow("EI", p.ei));
        }
        if !all_finite(
            d.iter()
                .chain(mee.iter())
                .flatten()
                .copied()
                .chain(bv)
                .chain([i0]),
        ) {
            return Err(overflow("rho", p.rho));
        }
        let mee_inv = spd_inverse(&mee, n).ok_or(ParameterError {
            parameter: "rho",
            value: p.rho,
            reason: "the modal mass matrix Mee is not numerically positive definite",
        })?;
        let mee_inv_bv = mat_vec(&mee_inv, &bv, n);
        let bv_mee_inv_bv = dot(&bv, &mee_inv_bv, n);
        if !(i0 - bv_mee_inv_bv > 0.0 && all_finite(mee_inv.iter().flatten().copied())) {
            return Err(ParameterError {
                parameter: "rho",
                value: p.rho,
                reason: "the mass matrix M(0) is not numerically positive definite",
            });
        }

        Ok(ArmModel {
            params: *p,
            i0,
            d,
            mee,
            bv,
            stiffness,
            phi_tip,
            mee_inv_d: mat_mul(&mee_inv, &d, n),
            mee_inv_k: mat_mul(&mee_inv, &stiffness, n),
            mee_inv_bv,
            bv_mee_inv_bv,
        })
    }

    /// The parameters the model was built from.
    pub fn parameters(&self) -> &ArmParameters {
        &self.params
    }

    /// Number of modes `N`.
    pub fn n_modes(&self) -> usize {
        self.params.n_modes
    }

    /// `I0 = Iz + rho L^3/3 + m_p L^2 + J_p` (kg m^2) (docs/model.md, section 'Energy integrals').
    pub fn i0(&self) -> f64 {
        self.i0
    }

    /// `D = int rho phi phi^T dx + m_p phi(L) phi(L)^T` (kg)
    /// (docs/model.md, section 'Energy integrals').
    pub fn d(&self) -> &[[f64; 4]; 4] {
        &self.d
    }

    /// `Mee = D + J_p phi'(L) phi'(L)^T` (kg) (docs/model.md, section 'Energy integrals').
    pub fn mee(&self) -> &[[f64; 4]; 4] {
        &self.mee
    }

    /// `bv = int rho x phi dx + m_p L phi(L) + J_p phi'(L)` (kg m)
    /// (docs/model.md, section 'Energy integrals').
    pub fn bv(&self) -> &Modal {
        &self.bv
    }

    /// `K = EI int phi'' phi''^T dx` (N/m) (docs/model.md, section 'Energy integrals').
    pub fn stiffness(&self) -> &[[f64; 4]; 4] {
        &self.stiffness
    }

    /// `phi_i(L)`, which is 1 by the tip normalisation of docs/model.md, section 'Basis'.
    pub fn phi_tip(&self) -> &Modal {
        &self.phi_tip
    }

    /// `M_thth(q) = I0 + q^T D q` (docs/model.md, section 'Equations of motion', erratum E1).
    #[inline]
    pub fn m_theta_theta(&self, q: &Modal) -> f64 {
        with_mode_count!(self, |n| self.m_theta_theta_in(q, n))
    }

    /// [`ArmModel::m_theta_theta`] over `n` modes.
    #[inline(always)]
    fn m_theta_theta_in(&self, q: &Modal, n: impl ModeCount) -> f64 {
        self.i0 + dot(q, &mat_vec(&self.d, q, n), n)
    }

    /// The full mass matrix `M(q) = [[I0 + q^T D q, bv^T], [bv, Mee]]` of docs/model.md,
    /// section 'Equations of motion', zero-padded beyond `n_modes + 1` (for verifiers; not on
    /// the hot path).
    pub fn mass_matrix(&self, q: &Modal) -> [[f64; MAX_MODES + 1]; MAX_MODES + 1] {
        let n = self.n_modes();
        let mut m = [[0.0; MAX_MODES + 1]; MAX_MODES + 1];
        m[0][0] = self.m_theta_theta(q);
        for i in 0..n {
            m[0][i + 1] = self.bv[i];
            m[i + 1][0] = self.bv[i];
            m[i + 1][1..=n].copy_from_slice(&self.mee[i][..n]);
        }
        m
    }

    /// `m_eff(q) = I0 + q^T D q - bv^T Mee^-1 bv` (docs/model.md, section 'Reduced dynamics').
    #[inline]
    pub fn m_eff(&self, q: &Modal) -> f64 {
        with_mode_count!(self, |n| self.m_eff_in(q, n))
    }

    /// [`ArmModel::m_eff`] over `n` modes.
    #[inline(always)]
    fn m_eff_in(&self, q: &Modal, n: impl ModeCount) -> f64 {
        self.m_theta_theta_in(q, n) - self.bv_mee_inv_bv
    }

    /// `Mee^-1 (thd^2 D q - K q - Cs qd)`, with `Cs = beta_s K`, and `D q`.
    #[inline(always)]
    fn flexible_force_over_mee(
        &self,
        q: &Modal,
        theta_dot: f64,
        q_dot: &Modal,
        n: impl ModeCount,
    ) -> Modal {
        let beta_s = self.params.beta_s;
        let mut deflection = [0.0; MAX_MODES];
        for i in 0..n.get() {
            deflection[i] = q[i] + beta_s * q_dot[i];
        }
        let centrifugal = mat_vec(&self.mee_inv_d, q, n);
        let elastic = mat_vec(&self.mee_inv_k, &deflection, n);
        let omega2 = theta_dot * theta_dot;
        let mut y = [0.0; MAX_MODES];
        for i in 0..n.get() {
            y[i] = omega2 * centrifugal[i] - elastic[i];
        }
        y
    }

    /// Reduced (collocated) dynamics of docs/model.md, section 'Reduced dynamics':
    /// `m_eff = I0 + q^T D q - bv^T Mee^-1 bv`,
    /// `h = 2 thd q^T D qd + bv^T Mee^-1 (thd^2 D q - K q - Cs qd)`.
    #[inline]
    pub fn reduced(&self, q: &Modal, theta_dot: f64, q_dot: &Modal) -> Reduced {
        self.reduced_and_free_modal_acceleration(q, theta_dot, q_dot)
            .0
    }

    /// [`ArmModel::reduced`] together with the modal accelerations the elastic, damping and
    /// centrifugal forces alone would cause, `y = Mee^-1 (thd^2 D q - K q - Cs qd)` (m/s^2):
    /// with the hub acceleration `thdd`, `qdd = y - Mee^-1 bv thdd`.
    #[inline]
    pub fn reduced_and_free_modal_acceleration(
        &self,
        q: &Modal,
        theta_dot: f64,
        q_dot: &Modal,
    ) -> (Reduced, Modal) {
        with_mode_count!(self, |n| self
            .reduced_with_flexible_force(q, theta_dot, q_dot, n))
    }

    /// `g = Mee^-1 bv` (m/rad): the modal accelerations per unit hub acceleration,
    /// `qdd = y - g thdd`.
    pub fn mee_inv_bv(&self) -> &Modal {
        &self.mee_inv_bv
    }

    /// `Mee^-1 K` (1/s^2).
    pub fn mee_inv_k(&self) -> &[[f64; MAX_MODES]; MAX_MODES] {
        &self.mee_inv_k
    }

    /// `Mee^-1 D` (dimensionless).
    pub fn mee_inv_d(&self) -> &[[f64; MAX_MODES]; MAX_MODES] {
        &self.mee_inv_d
    }

    /// [`ArmModel::reduced`] together with `Mee^-1 (thd^2 D q - K q - Cs qd)`.
    #[inline(always)]
    fn reduced_with_flexible_force(
        &self,
        q: &Modal,
        theta_dot: f64,
        q_dot: &Modal,
        n: impl ModeCount,
    ) -> (Reduced, Modal) {
        let dq = mat_vec(&self.d, q, n);
        let y = self.flexible_force_over_mee(q, theta_dot, q_dot, n);
        let reduced = Reduced {
            m_eff: self.i0 + dot(q, &dq, n) - self.bv_mee_inv_bv,
            h: 2.0 * theta_dot * dot(&dq, q_dot, n) + dot(&self.bv, &y, n),
        };
        (reduced, y)
    }

    /// Accelerations `(thdd, qdd)` from the equations of motion of docs/model.md, section
    /// 'Equations of motion',
    /// `M [thdd; qdd] + C [thd; qd] + [0; K q + Cs qd] = [1; 0] torque`, with
    /// `torque = u + tau_d`. Eliminating `qdd` (Schur complement with the constant
    /// `Mee^-1`): `thdd = (torque - h) / m_eff`, `qdd = Mee^-1 (thd^2 D q - K q - Cs qd) -
    /// Mee^-1 bv thdd`. Entries of `qdd` beyond `n_modes` are 0.
    #[inline]
    pub fn accelerations(&self, s: &ArmState, torque: f64) -> (f64, Modal) {
        self.accelerations_with(s, torque, self.n_modes())
    }

    /// [`ArmModel::accelerations`] with the mode count `n` given (it must equal
    /// [`ArmModel::n_modes`]): with [`Modes<N>`] the loops are unrolled for `N`.
    #[inline(always)]
    pub fn accelerations_with(&self, s: &ArmState, torque: f64, n: impl ModeCount) -> (f64, Modal) {
        debug_assert_eq!(n.get(), self.n_modes());
        let (Reduced { m_eff, h }, mut q_ddot) =
            self.reduced_with_flexible_force(&s.q, s.theta_dot, &s.q_dot, n);
        let theta_ddot = (torque - h) / m_eff;
        for (q_ddot, g) in q_ddot.iter_mut().zip(&self.mee_inv_bv).take(n.get()) {
            *q_ddot -= g * theta_ddot;
        }
        (theta_ddot, q_ddot)
    }

    /// Total energy `T + U` (J) (docs/model.md, section 'Outputs'):
    /// `T = 1/2 [thd; qd]^T M(q) [thd; qd]`, `U = 1/2 q^T K q`.
    #[inline]
    pub fn energy(&self, s: &ArmState) -> f64 {
        with_mode_count!(self, |n| self.energy_in(s, n))
    }

    /// [`ArmModel::energy`] over `n` modes.
    #[inline(always)]
    fn energy_in(&self, s: &ArmState, n: impl ModeCount) -> f64 {
        let kinetic = self.m_theta_theta_in(&s.q, n) * s.theta_dot * s.theta_dot
            + 2.0 * s.theta_dot * dot(&self.bv, &s.q_dot, n)
            + dot(&s.q_dot, &mat_vec(&self.mee, &s.q_dot, n), n);
        let potential = dot(&s.q, &mat_vec(&self.stiffness, &s.q, n), n);
        0.5 * (kinetic + potential)
    }

    /// Energy stored in the elastic coordinates (J): the strain energy plus the kinetic energy
    /// of the modal motion relative to the rotating frame,
    /// `E_el = 1/2 q^T K q + 1/2 qd^T Mee qd`. It is zero exactly when the link is straight
    /// and not vibrating, whatever the hub does, and it is a positive definite quadratic form
    /// of `(q, qd)`: for free vibration of one mode it is constant over a period, so its
    /// growth or decay measures the growth or decay of the vibration (twice the amplitude
    /// rate).
    #[inline]
    pub fn elastic_energy(&self, s: &ArmState) -> f64 {
        with_mode_count!(self, |n| self.elastic_energy_in(s, n))
    }

    /// [`ArmModel::elastic_energy`] over `n` modes.
    #[inline(always)]
    fn elastic_energy_in(&self, s: &ArmState, n: impl ModeCount) -> f64 {
        let strain = dot(&s.q, &mat_vec(&self.stiffness, &s.q, n), n);
        let modal_kinetic = dot(&s.q_dot, &mat_vec(&self.mee, &s.q_dot, n), n);
        0.5 * (strain + modal_kinetic)
    }

    /// Hub angular momentum `(I0 + q^T D q) thd + bv^T qd` (N m s) (docs/model.md,
    /// section 'Invariants'): constant when `u = tau_d = 0`, growing as `u t` for constant `u`.
    #[inline]
    pub fn momentum(&self, s: &ArmState) -> f64 {
        with_mode_count!(self, |n| self.momentum_in(s, n))
    }

    /// [`ArmModel::momentum`] over `n` modes.
    #[inline(always)]
    fn momentum_in(&self, s: &ArmState, n: impl ModeCount) -> f64 {
        self.m_theta_theta_in(&s.q, n) * s.theta_dot + dot(&self.bv, &s.q_dot, n)
    }

    /// The outputs of docs/model.md, section 'Outputs', that a verifier reads at every
    /// communication point, with one dispatch on the mode count and `q^T D q` computed once
    /// for `M_thth` and `m_eff`: the same bits as [`ArmModel::tip_deflection`],
    /// [`ArmModel::m_theta_theta`], [`ArmModel::m_eff`] and [`ArmModel::elastic_energy`].
    /// Always inlined, so that a caller keeping the outputs stores them where they are kept,
    /// without a temporary.
    #[inline(always)]
    pub fn observed_outputs(&self, s: &ArmState) -> ObservedOutputs {
        with_mode_count!(self, |n| self.observed_outputs_in(s, n))
    }

    /// [`ArmModel::observed_outputs`] over `n` modes.
    #[inline(always)]
    fn observed_outputs_in(&self, s: &ArmState, n: impl ModeCount) -> ObservedOutputs {
        let m_theta_theta = self.m_theta_theta_in(&s.q, n);
        ObservedOutputs {
            w_tip: dot(&self.phi_tip, &s.q, n),
            m_theta_theta,
            // `m_eff_in`'s expression with `M_thth` reused.
            m_eff: m_theta_theta - self.bv_mee_inv_bv,
            elastic_energy: self.elastic_energy_in(s, n),
        }
    }

    /// Tip deflection `w_tip = phi(L)^T q` (m) (docs/model.md, section 'Outputs').
    #[inline]
    pub fn tip_deflection(&self, q: &Modal) -> f64 {
        with_mode_count!(self, |n| dot(&self.phi_tip, q, n))
    }

    /// Tip deflection rate `phi(L)^T qd` (m/s).
    #[inline]
    pub fn tip_deflection_rate(&self, q_dot: &Modal) -> f64 {
        with_mode_count!(self, |n| dot(&self.phi_tip, q_dot, n))
    }

    /// Tip position in the plane, `(L cos theta - w_tip sin theta, L sin theta + w_tip cos theta)` (m).
    pub fn tip_position(&self, theta: f64, q: &Modal) -> (f64, f64) {
        let w = self.tip_deflection(q);
        let length = self.params.length;
        let (sin, cos) = theta.sin_cos();
        (length * cos - w * sin, length * sin + w * cos)
    }

    /// Linearised natural frequencies (rad/s), ascending (docs/model.md, section
    /// 'Invariants'): the nonzero eigenvalues of `M(0)^-1 diag(0, K)`, square-rooted.
    ///
    /// The rigid mode is condensed out (`I0 thdd + bv^T qdd = 0`), leaving the symmetric
    /// problem `K v = omega^2 (Mee - bv bv^T / I0) v`, solved by Cholesky and a symmetric
    /// eigen-decomposition. Empty only if that problem is not numerically positive
    /// definite, which [`ArmModel::new`] rules out.
    pub fn linearised_frequencies(&self) -> Vec<f64> {
        let n = self.n_modes();
        let condensed = DMatrix::from_fn(n, n, |i, j| {
            self.mee[i][j] - self.bv[i] * self.bv[j] / self.i0
        });
        let stiffness = DMatrix::from_fn(n, n, |i, j| self.stiffness[i][j]);
        let Some(cholesky) = condensed.cholesky() else {
            return Vec::new();
        };
        let l = cholesky.l();
        let Some(l_inv) = l.clone().try_inverse() else {
            return Vec::new();
        };
        let symmetric = &l_inv * stiffness * l_inv.transpose();
        let symmetric = (&symmetric + symmetric.transpose()) * 0.5;
        let mut omegas: Vec<f64> = SymmetricEigen::new(symmetric)
            .eigenvalues
            .iter()
            .map(|&lambda| lambda.max(0.0).sqrt())
            .collect();
        omegas.sort_by(f64::total_cmp);
        omegas
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random number in `[-1, 1)` scaled by a power of ten in `[10^-6, 10^1]`
    /// (xorshift64*, seeded per test: the states differ in sign, size and mantissa).
    fn random_component(seed: &mut u64) -> f64 {
        let mut next = || {
            *seed ^= *seed >> 12;
            *seed ^= *seed << 25;
            *seed ^= *seed >> 27;
            seed.wrapping_mul(0x2545_f491_4f6c_dd1d)
        };
        let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
        let decade = (next() % 8) as i32 - 6;
        (2.0 * unit - 1.0) * 10f64.powi(decade)
    }

    /// A state with random components ([`random_component`]) in its first `n_modes` modes and
    /// zeros beyond.
    fn random_state(seed: &mut u64, n_modes: usize) -> ArmState {
        let mut s = ArmState {
            theta: random_component(seed),
            theta_dot: random_component(seed),
            ..ArmState::default()
        };
        for i in 0..n_modes {
            s.q[i] = random_component(seed);
            s.q_dot[i] = random_component(seed);
        }
        s
    }

    #[test]
    fn the_unrolled_computed_outputs_give_the_bits_of_the_run_time_mode_count() {
        let mut seed = 0x9e37_79b9_7f4a_7c15;
        for n_modes in 1..=MAX_MODES {
            // A payload, so that D, Mee and bv have every term of docs/model.md, section
            // 'Energy integrals'.
            let model = ArmModel::new(&ArmParameters {
                n_modes,
                m_p: 0.01,
                j_p: 1e-5,
                beta_s: 1e-4,
                ..ArmParameters::default()
            })
            .expect("valid");
            for _ in 0..1000 {
                let s = random_state(&mut seed, n_modes);
                // The dispatched (unrolled) outputs against the loops over the run-time count.
                let pairs = [
                    (
                        model.m_theta_theta(&s.q),
                        model.m_theta_theta_in(&s.q, n_modes),
                    ),
                    (model.m_eff(&s.q), model.m_eff_in(&s.q, n_modes)),
                    (model.energy(&s), model.energy_in(&s, n_modes)),
                    (
                        model.elastic_energy(&s),
                        model.elastic_energy_in(&s, n_modes),
                    ),
                    (model.momentum(&s), model.momentum_in(&s, n_modes)),
                    (
                        model.tip_deflection(&s.q),
                        dot(&model.phi_tip, &s.q, n_modes),
                    ),
                    (
                        model.tip_deflection_rate(&s.q_dot),
                        dot(&model.phi_tip, &s.q_dot, n_modes),
                    ),
                ];
                for (k, (unrolled, looped)) in pairs.into_iter().enumerate() {
                    assert_eq!(
                        unrolled.to_bits(),
                        looped.to_bits(),
                        "N = {n_modes}, output {k}, state {s:?}"
                    );
                    assert!(
                        looped.is_finite() && looped != 0.0,
                        "N = {n_modes}, output {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_observed_outputs_give_the_bits_of_the_single_outputs() {
        let mut seed = 0x2545_f491_4f6c_dd1d;
        for n_modes in 1..=MAX_MODES {
            let model = ArmModel::new(&ArmParameters {
                n_modes,
                m_p: 0.01,
                j_p: 1e-5,
                ..ArmParameters::default()
            })
            .expect("valid");
            for _ in 0..1000 {
                let s = random_state(&mut seed, n_modes);
                let observed = model.observed_outputs(&s);
                let pairs = [
                    (observed.w_tip, model.tip_deflection(&s.q)),
                    (observed.m_theta_theta, model.m_theta_theta(&s.q)),
                    (observed.m_eff, model.m_eff(&s.q)),
                    (observed.elastic_energy, model.elastic_energy(&s)),
                ];
                for (k, (together, single)) in pairs.into_iter().enumerate() {
                    assert_eq!(
                        together.to_bits(),
                        single.to_bits(),
                        "N = {n_modes}, output {k}, state {s:?}"
                    );
                    assert!(
                        single.is_finite() && single != 0.0,
                        "N = {n_modes}, output {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_unrolled_reduced_dynamics_give_the_bits_of_the_run_time_mode_count() {
        for n_modes in 1..=MAX_MODES {
            let model = ArmModel::new(&ArmParameters {
                n_modes,
                beta_s: 1e-4,
                ..ArmParameters::default()
            })
            .expect("valid");
            for k in 0..200 {
                let phase = k as f64 * 0.37;
                let (mut q, mut q_dot) = ([0.0; MAX_MODES], [0.0; MAX_MODES]);
                for i in 0..n_modes {
                    q[i] = 1e-3 * (phase + i as f64).sin() / (i + 1) as f64;
                    q_dot[i] = 0.2 * (1.3 * phase - i as f64).cos();
                }
                let theta_dot = 3.0 * (0.7 * phase).sin();
                let (reduced, free) =
                    model.reduced_and_free_modal_acceleration(&q, theta_dot, &q_dot);
                let (looped, looped_free) =
                    model.reduced_with_flexible_force(&q, theta_dot, &q_dot, n_modes);
                let bits = |r: &Reduced, y: &Modal| {
                    let mut v = vec![r.m_eff.to_bits(), r.h.to_bits()];
                    v.extend(y.iter().map(|x| x.to_bits()));
                    v
                };
                assert_eq!(
                    bits(&reduced, &free),
                    bits(&looped, &looped_free),
                    "N = {n_modes}"
                );
                assert_ne!(reduced.h, 0.0);
            }
        }
    }
}

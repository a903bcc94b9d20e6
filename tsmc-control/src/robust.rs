//! The uncertainty box of the tip-rate law and the bound on its model error over that box
//! (docs/model.md, section 'Tip-rate robustness').
//!
//! The tip-rate law (law 2) computes its torque from a nominal model. The true plant differs
//! from it by an unknown point of a box of relative length error, tip payload, stiffness error
//! and damping. Writing the sliding dynamics of a plant `P` as
//!
//! `s_dot = b (u + tau_d - h) - a_r + gamma Y`,  `b = (1 - gamma G) / m_eff`,
//!
//! with `G = sum_i g_i` (`g = Mee^-1 bv`, the modal accelerations per unit hub acceleration,
//! summed over the controller's modes: the tip coupling) and `Y = sum_i y_i`
//! (`y = Mee^-1 (thd^2 D q - K q - Cs qd)`, the modal accelerations of the elastic forces
//! alone), the law `u = h_hat + m_s_hat (a_r - gamma Y_hat - rho)` with
//! `m_s_hat = 1 / b_hat` gives
//!
//! `s_dot = -c rho + Delta`,  `c = b / b_hat`,
//! `Delta = b (h_hat - h) + (c - 1)(a_r - gamma Y_hat) + gamma (Y - Y_hat) + b tau_d`.
//!
//! To first order in the elastic state, `h = -kappa_h . (q + beta_s qd)` plus terms of second
//! order (`2 thd q^T D qd`, `thd^2 bv^T Mee^-1 D q`) and `Y = -kappa_y . (q + beta_s qd)` plus
//! `thd^2 1^T Mee^-1 D q`, with the reflected stiffness `kappa_h = bv^T Mee^-1 K` (N m per m)
//! and `kappa_y = 1^T Mee^-1 K` (1/s^2). [`ModelErrorBound::new`] evaluates these
//! coefficients at every corner of the box and at its centre, and keeps, per mode, the
//! largest `|b (kappa_h - kappa_h_hat) - gamma (kappa_y - kappa_y_hat)|` (on `|q_i|`) and the
//! same with the damping (on `|qd_i|`), the largest `|c - 1|` (on `|a_r - gamma Y_hat|`), the
//! smallest and largest `c`, and generous magnitudes of the second-order terms. The robust
//! gain is then
//!
//! `k_robust = (k_b + sum_i A_i |q_i| + B_i |qd_i| + C |a_r - gamma Y_hat|
//!              + E thd^2 |q|_1 + F |thd| |q|_1 |qd|_1) / c_min`,
//!
//! so that `c k_robust >= |Delta|` for every plant of the box whose external disturbance
//! satisfies `|b tau_d| <= k_b`. The corners are where the coefficients, which are monotone in
//! each of length, payload, stiffness and damping over the box, take their extremes.

use flexlink_model::{ArmModel, ArmParameters, Modal, ParameterError, MAX_MODES};

/// The plants the tip-rate law must hold for, relative to its nominal model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertaintyBox {
    /// Relative error of the link length: `L` in `[L_hat (1 - x), L_hat (1 + x)]`.
    pub length: f64,
    /// Largest tip payload as a fraction of the link's mass `rho L`, added to the nominal
    /// `m_p`: `m_p` in `[m_p_hat, m_p_hat + x rho L]`.
    pub payload: f64,
    /// Relative error of the bending stiffness: `EI` in `[EI_hat (1 - x), EI_hat (1 + x)]`.
    pub stiffness: f64,
    /// Largest stiffness-proportional damping `beta_s` \[s\]: `beta_s` in
    /// `[beta_s_hat, beta_s_hat + x]`.
    pub damping: f64,
}

impl Default for UncertaintyBox {
    /// The box of the robustness study: `L` within 10 %, payload up to 10 % of the link's
    /// mass (the paper's Table 2 case is a corner), `EI` within 20 %, `beta_s` up to 1e-3 s.
    fn default() -> Self {
        Self {
            length: 0.1,
            payload: 0.1,
            stiffness: 0.2,
            damping: 1e-3,
        }
    }
}

impl UncertaintyBox {
    /// The plant at one corner of the box; `corner` bit 0 picks the length, 1 the payload,
    /// 2 the stiffness, 3 the damping (0 the low end, 1 the high end).
    pub fn corner(&self, nominal: &ArmParameters, corner: u32) -> ArmParameters {
        let pick = |bit: u32, low: f64, high: f64| if corner >> bit & 1 == 0 { low } else { high };
        let mut p = *nominal;
        p.length = nominal.length * pick(0, 1.0 - self.length, 1.0 + self.length);
        p.m_p = nominal.m_p + pick(1, 0.0, self.payload * nominal.rho * p.length);
        p.ei = nominal.ei * pick(2, 1.0 - self.stiffness, 1.0 + self.stiffness);
        p.beta_s = nominal.beta_s + pick(3, 0.0, self.damping);
        p
    }

    /// The number of corners.
    pub const CORNERS: u32 = 16;
}

/// The coefficients of the sliding dynamics of one plant, to first order in the elastic state.
#[derive(Debug, Clone, Copy)]
struct SlidingCoefficients {
    /// `b = (1 - gamma G) / m_eff(0)` \[1/(kg m^2)\].
    b: f64,
    /// `kappa_h = bv^T Mee^-1 K` \[N m / m\].
    kappa_h: Modal,
    /// `kappa_y = 1^T Mee^-1 K` \[1/s^2\].
    kappa_y: Modal,
    /// `beta_s` \[s\].
    beta_s: f64,
    /// Magnitude of the centrifugal terms per `thd^2 |q_j|`: `b |bv^T Mee^-1 D| + gamma |1^T Mee^-1 D|`.
    centrifugal: f64,
    /// Magnitude of the Coriolis term per `|thd| |q|_1 |qd|_1`: `2 b max |D|`.
    coriolis: f64,
}

/// `G = sum_{i < n} g_i`, the tip coupling of the first `n` modes (tip-normalised modes:
/// `phi_i(L) = 1`): the tip acceleration per unit hub acceleration, with the sign removed.
pub fn tip_coupling(model: &ArmModel, n: usize) -> f64 {
    model.mee_inv_bv().iter().take(n).sum()
}

impl SlidingCoefficients {
    fn of(model: &ArmModel, gamma: f64, n: usize) -> Self {
        let m_eff = model.m_eff(&[0.0; MAX_MODES]);
        let b = (1.0 - gamma * tip_coupling(model, n)) / m_eff;
        let g = model.mee_inv_bv();
        let mee_inv_k = model.mee_inv_k();
        let mee_inv_d = model.mee_inv_d();
        let mut kappa_h = [0.0; MAX_MODES];
        let mut kappa_y = [0.0; MAX_MODES];
        let mut centrifugal: f64 = 0.0;
        let mut d_max: f64 = 0.0;
        for j in 0..n {
            let mut bv_d = 0.0;
            let mut one_d = 0.0;
            for i in 0..n {
                // bv^T Mee^-1 K = (Mee^-1 bv)^T K since Mee is symmetric.
                kappa_h[j] += g[i] * model.stiffness()[i][j];
                kappa_y[j] += mee_inv_k[i][j];
                bv_d += model.bv()[i] * mee_inv_d[i][j];
                one_d += mee_inv_d[i][j];
                d_max = d_max.max(model.d()[i][j].abs());
            }
            centrifugal = centrifugal.max(b.abs() * bv_d.abs() + gamma * one_d.abs());
        }
        Self {
            b,
            kappa_h,
            kappa_y,
            beta_s: model.parameters().beta_s,
            centrifugal,
            coriolis: 2.0 * b.abs() * d_max,
        }
    }
}

/// The bound on the model error `Delta` of the tip-rate law over an [`UncertaintyBox`]
/// (module documentation), for `n` modes of the nominal model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelErrorBound {
    /// `A_i`: \[rad/s^2 per m\] of `|q_i|`.
    pub on_q: Modal,
    /// `B_i`: \[rad/s^2 per m/s\] of `|qd_i|`.
    pub on_q_dot: Modal,
    /// `C`: largest `|c - 1|`, on `|a_r - gamma Y_hat|`.
    pub on_acceleration: f64,
    /// `E`: on `thd^2 |q|_1`.
    pub centrifugal: f64,
    /// `F`: on `|thd| |q|_1 |qd|_1`.
    pub coriolis: f64,
    /// Smallest `c = b / b_hat` over the box.
    pub c_min: f64,
    /// Largest `c` over the box.
    pub c_max: f64,
    /// Smallest `1 - gamma G` over the box: the factor of the input gain of `s`, which must
    /// stay positive (relative degree one, known sign).
    pub input_gain_factor_min: f64,
    /// Number of modes the bound covers (the nominal model's).
    pub n_modes: usize,
}

/// Why a bound could not be formed.
#[derive(Debug, Clone, PartialEq)]
pub enum BoundError {
    /// A corner of the box is not a valid plant.
    Corner(ParameterError),
    /// At some plant of the box `1 - gamma G <= 0`: the tip-rate term would reverse the sign
    /// of the input gain of `s`. The value is that factor.
    InputGainSign(f64),
}

impl ModelErrorBound {
    /// The bound for the nominal model `nominal` (with its `n_modes`), tip-rate gain `gamma`
    /// and box `uncertainty`.
    pub fn new(
        nominal: &ArmModel,
        gamma: f64,
        uncertainty: &UncertaintyBox,
    ) -> Result<Self, BoundError> {
        let n = nominal.n_modes();
        let hat = SlidingCoefficients::of(nominal, gamma, n);
        let mut bound = Self {
            on_q: [0.0; MAX_MODES],
            on_q_dot: [0.0; MAX_MODES],
            on_acceleration: 0.0,
            centrifugal: 0.0,
            coriolis: 0.0,
            c_min: f64::INFINITY,
            c_max: 0.0,
            input_gain_factor_min: f64::INFINITY,
            n_modes: n,
        };
        let plants = (0..UncertaintyBox::CORNERS)
            .map(|corner| uncertainty.corner(nominal.parameters(), corner))
            .chain(std::iter::once(*nominal.parameters()));
        for plant in plants {
            let model = ArmModel::new(&plant).map_err(BoundError::Corner)?;
            let factor = 1.0 - gamma * tip_coupling(&model, n);
            if factor <= 0.0 {
                return Err(BoundError::InputGainSign(factor));
            }
            bound.input_gain_factor_min = bound.input_gain_factor_min.min(factor);
            let x = SlidingCoefficients::of(&model, gamma, n);
            let c = x.b / hat.b;
            bound.c_min = bound.c_min.min(c);
            bound.c_max = bound.c_max.max(c);
            bound.on_acceleration = bound.on_acceleration.max((c - 1.0).abs());
            for i in 0..n {
                let on_q =
                    x.b * (x.kappa_h[i] - hat.kappa_h[i]) - gamma * (x.kappa_y[i] - hat.kappa_y[i]);
                let on_q_dot = x.b * (x.beta_s * x.kappa_h[i] - hat.beta_s * hat.kappa_h[i])
                    - gamma * (x.beta_s * x.kappa_y[i] - hat.beta_s * hat.kappa_y[i]);
                bound.on_q[i] = bound.on_q[i].max(on_q.abs());
                bound.on_q_dot[i] = bound.on_q_dot[i].max(on_q_dot.abs());
            }
            bound.centrifugal = bound.centrifugal.max(x.centrifugal + hat.centrifugal);
            bound.coriolis = bound.coriolis.max(x.coriolis + hat.coriolis);
        }
        Ok(bound)
    }

    /// `k_robust` of the module documentation \[rad/s^2\], for the external-disturbance bound
    /// `k_b`, the measured state and `a = a_r - gamma Y_hat`.
    #[inline]
    pub fn robust_gain(&self, k_b: f64, theta_dot: f64, q: &Modal, q_dot: &Modal, a: f64) -> f64 {
        let mut modal = 0.0;
        let mut q_norm = 0.0;
        let mut q_dot_norm = 0.0;
        for i in 0..self.n_modes {
            modal += self.on_q[i] * q[i].abs() + self.on_q_dot[i] * q_dot[i].abs();
            q_norm += q[i].abs();
            q_dot_norm += q_dot[i].abs();
        }
        let second_order = self.centrifugal * theta_dot * theta_dot * q_norm
            + self.coriolis * theta_dot.abs() * q_norm * q_dot_norm;
        (k_b + modal + self.on_acceleration * a.abs() + second_order) / self.c_min
    }
}

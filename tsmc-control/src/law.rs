//! The two control laws, as pure functions of the current inputs:
//! the collocated terminal sliding mode law of docs/model.md, section 'Collocated law', and
//! the paper-faithful two-channel law of section 'Paper law'.

use flexlink_model::ArmModel;

use crate::power::{
    sat, signed_power, signed_power_with_derivatives, signed_power_with_derivatives_ln,
};

/// Gains of the collocated law (docs/model.md, section 'Collocated law').
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollocatedGains {
    /// `lambda` of `s = e_dot + lambda S_p(e)` \[1/s\].
    pub lambda: f64,
    /// `k` of the reaching term `k S_r(s)`.
    pub k: f64,
    /// `k_b` of the boundary-layer term `k_b sat(s / phi_b)` \[rad/s^2\].
    pub k_b: f64,
    /// Boundary-layer width `phi_b` \[rad/s\].
    pub phi_b: f64,
    /// Regularisation half-width of `S_p(e)` \[rad\].
    pub eps_e: f64,
    /// Regularisation half-width of `S_r(s)` \[rad/s\].
    pub eps_s: f64,
    /// `ln(eps_e)`, which `S_p(e)`'s derivative in `p` needs inside the band: computed once by
    /// [`CollocatedGains::new`] (it must equal `eps_e.ln()`).
    pub ln_eps_e: f64,
}

impl CollocatedGains {
    /// The gains `lambda` \[1/s\], `k`, `k_b` \[rad/s^2\], `phi_b` \[rad/s\], `eps_e` \[rad\] and
    /// `eps_s` \[rad/s\], with `ln_eps_e = ln(eps_e)`.
    pub fn new(lambda: f64, k: f64, k_b: f64, phi_b: f64, eps_e: f64, eps_s: f64) -> Self {
        Self {
            lambda,
            k,
            k_b,
            phi_b,
            eps_e,
            eps_s,
            ln_eps_e: eps_e.ln(),
        }
    }
}

/// What the collocated law is evaluated on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollocatedInputs {
    /// Tracking error `e = theta - theta_d`.
    pub e: f64,
    /// Its rate `e_dot = theta_dot - theta_d_dot`.
    pub e_dot: f64,
    /// Desired acceleration.
    pub theta_d_ddot: f64,
    /// Surface exponent `p = p_f` (filter state).
    pub p: f64,
    /// Filter derivative `p_f' = (p_fuzzy - p_f) / tau_p` (0 for fixed `p`).
    pub p_rate: f64,
    /// Reaching exponent `r`.
    pub r: f64,
    /// Nominal effective inertia `m_hat` (docs/model.md, section 'Reduced dynamics').
    pub m_hat: f64,
    /// Nominal `h_hat`.
    pub h_hat: f64,
}

/// Result of the collocated law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollocatedLaw {
    /// Sliding variable `s = e_dot + lambda S_p(e)`.
    pub sliding_variable: f64,
    /// Reference acceleration
    /// `a_r = theta_d_ddot - lambda S_p'(e) e_dot - lambda (dS_p/dp)(e) p_f'`.
    pub a_r: f64,
    /// Hub torque `u = h_hat + m_hat [a_r - k S_r(s) - k_b sat(s/phi_b)]`.
    pub u: f64,
}

/// The collocated TSMC law of docs/model.md, section 'Sliding variable and torque'.
#[inline]
pub fn collocated(gains: &CollocatedGains, x: &CollocatedInputs) -> CollocatedLaw {
    let sp = signed_power_with_derivatives_ln(x.e, x.p, gains.eps_e, || gains.ln_eps_e);
    let s = x.e_dot + gains.lambda * sp.value;
    let a_r = x.theta_d_ddot - gains.lambda * (sp.d_dx * x.e_dot + sp.d_da * x.p_rate);
    let reaching = gains.k * signed_power(s, x.r, gains.eps_s) + gains.k_b * sat(s / gains.phi_b);
    CollocatedLaw {
        sliding_variable: s,
        a_r,
        u: x.h_hat + x.m_hat * (a_r - reaching),
    }
}

/// Gains of the paper law (docs/model.md, section 'Paper law'), channels `(theta, q_1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperGains {
    /// `Lambda = diag(lambda[0], lambda[1])`.
    pub lambda: [f64; 2],
    /// `K_gain = diag(k[0], k[1])`.
    pub k: [f64; 2],
    /// Bound `rho_xi` of the robust term (eq. 22); 0 turns it off.
    pub rho_xi: f64,
    /// Regularisation half-width of `S_p(e_i)`, both channels.
    pub eps_e: f64,
    /// Regularisation half-width of `S_r(s_i)`, both channels.
    pub eps_s: f64,
}

/// The paper's nominal parameter vector `eta0 = [I0, D, bv, K]` for `N = 1`
/// (docs/model.md, section 'Paper law'), taken from the first mode of a nominal [`ArmModel`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperNominal {
    /// `eta0`.
    pub eta: [f64; 4],
    /// `Mee_11` of the nominal model (equals `D_11` without a payload's
    /// rotary inertia); used only for the reported `V = 1/2 s^T M s`.
    pub mee: f64,
}

impl PaperNominal {
    /// `eta0 = [I0, D_11, bv_1, K_11]` of `model`.
    pub fn from_model(model: &ArmModel) -> Self {
        Self {
            eta: [
                model.i0(),
                model.d()[0][0],
                model.bv()[0],
                model.stiffness()[0][0],
            ],
            mee: model.mee()[0][0],
        }
    }

    /// Nominal `M(q) = [[I0 + D q^2, bv], [bv, Mee]]` for `N = 1`.
    pub fn mass_matrix(&self, q: f64) -> [[f64; 2]; 2] {
        let [i0, d, bv, _] = self.eta;
        [[i0 + d * q * q, bv], [bv, self.mee]]
    }
}

/// What the paper law is evaluated on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperInputs {
    /// Measured hub rate.
    pub theta_dot: f64,
    /// Measured first modal coordinate `q` (desired 0).
    pub q: f64,
    /// Its rate.
    pub q_dot: f64,
    /// `theta - theta_d`.
    pub e: f64,
    /// `theta_dot - theta_d_dot`.
    pub e_dot: f64,
    /// Desired hub rate.
    pub theta_d_dot: f64,
    /// Desired hub acceleration.
    pub theta_d_ddot: f64,
    /// Surface exponent.
    pub p: f64,
    /// Reaching exponent.
    pub r: f64,
}

/// Result of the paper law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperLaw {
    /// `s = e_dot + Lambda S_p(e)`, `e = [theta - theta_d, q]`.
    pub sliding_variable: [f64; 2],
    /// `v_r = [theta_d_dot, 0] - Lambda S_p(e)`.
    pub v_r: [f64; 2],
    /// `a_r = [theta_d_ddot, 0] - Lambda S_p'(e) e_dot`.
    pub a_r: [f64; 2],
    /// Corrected regressor `Y_r` (docs/model.md, section 'Paper law').
    pub regressor: [[f64; 4]; 2],
    /// Robust term `xi = -rho_xi Y_r^T s / |Y_r^T s|` (eq. 22).
    pub xi: [f64; 4],
    /// `tau = Y_r (eta0 + xi) - K_gain S_r(s)`; only `tau[0]` is applied.
    pub tau: [f64; 2],
}

/// The paper-faithful law of docs/model.md, section 'Paper law' (corrected regressor,
/// `N = 1`). It ignores `dp/dt` as the paper does (erratum E13).
pub fn paper(gains: &PaperGains, nominal: &PaperNominal, x: &PaperInputs) -> PaperLaw {
    let e = [x.e, x.q];
    let e_dot = [x.e_dot, x.q_dot];
    let mut s = [0.0; 2];
    let mut v_r = [x.theta_d_dot, 0.0];
    let mut a_r = [x.theta_d_ddot, 0.0];
    for i in 0..2 {
        let sp = signed_power_with_derivatives(e[i], x.p, gains.eps_e);
        s[i] = e_dot[i] + gains.lambda[i] * sp.value;
        v_r[i] -= gains.lambda[i] * sp.value;
        a_r[i] -= gains.lambda[i] * sp.d_dx * e_dot[i];
    }
    let (thd, q, qd) = (x.theta_dot, x.q, x.q_dot);
    let regressor = [
        [
            a_r[0],
            q * q * a_r[0] + q * qd * v_r[0] + thd * q * v_r[1],
            a_r[1],
            0.0,
        ],
        [0.0, a_r[1] - thd * q * v_r[0], a_r[0], q],
    ];
    let mut yts = [0.0; 4];
    for (j, entry) in yts.iter_mut().enumerate() {
        *entry = regressor[0][j] * s[0] + regressor[1][j] * s[1];
    }
    let norm = yts.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut xi = [0.0; 4];
    if norm > 0.0 {
        for j in 0..4 {
            xi[j] = -gains.rho_xi * yts[j] / norm;
        }
    }
    let mut tau = [0.0; 2];
    for i in 0..2 {
        let y_eta: f64 = (0..4)
            .map(|j| regressor[i][j] * (nominal.eta[j] + xi[j]))
            .sum();
        tau[i] = y_eta - gains.k[i] * signed_power(s[i], x.r, gains.eps_s);
    }
    PaperLaw {
        sliding_variable: s,
        v_r,
        a_r,
        regressor,
        xi,
        tau,
    }
}

/// Gains of the tip-rate law (law 2, docs/model.md, section 'Tip-rate law').
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipRateGains {
    /// `lambda`, `k`, `k_b` (here the bound on the external disturbance's acceleration
    /// `|b tau_d|`), `phi_b`, `eps_e`, `eps_s`, as in the collocated law.
    pub collocated: CollocatedGains,
    /// `gamma` of `s = e_dot + lambda S_p(e) + gamma w_dot` \[rad/m\].
    pub gamma: f64,
    /// `beta` of the sampled reaching law: the reaching term is limited to `beta |s| / h`, so
    /// one held step removes at most the fraction `c beta` of `s`; in `(0, 1)`.
    pub reaching_fraction: f64,
}

/// What the tip-rate law is evaluated on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipRateInputs {
    /// `e`, `e_dot`, `theta_d_ddot`, `p`, `p_f'`, `r`, and `m_hat`, `h_hat` of the nominal
    /// reduced dynamics, as in the collocated law.
    pub collocated: CollocatedInputs,
    /// `w_dot = sum_i qd_i` over the controller's modes: the tip rate of the modelled modes
    /// (tip-normalised, `phi_i(L) = 1`) \[m/s\].
    pub tip_rate: f64,
    /// Nominal tip coupling `G_hat = sum_i (Mee^-1 bv)_i` \[m/rad\].
    pub tip_coupling: f64,
    /// Nominal `Y_hat = sum_i (Mee^-1 (thd^2 D q - K q - Cs qd))_i`: the tip acceleration
    /// of the elastic forces alone \[m/s^2\].
    pub free_tip_acceleration: f64,
    /// The sample time `h` the torque is held for \[s\]; 0 when unknown (no limit).
    pub step: f64,
}

/// Result of the tip-rate law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipRateLaw {
    /// `s = e_dot + lambda S_p(e) + gamma w_dot`.
    pub sliding_variable: f64,
    /// `a_r = theta_d_ddot - lambda S_p'(e) e_dot - lambda (dS_p/dp)(e) p_f'`.
    pub a_r: f64,
    /// `m_s_hat = m_hat / (1 - gamma G_hat)`: the nominal inertia of the sliding dynamics.
    pub m_s: f64,
    /// The applied reaching term `rho_h = sign(s) min(|rho(s)|, beta |s| / h)` with
    /// `rho(s) = k S_r(s) + k_robust sat(s / phi_b)` \[rad/s^2\].
    pub reaching: f64,
    /// The robust gain `k_robust` used \[rad/s^2\].
    pub k_robust: f64,
    /// The quasi-sliding band: `max(eps_s, phi_b, 2 h k_robust / beta, (2 h k / beta)^(1/(1-r)))`
    /// \[rad/s\]. Outside it the limit is inactive, so the continuous law acts and `V` falls
    /// at every sample by the finite-time rate.
    pub band: f64,
    /// Hub torque `u = h_hat + m_s_hat (a_r - gamma Y_hat - rho_h)` \[N m\].
    pub u: f64,
}

/// The tip-rate law (law 2): the terminal sliding surface with a tip-rate term that damps the
/// elastic modes on the surface, a reaching gain that covers the model error over an
/// uncertainty box, and a reaching term limited for the sample time (docs/model.md section
/// "Tip-rate law"). `k_robust(a)` gives the robust gain for `a = a_r - gamma Y_hat`
/// ([`crate::robust::ModelErrorBound::robust_gain`]).
#[inline]
pub fn tip_rate(
    gains: &TipRateGains,
    x: &TipRateInputs,
    k_robust: impl FnOnce(f64) -> f64,
) -> TipRateLaw {
    let g = &gains.collocated;
    let c = &x.collocated;
    let sp = signed_power_with_derivatives_ln(c.e, c.p, g.eps_e, || g.ln_eps_e);
    let s = c.e_dot + g.lambda * sp.value + gains.gamma * x.tip_rate;
    let a_r = c.theta_d_ddot - g.lambda * (sp.d_dx * c.e_dot + sp.d_da * c.p_rate);
    let a = a_r - gains.gamma * x.free_tip_acceleration;
    let k_robust = k_robust(a);
    let continuous = g.k * signed_power(s, c.r, g.eps_s) + k_robust * sat(s / g.phi_b);
    let beta = gains.reaching_fraction;
    let (reaching, band) = if x.step > 0.0 {
        let limit = beta * s.abs() / x.step;
        let band = g
            .eps_s
            .max(g.phi_b)
            .max(2.0 * x.step * k_robust / beta)
            .max((2.0 * x.step * g.k / beta).powf(1.0 / (1.0 - c.r)));
        (continuous.clamp(-limit, limit), band)
    } else {
        (continuous, g.eps_s.max(g.phi_b))
    };
    let m_s = c.m_hat / (1.0 - gains.gamma * x.tip_coupling);
    TipRateLaw {
        sliding_variable: s,
        a_r,
        m_s,
        reaching,
        k_robust,
        band,
        u: c.h_hat + m_s * (a - reaching),
    }
}

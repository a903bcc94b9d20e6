//! The variable table of the FuzzyTSMC FMU: the single source of truth for
//! `modelDescription/FuzzyTSMC.xml` (generated from it) and for the value references that
//! [`crate::controller::ControllerFmu`] serves.

use fmi2_export::definition::{ValueReference, Variable};
use tsmc_control::Law;

/// Value references, one constant per variable (all base types share one numbering).
pub mod vr {
    use super::ValueReference;

    pub const LAW: ValueReference = 0;
    pub const FUZZY: ValueReference = 1;
    pub const P_FIXED: ValueReference = 2;
    pub const R_FIXED: ValueReference = 3;
    pub const LAMBDA: ValueReference = 4;
    pub const K: ValueReference = 5;
    pub const K_B: ValueReference = 6;
    pub const PHI_B: ValueReference = 7;
    pub const EPS_E: ValueReference = 8;
    pub const EPS_S: ValueReference = 9;
    pub const TAU_P: ValueReference = 10;
    pub const E1: ValueReference = 11;
    pub const E2: ValueReference = 12;
    pub const LAMBDA2: ValueReference = 13;
    pub const K2: ValueReference = 14;
    pub const RHO_XI: ValueReference = 15;
    pub const NOMINAL_N_MODES: ValueReference = 16;
    pub const NOMINAL_RHO: ValueReference = 17;
    pub const NOMINAL_LENGTH: ValueReference = 18;
    pub const NOMINAL_EI: ValueReference = 19;
    pub const NOMINAL_IZ: ValueReference = 20;
    pub const NOMINAL_M_P: ValueReference = 21;
    pub const NOMINAL_J_P: ValueReference = 22;
    pub const NOMINAL_BETA_S: ValueReference = 23;
    pub const TRAJECTORY: ValueReference = 24;
    pub const BUMP_AMPLITUDE: ValueReference = 25;
    pub const BUMP_START: ValueReference = 26;
    pub const BUMP_DURATION: ValueReference = 27;
    pub const SINE_AMPLITUDE: ValueReference = 28;
    pub const SINE_FREQUENCY: ValueReference = 29;
    pub const SINE_START: ValueReference = 30;
    pub const SINE_WINDOW: ValueReference = 31;
    pub const GAMMA: ValueReference = 32;
    pub const REACHING_FRACTION: ValueReference = 33;
    pub const UNCERTAINTY_LENGTH: ValueReference = 34;
    pub const UNCERTAINTY_PAYLOAD: ValueReference = 35;
    pub const UNCERTAINTY_STIFFNESS: ValueReference = 36;
    pub const UNCERTAINTY_DAMPING: ValueReference = 37;

    pub const THETA: ValueReference = 100;
    pub const THETA_DOT: ValueReference = 101;
    /// `q[1]`; `q[i]` is `Q + i - 1`.
    pub const Q: ValueReference = 102;
    /// `q_dot[1]`; `q_dot[i]` is `Q_DOT + i - 1`.
    pub const Q_DOT: ValueReference = 106;
    pub const W_TIP: ValueReference = 110;
    pub const THETA_D_IN: ValueReference = 111;
    pub const THETA_D_DOT_IN: ValueReference = 112;
    pub const THETA_D_DDOT_IN: ValueReference = 113;

    pub const U: ValueReference = 200;
    pub const THETA_D: ValueReference = 201;
    pub const THETA_D_DOT: ValueReference = 202;
    pub const THETA_D_DDOT: ValueReference = 203;
    pub const E: ValueReference = 204;
    pub const E_DOT: ValueReference = 205;
    pub const S: ValueReference = 206;
    pub const V: ValueReference = 207;
    pub const P: ValueReference = 208;
    pub const R: ValueReference = 209;
    pub const ALPHA: ValueReference = 210;
    pub const N: ValueReference = 211;
    pub const M_HAT: ValueReference = 212;
    pub const S2: ValueReference = 213;
    pub const TAU2_UNAPPLIED: ValueReference = 214;
    pub const P_FUZZY: ValueReference = 215;
    pub const BAND: ValueReference = 216;
    pub const K_ROBUST: ValueReference = 217;
}

/// Codes of the `trajectory` parameter.
pub mod trajectory_code {
    pub const BUMP: i32 = 0;
    pub const SINE: i32 = 1;
    pub const EXTERNAL: i32 = 2;
}

const RAD: Option<&str> = Some("rad");
const RAD_S: Option<&str> = Some("rad/s");
const RAD_S2: Option<&str> = Some("rad/s2");
const M: Option<&str> = Some("m");
const M_S: Option<&str> = Some("m/s");
const KG: Option<&str> = Some("kg");
const KG_M2: Option<&str> = Some("kg.m2");
const S: Option<&str> = Some("s");

/// In initialization mode every output is computed from the inputs at the start time (and the
/// parameters, which are fixed by then): the knowns of the InitialUnknowns.
const INITIAL_KNOWNS: &[ValueReference] = &[
    vr::LAW,
    vr::FUZZY,
    vr::P_FIXED,
    vr::R_FIXED,
    vr::LAMBDA,
    vr::K,
    vr::K_B,
    vr::PHI_B,
    vr::EPS_E,
    vr::EPS_S,
    vr::TAU_P,
    vr::E1,
    vr::E2,
    vr::LAMBDA2,
    vr::K2,
    vr::RHO_XI,
    vr::NOMINAL_N_MODES,
    vr::NOMINAL_RHO,
    vr::NOMINAL_LENGTH,
    vr::NOMINAL_EI,
    vr::NOMINAL_IZ,
    vr::NOMINAL_M_P,
    vr::NOMINAL_J_P,
    vr::NOMINAL_BETA_S,
    vr::TRAJECTORY,
    vr::BUMP_AMPLITUDE,
    vr::BUMP_START,
    vr::BUMP_DURATION,
    vr::SINE_AMPLITUDE,
    vr::SINE_FREQUENCY,
    vr::SINE_START,
    vr::SINE_WINDOW,
    vr::GAMMA,
    vr::REACHING_FRACTION,
    vr::UNCERTAINTY_LENGTH,
    vr::UNCERTAINTY_PAYLOAD,
    vr::UNCERTAINTY_STIFFNESS,
    vr::UNCERTAINTY_DAMPING,
    vr::THETA,
    vr::THETA_DOT,
    vr::Q,
    vr::Q + 1,
    vr::Q + 2,
    vr::Q + 3,
    vr::Q_DOT,
    vr::Q_DOT + 1,
    vr::Q_DOT + 2,
    vr::Q_DOT + 3,
    vr::W_TIP,
    vr::THETA_D_IN,
    vr::THETA_D_DOT_IN,
    vr::THETA_D_DDOT_IN,
];

const fn output(
    value_reference: ValueReference,
    name: &'static str,
    unit: Option<&'static str>,
    description: &'static str,
) -> Variable {
    Variable::real_output(value_reference, name, unit, description)
        .initially_depends_on(INITIAL_KNOWNS)
}

/// Every variable of the FuzzyTSMC FMU, in value-reference order (docs/model.md, sections
/// 'Trajectories and disturbance' to 'Fuzzy scheduler').
pub static VARIABLES: &[Variable] = &[
    Variable::integer_parameter(vr::LAW, "law", Law::Collocated.code(), "Control law: 0 collocated TSMC on the hub (the default, for which the Lyapunov decrease holds), 1 the paper's two-channel law on (theta, q[1]), of which only the hub torque can be applied, 2 the tip-rate law (s gains a tip-rate term that damps the elastic modes; robust gain over the uncertainty box; reaching term limited for the communication step)")
        .with_range(0.0, 2.0),
    Variable::boolean_parameter(vr::FUZZY, "fuzzy", true, "Schedule p and r with the Mamdani fuzzy system of the paper (inputs sat(e / E1) and sat(w_tip / E2), 25 rules; p in [0.54, 0.96], r = 2p - 1); false uses p_fixed and r_fixed"),
    Variable::real_parameter(vr::P_FIXED, "p_fixed", 0.75, None, "Exponent p of the sliding variable when fuzzy is false, in (0.5, 1]"),
    Variable::real_parameter(vr::R_FIXED, "r_fixed", 0.5, None, "Exponent r of the reaching law when fuzzy is false, in (0, 1]"),
    Variable::real_parameter(vr::LAMBDA, "lambda", 10.0, None, "Sliding-surface gain lambda (paper law: Lambda_11)"),
    Variable::real_parameter(vr::K, "k", 10.0, None, "Reaching-law gain k (paper law: K_gain_11)"),
    Variable::real_parameter(vr::K_B, "k_b", 3.0, RAD_S2, "Boundary-layer robust gain k_b (0 turns the term off)"),
    Variable::real_parameter(vr::PHI_B, "phi_b", 1e-3, RAD_S, "Boundary-layer width phi_b"),
    Variable::real_parameter(vr::EPS_E, "eps_e", 1e-4, RAD, "Regularisation band eps of S_p(e)"),
    Variable::real_parameter(vr::EPS_S, "eps_s", 1e-3, RAD_S, "Regularisation band eps of S_r(s); |s| <= eps_s counts as reached"),
    Variable::real_parameter(vr::TAU_P, "tau_p", 0.02, S, "Time constant of the filter on the scheduled p"),
    Variable::real_parameter(vr::E1, "E1", 0.01, RAD, "Scale of the fuzzy input sat(e / E1)"),
    Variable::real_parameter(vr::E2, "E2", 1e-4, M, "Scale of the fuzzy input sat(w_tip / E2)"),
    Variable::real_parameter(vr::LAMBDA2, "lambda2", 10.0, None, "Paper law: Lambda_22 of the flexible channel"),
    Variable::real_parameter(vr::K2, "k2", 10.0, None, "Paper law: K_gain_22 of the flexible channel"),
    Variable::real_parameter(vr::RHO_XI, "rho_xi", 25963.0, None, "Paper law: bound rho_xi of the robust term xi = -rho_xi Y_r^T s / |Y_r^T s| with Y_r the regressor of the paper's law (default: the paper's value; 0 turns the term off)"),
    Variable::integer_parameter(vr::NOMINAL_N_MODES, "nominal.n_modes", 1, "Nominal model: number of assumed modes N (1..4)")
        .with_range(1.0, 4.0),
    Variable::real_parameter(vr::NOMINAL_RHO, "nominal.rho", 0.7597, Some("kg/m"), "Nominal model: linear density of the link"),
    Variable::real_parameter(vr::NOMINAL_LENGTH, "nominal.L", 0.22, M, "Nominal model: length of the link"),
    Variable::real_parameter(vr::NOMINAL_EI, "nominal.EI", 2.69, Some("N.m2"), "Nominal model: bending stiffness"),
    Variable::real_parameter(vr::NOMINAL_IZ, "nominal.Iz", 0.0007424, KG_M2, "Nominal model: hub inertia"),
    Variable::real_parameter(vr::NOMINAL_M_P, "nominal.m_p", 0.0, KG, "Nominal model: tip payload mass"),
    Variable::real_parameter(vr::NOMINAL_J_P, "nominal.J_p", 0.0, KG_M2, "Nominal model: tip payload rotary inertia"),
    Variable::real_parameter(vr::NOMINAL_BETA_S, "nominal.beta_s", 0.0, S, "Nominal model: stiffness-proportional damping"),
    Variable::integer_parameter(vr::TRAJECTORY, "trajectory", trajectory_code::BUMP, "Reference: 0 bump theta_d = A 64 tau^3 (1 - tau)^3 with tau = (t - t0)/T in (0, 1), else 0; 1 windowed sine theta_d = A S5((t - t0)/Tw) sin(2 pi f (t - t0)) for t > t0 with S5(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1]; 2 the inputs theta_d_in, theta_d_dot_in, theta_d_ddot_in")
        .with_range(0.0, 2.0),
    Variable::real_parameter(vr::BUMP_AMPLITUDE, "bump.amplitude", 0.15, RAD, "Bump amplitude A"),
    Variable::real_parameter(vr::BUMP_START, "bump.start", 1.0, S, "Bump start time t0"),
    Variable::real_parameter(vr::BUMP_DURATION, "bump.duration", 5.0, S, "Bump duration T"),
    Variable::real_parameter(vr::SINE_AMPLITUDE, "sine.amplitude", 0.032, RAD, "Sine amplitude A"),
    Variable::real_parameter(vr::SINE_FREQUENCY, "sine.frequency", 0.2, Some("Hz"), "Sine frequency f"),
    Variable::real_parameter(vr::SINE_START, "sine.start", 1.0, S, "Sine start time t0"),
    Variable::real_parameter(vr::SINE_WINDOW, "sine.window", 2.5, S, "Length Tw of the S5 fade-in window of the sine"),
    Variable::real_parameter(vr::GAMMA, "gamma", 2.0, Some("rad/m"), "Tip-rate law: gain gamma of the tip-rate term of s = e_dot + lambda S_p(e) + gamma w_dot, with w_dot the sum of the measured modal rates of the nominal model's modes (tip-normalised modes: the tip rate); on the sliding surface it damps the elastic modes. 1 - gamma G must stay > 0 over the uncertainty box (G: tip coupling)"),
    Variable::real_parameter(vr::REACHING_FRACTION, "reaching_fraction", 0.5, None, "Tip-rate law: fraction beta in (0, 1) of |s| that one held step may remove; the reaching term is limited to beta |s| / h for the communication step h"),
    Variable::real_parameter(vr::UNCERTAINTY_LENGTH, "uncertainty.length", 0.1, None, "Tip-rate law: relative error of the link length the robust gain covers, L in [L_nominal (1 - x), L_nominal (1 + x)]"),
    Variable::real_parameter(vr::UNCERTAINTY_PAYLOAD, "uncertainty.payload", 0.1, None, "Tip-rate law: largest tip payload the robust gain covers, as a fraction of the link's mass rho L, added to the nominal m_p"),
    Variable::real_parameter(vr::UNCERTAINTY_STIFFNESS, "uncertainty.stiffness", 0.2, None, "Tip-rate law: relative error of the bending stiffness EI the robust gain covers"),
    Variable::real_parameter(vr::UNCERTAINTY_DAMPING, "uncertainty.damping", 1e-3, S, "Tip-rate law: largest stiffness-proportional damping beta_s the robust gain covers, added to the nominal beta_s"),
    Variable::real_input(vr::THETA, "theta", 0.0, RAD, "Measured hub angle (the plant at tc + h when DoStep(tc, h) is called)"),
    Variable::real_input(vr::THETA_DOT, "theta_dot", 0.0, RAD_S, "Measured hub angular velocity"),
    Variable::real_input(vr::Q, "q[1]", 0.0, M, "Measured modal coordinate of mode 1"),
    Variable::real_input(vr::Q + 1, "q[2]", 0.0, M, "Measured modal coordinate of mode 2"),
    Variable::real_input(vr::Q + 2, "q[3]", 0.0, M, "Measured modal coordinate of mode 3"),
    Variable::real_input(vr::Q + 3, "q[4]", 0.0, M, "Measured modal coordinate of mode 4"),
    Variable::real_input(vr::Q_DOT, "q_dot[1]", 0.0, M_S, "Measured rate of mode 1"),
    Variable::real_input(vr::Q_DOT + 1, "q_dot[2]", 0.0, M_S, "Measured rate of mode 2"),
    Variable::real_input(vr::Q_DOT + 2, "q_dot[3]", 0.0, M_S, "Measured rate of mode 3"),
    Variable::real_input(vr::Q_DOT + 3, "q_dot[4]", 0.0, M_S, "Measured rate of mode 4"),
    Variable::real_input(vr::W_TIP, "w_tip", 0.0, M, "Measured tip deflection (second input of the fuzzy scheduler)"),
    Variable::real_input(vr::THETA_D_IN, "theta_d_in", 0.0, RAD, "External reference angle (trajectory = 2)"),
    Variable::real_input(vr::THETA_D_DOT_IN, "theta_d_dot_in", 0.0, RAD_S, "External reference rate (trajectory = 2)"),
    Variable::real_input(vr::THETA_D_DDOT_IN, "theta_d_ddot_in", 0.0, RAD_S2, "External reference acceleration (trajectory = 2)"),
    output(vr::U, "u", Some("N.m"), "Hub torque for tc + h, computed in DoStep(tc, h) from the inputs set before the call: hold it over the next step (Gauss-Seidel plant-then-controller: no delay; Jacobi: one step of delay)"),
    output(vr::THETA_D, "theta_d", RAD, "Reference angle at the last sample"),
    output(vr::THETA_D_DOT, "theta_d_dot", RAD_S, "Reference rate at the last sample"),
    output(vr::THETA_D_DDOT, "theta_d_ddot", RAD_S2, "Reference acceleration at the last sample"),
    output(vr::E, "e", RAD, "Tracking error theta - theta_d"),
    output(vr::E_DOT, "e_dot", RAD_S, "Rate of the tracking error"),
    output(vr::S, "s", RAD_S, "Sliding variable s = e_dot + lambda S_p(e) (paper law: first channel)"),
    output(vr::V, "V", None, "Lyapunov function: s^2/2 (collocated), s^T M_hat s / 2 (paper law)"),
    output(vr::P, "p", None, "Exponent p in s (the filtered scheduled value)"),
    output(vr::R, "r", None, "Exponent r of the reaching law"),
    output(vr::ALPHA, "alpha", None, "alpha of the finite-time inequality dV/dt <= -alpha V^n for the current r, with the controller's nominal model (c = 1)"),
    output(vr::N, "n", None, "n = (1 + r)/2 of the finite-time inequality"),
    output(vr::M_HAT, "m_hat", KG_M2, "Nominal effective inertia m_hat of the reduced dynamics"),
    output(vr::S2, "s2", M_S, "Paper law: sliding variable of the flexible channel (0 for the collocated law)"),
    output(vr::TAU2_UNAPPLIED, "tau2_unapplied", Some("N"), "Paper law: the torque tau_2 the law asks of the unactuated flexible coordinate (not applied)"),
    output(vr::P_FUZZY, "p_fuzzy", None, "The scheduled p before the filter (p_fixed when fuzzy is false)"),
    output(vr::BAND, "band", RAD_S, "The band outside which V is claimed to decrease at every sample: max(eps_s, phi_b) for laws 0 and 1; for the tip-rate law the quasi-sliding band max(eps_s, phi_b, 2 h k_robust / beta, (2 h k / beta)^(1/(1-r))) for the communication step h"),
    output(vr::K_ROBUST, "k_robust", RAD_S2, "Robust reaching gain in use: k_b for laws 0 and 1; for the tip-rate law k_b plus the bound on the model error over the uncertainty box at the measured state, divided by the smallest input-gain ratio c_min"),
];

//! The variable table of the FuzzyTSMC FMU: the single source of truth for
//! `modelDescription/FuzzyTSMC.xml` (generated from it), and the source of the value references, the Get/Set switch and the
//! serialized variables of [`crate::controller::ControllerFmu`]: one declaration per variable (see
//! [`fmi2_export::fmu_variables!`]).

use crate::controller::ControllerFmu;
use tsmc_control::Law;

/// Codes of the `trajectory` parameter.
pub mod trajectory_code {
    /// The bump `theta_d = A 64 tau^3 (1 - tau)^3`, `tau = (t - t0) / T` in (0, 1), else 0, in
    /// rad (docs/model.md, section 'Bump').
    pub const BUMP: i32 = 0;
    /// The windowed sine `theta_d = A S5((t - t0) / Tw) sin(2 pi f (t - t0))` for `t > t0`, in
    /// rad (docs/model.md, section 'Windowed sine').
    pub const SINE: i32 = 1;
    /// The reference from the inputs `theta_d_in` (rad), `theta_d_dot_in` (rad/s) and
    /// `theta_d_ddot_in` (rad/s^2).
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

// Every variable of the FuzzyTSMC FMU, in value-reference order (docs/model.md, sections
// 'Trajectories and disturbance' to 'Fuzzy scheduler').
fmi2_export::fmu_variables! {
    model: ControllerFmu;
    LAW = 0: integer_parameter("law", Law::Collocated.code(), "Control law: 0 collocated TSMC on the hub (the default, for which the Lyapunov decrease holds), 1 the paper's two-channel law on (theta, q[1]), of which only the hub torque can be applied, 2 the tip-rate law (s gains a tip-rate term that damps the elastic modes; robust gain over the uncertainty box; reaching term limited for the communication step)").with_range(0.0, 2.0)
        => stored(codes.law);
    FUZZY = 1: boolean_parameter("fuzzy", true, "Schedule p and r with the Mamdani fuzzy system of the paper (inputs sat(e / E1) and sat(w_tip / E2), 25 rules; p in [0.54, 0.96], r = 2p - 1); false uses p_fixed and r_fixed")
        => stored(parameters.fuzzy);
    P_FIXED = 2: real_parameter("p_fixed", 0.75, None, "Exponent p of the sliding variable when fuzzy is false, in (0.5, 1]")
        => stored(parameters.p_fixed);
    R_FIXED = 3: real_parameter("r_fixed", 0.5, None, "Exponent r of the reaching law when fuzzy is false, in (0, 1]")
        => stored(parameters.r_fixed);
    LAMBDA = 4: real_parameter("lambda", 10.0, None, "Sliding-surface gain lambda (paper law: Lambda_11)")
        => stored(parameters.lambda);
    K = 5: real_parameter("k", 10.0, None, "Reaching-law gain k (paper law: K_gain_11)")
        => stored(parameters.k);
    K_B = 6: real_parameter("k_b", 3.0, RAD_S2, "Boundary-layer robust gain k_b (0 turns the term off)")
        => stored(parameters.k_b);
    PHI_B = 7: real_parameter("phi_b", 1e-3, RAD_S, "Boundary-layer width phi_b")
        => stored(parameters.phi_b);
    EPS_E = 8: real_parameter("eps_e", 1e-4, RAD, "Regularisation band eps of S_p(e)")
        => stored(parameters.eps_e);
    EPS_S = 9: real_parameter("eps_s", 1e-3, RAD_S, "Regularisation band eps of S_r(s); |s| <= eps_s counts as reached")
        => stored(parameters.eps_s);
    TAU_P = 10: real_parameter("tau_p", 0.02, S, "Time constant of the filter on the scheduled p")
        => stored(parameters.tau_p);
    E1 = 11: real_parameter("E1", 0.01, RAD, "Scale of the fuzzy input sat(e / E1)")
        => stored(parameters.e1);
    E2 = 12: real_parameter("E2", 1e-4, M, "Scale of the fuzzy input sat(w_tip / E2)")
        => stored(parameters.e2);
    LAMBDA2 = 13: real_parameter("lambda2", 10.0, None, "Paper law: Lambda_22 of the flexible channel")
        => stored(parameters.lambda2);
    K2 = 14: real_parameter("k2", 10.0, None, "Paper law: K_gain_22 of the flexible channel")
        => stored(parameters.k2);
    RHO_XI = 15: real_parameter("rho_xi", 25963.0, None, "Paper law: bound rho_xi of the robust term xi = -rho_xi Y_r^T s / |Y_r^T s| with Y_r the regressor of the paper's law (default: the paper's value; 0 turns the term off)")
        => stored(parameters.rho_xi);
    NOMINAL_N_MODES = 16: integer_parameter("nominal.n_modes", 1, "Nominal model: number of assumed modes N (1..4)").with_range(1.0, 4.0)
        => stored(codes.nominal_n_modes);
    NOMINAL_RHO = 17: real_parameter("nominal.rho", 0.7597, Some("kg/m"), "Nominal model: linear density of the link")
        => stored(parameters.nominal.rho);
    NOMINAL_LENGTH = 18: real_parameter("nominal.L", 0.22, M, "Nominal model: length of the link")
        => stored(parameters.nominal.length);
    NOMINAL_EI = 19: real_parameter("nominal.EI", 2.69, Some("N.m2"), "Nominal model: bending stiffness")
        => stored(parameters.nominal.ei);
    NOMINAL_IZ = 20: real_parameter("nominal.Iz", 0.0007424, KG_M2, "Nominal model: hub inertia")
        => stored(parameters.nominal.iz);
    NOMINAL_M_P = 21: real_parameter("nominal.m_p", 0.0, KG, "Nominal model: tip payload mass")
        => stored(parameters.nominal.m_p);
    NOMINAL_J_P = 22: real_parameter("nominal.J_p", 0.0, KG_M2, "Nominal model: tip payload rotary inertia")
        => stored(parameters.nominal.j_p);
    NOMINAL_BETA_S = 23: real_parameter("nominal.beta_s", 0.0, S, "Nominal model: stiffness-proportional damping")
        => stored(parameters.nominal.beta_s);
    TRAJECTORY = 24: integer_parameter("trajectory", trajectory_code::BUMP, "Reference: 0 bump theta_d = A 64 tau^3 (1 - tau)^3 with tau = (t - t0)/T in (0, 1), else 0; 1 windowed sine theta_d = A S5((t - t0)/Tw) sin(2 pi f (t - t0)) for t > t0 with S5(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1]; 2 the inputs theta_d_in, theta_d_dot_in, theta_d_ddot_in").with_range(0.0, 2.0)
        => stored(codes.trajectory);
    BUMP_AMPLITUDE = 25: real_parameter("bump.amplitude", 0.15, RAD, "Bump amplitude A")
        => stored(parameters.bump.amplitude);
    BUMP_START = 26: real_parameter("bump.start", 1.0, S, "Bump start time t0")
        => stored(parameters.bump.start);
    BUMP_DURATION = 27: real_parameter("bump.duration", 5.0, S, "Bump duration T")
        => stored(parameters.bump.duration);
    SINE_AMPLITUDE = 28: real_parameter("sine.amplitude", 0.032, RAD, "Sine amplitude A")
        => stored(parameters.sine.amplitude);
    SINE_FREQUENCY = 29: real_parameter("sine.frequency", 0.2, Some("Hz"), "Sine frequency f")
        => stored(parameters.sine.frequency);
    SINE_START = 30: real_parameter("sine.start", 1.0, S, "Sine start time t0")
        => stored(parameters.sine.start);
    SINE_WINDOW = 31: real_parameter("sine.window", 2.5, S, "Length Tw of the S5 fade-in window of the sine")
        => stored(parameters.sine.window);
    GAMMA = 32: real_parameter("gamma", 2.0, Some("rad/m"), "Tip-rate law: gain gamma of the tip-rate term of s = e_dot + lambda S_p(e) + gamma w_dot, with w_dot the sum of the measured modal rates of the nominal model's modes (tip-normalised modes: the tip rate); on the sliding surface it damps the elastic modes. 1 - gamma G must stay > 0 over the uncertainty box (G: tip coupling)")
        => stored(parameters.gamma);
    REACHING_FRACTION = 33: real_parameter("reaching_fraction", 0.5, None, "Tip-rate law: fraction beta in (0, 1) of |s| that one held step may remove; the reaching term is limited to beta |s| / h for the communication step h")
        => stored(parameters.reaching_fraction);
    UNCERTAINTY_LENGTH = 34: real_parameter("uncertainty.length", 0.1, None, "Tip-rate law: relative error of the link length the robust gain covers, L in [L_nominal (1 - x), L_nominal (1 + x)]")
        => stored(parameters.uncertainty.length);
    UNCERTAINTY_PAYLOAD = 35: real_parameter("uncertainty.payload", 0.1, None, "Tip-rate law: largest tip payload the robust gain covers, as a fraction of the link's mass rho L, added to the nominal m_p")
        => stored(parameters.uncertainty.payload);
    UNCERTAINTY_STIFFNESS = 36: real_parameter("uncertainty.stiffness", 0.2, None, "Tip-rate law: relative error of the bending stiffness EI the robust gain covers")
        => stored(parameters.uncertainty.stiffness);
    UNCERTAINTY_DAMPING = 37: real_parameter("uncertainty.damping", 1e-3, S, "Tip-rate law: largest stiffness-proportional damping beta_s the robust gain covers, added to the nominal beta_s")
        => stored(parameters.uncertainty.damping);
    THETA = 100: real_input("theta", 0.0, RAD, "Measured hub angle (the plant at tc + h when DoStep(tc, h) is called)")
        => stored(measurement.theta);
    THETA_DOT = 101: real_input("theta_dot", 0.0, RAD_S, "Measured hub angular velocity")
        => stored(measurement.theta_dot);
    Q_1 = 102: real_input("q[1]", 0.0, M, "Measured modal coordinate of mode 1")
        => stored(measurement.q[0]);
    Q_2 = 103: real_input("q[2]", 0.0, M, "Measured modal coordinate of mode 2")
        => stored(measurement.q[1]);
    Q_3 = 104: real_input("q[3]", 0.0, M, "Measured modal coordinate of mode 3")
        => stored(measurement.q[2]);
    Q_4 = 105: real_input("q[4]", 0.0, M, "Measured modal coordinate of mode 4")
        => stored(measurement.q[3]);
    Q_DOT_1 = 106: real_input("q_dot[1]", 0.0, M_S, "Measured rate of mode 1")
        => stored(measurement.q_dot[0]);
    Q_DOT_2 = 107: real_input("q_dot[2]", 0.0, M_S, "Measured rate of mode 2")
        => stored(measurement.q_dot[1]);
    Q_DOT_3 = 108: real_input("q_dot[3]", 0.0, M_S, "Measured rate of mode 3")
        => stored(measurement.q_dot[2]);
    Q_DOT_4 = 109: real_input("q_dot[4]", 0.0, M_S, "Measured rate of mode 4")
        => stored(measurement.q_dot[3]);
    W_TIP = 110: real_input("w_tip", 0.0, M, "Measured tip deflection (second input of the fuzzy scheduler)")
        => stored(measurement.w_tip);
    THETA_D_IN = 111: real_input("theta_d_in", 0.0, RAD, "External reference angle (trajectory = 2)")
        => stored(external.theta_d);
    THETA_D_DOT_IN = 112: real_input("theta_d_dot_in", 0.0, RAD_S, "External reference rate (trajectory = 2)")
        => stored(external.theta_d_dot);
    THETA_D_DDOT_IN = 113: real_input("theta_d_ddot_in", 0.0, RAD_S2, "External reference acceleration (trajectory = 2)")
        => stored(external.theta_d_ddot);
    U = 200: real_output("u", Some("N.m"), "Hub torque for tc + h, computed in DoStep(tc, h) from the inputs set before the call: hold it over the next step (Gauss-Seidel plant-then-controller: no delay; Jacobi: one step of delay)").initially_depends_on(KNOWNS)
        => read(observed.u);
    THETA_D = 201: real_output("theta_d", RAD, "Reference angle at the last sample").initially_depends_on(KNOWNS)
        => read(observed.theta_d);
    THETA_D_DOT = 202: real_output("theta_d_dot", RAD_S, "Reference rate at the last sample").initially_depends_on(KNOWNS)
        => read(observed.theta_d_dot);
    THETA_D_DDOT = 203: real_output("theta_d_ddot", RAD_S2, "Reference acceleration at the last sample").initially_depends_on(KNOWNS)
        => read(observed.theta_d_ddot);
    E = 204: real_output("e", RAD, "Tracking error theta - theta_d").initially_depends_on(KNOWNS)
        => read(observed.e);
    E_DOT = 205: real_output("e_dot", RAD_S, "Rate of the tracking error").initially_depends_on(KNOWNS)
        => computed(|c| c.output(|o| o.e_dot));
    S = 206: real_output("s", RAD_S, "Sliding variable s = e_dot + lambda S_p(e) (paper law: first channel)").initially_depends_on(KNOWNS)
        => read(observed.s);
    V = 207: real_output("V", None, "Lyapunov function: s^2/2 (collocated), s^T M_hat s / 2 (paper law)").initially_depends_on(KNOWNS)
        => read(observed.v);
    P = 208: real_output("p", None, "Exponent p in s (the filtered scheduled value)").initially_depends_on(KNOWNS)
        => read(observed.p);
    R = 209: real_output("r", None, "Exponent r of the reaching law").initially_depends_on(KNOWNS)
        => read(observed.r);
    ALPHA = 210: real_output("alpha", None, "alpha of the finite-time inequality dV/dt <= -alpha V^n for the current r, with the controller's nominal model (c = 1)").initially_depends_on(KNOWNS)
        => computed(|c| c.output(|o| o.alpha));
    N = 211: real_output("n", None, "n = (1 + r)/2 of the finite-time inequality").initially_depends_on(KNOWNS)
        => computed(|c| c.output(|o| o.n));
    M_HAT = 212: real_output("m_hat", KG_M2, "Nominal effective inertia m_hat of the reduced dynamics").initially_depends_on(KNOWNS)
        => read(observed.m_hat);
    S2 = 213: real_output("s2", M_S, "Paper law: sliding variable of the flexible channel (0 for the collocated law)").initially_depends_on(KNOWNS)
        => read(observed.s2);
    TAU2_UNAPPLIED = 214: real_output("tau2_unapplied", Some("N"), "Paper law: the torque tau_2 the law asks of the unactuated flexible coordinate (not applied)").initially_depends_on(KNOWNS)
        => read(observed.tau2_unapplied);
    P_FUZZY = 215: real_output("p_fuzzy", None, "The scheduled p before the filter (p_fixed when fuzzy is false)").initially_depends_on(KNOWNS)
        => computed(|c| c.output(|o| o.p_scheduled));
    BAND = 216: real_output("band", RAD_S, "The band outside which V is claimed to decrease at every sample: max(eps_s, phi_b) for laws 0 and 1; for the tip-rate law the quasi-sliding band max(eps_s, phi_b, 2 h k_robust / beta, (2 h k / beta)^(1/(1-r))) for the communication step h").initially_depends_on(KNOWNS)
        => read(observed.band);
    K_ROBUST = 217: real_output("k_robust", RAD_S2, "Robust reaching gain in use: k_b for laws 0 and 1; for the tip-rate law k_b plus the bound on the model error over the uncertainty box at the measured state, divided by the smallest input-gain ratio c_min").initially_depends_on(KNOWNS)
        => computed(|c| c.output(|o| o.k_robust));

}

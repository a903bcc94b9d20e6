//! The variable table of the FlexibleLink FMU: the single source of truth for
//! `modelDescription/FlexibleLink.xml` (generated from it) and for the value references that
//! [`crate::plant::PlantFmu`] serves.

use fmi2_export::definition::{ValueReference, Variable};

/// Value references, one constant per variable (all base types share one numbering).
pub mod vr {
    use super::ValueReference;

    pub const N_MODES: ValueReference = 0;
    pub const RHO: ValueReference = 1;
    pub const LENGTH: ValueReference = 2;
    pub const EI: ValueReference = 3;
    pub const IZ: ValueReference = 4;
    pub const M_P: ValueReference = 5;
    pub const J_P: ValueReference = 6;
    pub const BETA_S: ValueReference = 7;
    pub const THETA_START: ValueReference = 8;
    pub const THETA_DOT_START: ValueReference = 9;
    /// `q_start[1]`; `q_start[i]` is `Q_START + i - 1`.
    pub const Q_START: ValueReference = 10;
    pub const DISTURBANCE: ValueReference = 14;
    pub const DISTURBANCE_AMPLITUDE: ValueReference = 15;
    pub const INTEGRATOR: ValueReference = 16;
    pub const MAX_SUBSTEP: ValueReference = 17;

    pub const U: ValueReference = 100;
    pub const TAU_D: ValueReference = 101;

    pub const THETA: ValueReference = 200;
    pub const THETA_DOT: ValueReference = 201;
    /// `q[1]`; `q[i]` is `Q + i - 1`.
    pub const Q: ValueReference = 202;
    /// `q_dot[1]`; `q_dot[i]` is `Q_DOT + i - 1`.
    pub const Q_DOT: ValueReference = 206;
    pub const W_TIP: ValueReference = 210;
    pub const W_TIP_DOT: ValueReference = 211;
    pub const X_TIP: ValueReference = 212;
    pub const Y_TIP: ValueReference = 213;
    pub const ENERGY: ValueReference = 214;
    pub const MOMENTUM: ValueReference = 215;
    pub const M_EFF: ValueReference = 216;
    pub const TAU_D_TOTAL: ValueReference = 217;
    pub const M_THETA_THETA: ValueReference = 218;
    pub const M_THETA_Q1: ValueReference = 219;
    pub const M_Q1_Q1: ValueReference = 220;
    pub const ELASTIC_ENERGY: ValueReference = 221;
    pub const OMEGA_1: ValueReference = 222;
    pub const TIP_COUPLING: ValueReference = 223;

    /// `der(theta)`; the state derivatives follow in the order of the state vector
    /// `theta, theta_dot, q[1..4], q_dot[1..4]`.
    pub const DER_THETA: ValueReference = 230;
    pub const DER_THETA_DOT: ValueReference = 231;
    /// `der(q[1])`; `der(q[i])` is `DER_Q + i - 1`.
    pub const DER_Q: ValueReference = 232;
    /// `der(q_dot[1])`; `der(q_dot[i])` is `DER_Q_DOT + i - 1`.
    pub const DER_Q_DOT: ValueReference = 236;
}

/// The continuous states on which the accelerations depend: `theta_dot`, `q[1..4]`,
/// `q_dot[1..4]` (not `theta`: the arm rotates in the horizontal plane).
const MOTION: &[ValueReference] = &[
    vr::THETA_DOT,
    vr::Q,
    vr::Q + 1,
    vr::Q + 2,
    vr::Q + 3,
    vr::Q_DOT,
    vr::Q_DOT + 1,
    vr::Q_DOT + 2,
    vr::Q_DOT + 3,
];
/// The accelerations `thdd`, `qdd` depend on the motion and the hub torque `u + tau_d`.
const ACCELERATION: &[ValueReference] = &[
    vr::U,
    vr::TAU_D,
    vr::THETA_DOT,
    vr::Q,
    vr::Q + 1,
    vr::Q + 2,
    vr::Q + 3,
    vr::Q_DOT,
    vr::Q_DOT + 1,
    vr::Q_DOT + 2,
    vr::Q_DOT + 3,
];
const MODES: &[ValueReference] = &[vr::Q, vr::Q + 1, vr::Q + 2, vr::Q + 3];
const MODE_RATES: &[ValueReference] = &[vr::Q_DOT, vr::Q_DOT + 1, vr::Q_DOT + 2, vr::Q_DOT + 3];
const ANGLE_AND_MODES: &[ValueReference] = &[vr::THETA, vr::Q, vr::Q + 1, vr::Q + 2, vr::Q + 3];
const ELASTIC: &[ValueReference] = &[
    vr::Q,
    vr::Q + 1,
    vr::Q + 2,
    vr::Q + 3,
    vr::Q_DOT,
    vr::Q_DOT + 1,
    vr::Q_DOT + 2,
    vr::Q_DOT + 3,
];

/// Nominal magnitudes of the continuous states (what `fmi2GetNominalsOfContinuousStates`
/// reports, and what an importer scales its absolute tolerances with): hub angle and rate of
/// the scenarios, tip deflections of 1e-5 m and their rates at the first natural frequency.
const THETA_NOMINAL: f64 = 0.1;
const THETA_DOT_NOMINAL: f64 = 0.1;
const Q_NOMINAL: f64 = 1e-5;
const Q_DOT_NOMINAL: f64 = 1e-3;

/// Integrator codes of the `integrator` parameter.
pub mod integrator_code {
    pub const RK4: i32 = 0;
    pub const RK6: i32 = 1;
}

const RAD: Option<&str> = Some("rad");
const RAD_S: Option<&str> = Some("rad/s");
const M: Option<&str> = Some("m");
const M_S: Option<&str> = Some("m/s");
const NM: Option<&str> = Some("N.m");
const KG: Option<&str> = Some("kg");
const KG_M2: Option<&str> = Some("kg.m2");
const S: Option<&str> = Some("s");

/// Every variable of the FlexibleLink FMU, in value-reference order (docs/model.md, section 'Plant').
pub static VARIABLES: &[Variable] = &[
    Variable::integer_parameter(vr::N_MODES, "n_modes", 1, "Number of assumed clamped-free modes N (1..4)")
        .with_range(1.0, 4.0),
    Variable::real_parameter(vr::RHO, "rho", 0.7597, Some("kg/m"), "Linear density of the link"),
    Variable::real_parameter(vr::LENGTH, "L", 0.22, M, "Length of the link"),
    Variable::real_parameter(vr::EI, "EI", 2.69, Some("N.m2"), "Bending stiffness of the link"),
    Variable::real_parameter(vr::IZ, "Iz", 0.0007424, KG_M2, "Moment of inertia of the hub"),
    Variable::real_parameter(vr::M_P, "m_p", 0.0, KG, "Tip payload mass"),
    Variable::real_parameter(vr::J_P, "J_p", 0.0, KG_M2, "Tip payload rotary inertia"),
    Variable::real_parameter(vr::BETA_S, "beta_s", 0.0, S, "Stiffness-proportional damping coefficient (Cs = beta_s K)"),
    Variable::real_parameter(vr::THETA_START, "theta_start", 0.01, RAD, "Initial hub angle"),
    Variable::real_parameter(vr::THETA_DOT_START, "theta_dot_start", 0.0, RAD_S, "Initial hub angular velocity"),
    Variable::real_parameter(vr::Q_START, "q_start[1]", 0.0, M, "Initial modal coordinate of mode 1 (tip-normalised)"),
    Variable::real_parameter(vr::Q_START + 1, "q_start[2]", 0.0, M, "Initial modal coordinate of mode 2 (tip-normalised)"),
    Variable::real_parameter(vr::Q_START + 2, "q_start[3]", 0.0, M, "Initial modal coordinate of mode 3 (tip-normalised)"),
    Variable::real_parameter(vr::Q_START + 3, "q_start[4]", 0.0, M, "Initial modal coordinate of mode 4 (tip-normalised)"),
    Variable::integer_parameter(vr::DISTURBANCE, "disturbance", 0, "0: no built-in disturbance; 1: the hub torque d0 S5((t - 2)/0.5) (1 - S5((t - 8)/0.5)) (0.5 + sin(2 pi (t - 2))), with S5(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1] (0 below, 1 above), is added to tau_d and evaluated at every integrator stage")
        .with_range(0.0, 1.0),
    Variable::real_parameter(vr::DISTURBANCE_AMPLITUDE, "d0", 1e-3, NM, "Amplitude d0 of the built-in disturbance profile"),
    Variable::integer_parameter(vr::INTEGRATOR, "integrator", integrator_code::RK6, "Internal integrator: 0 classical RK4, 1 Butcher's 6th-order RK")
        .with_range(0.0, 1.0),
    Variable::real_parameter(vr::MAX_SUBSTEP, "max_substep", 0.0, S, "Largest internal substep; each DoStep takes ceil(h / max_substep) equal substeps ending exactly at tc + h. 0 (default): the least work within 1e-9 for n_modes with RK6 (1e-4 s for N = 1, 5e-5 s for N = 2, 2e-5 s for N = 3, 4)"),
    Variable::real_input(vr::U, "u", 0.0, NM, "Hub torque, held constant over each communication step"),
    Variable::real_input(vr::TAU_D, "tau_d", 0.0, NM, "External disturbance torque at the hub, held constant over each communication step"),
    Variable::real_output(vr::THETA, "theta", RAD, "Hub angle (a continuous state)").output_depends_on(&[vr::THETA]).with_nominal(THETA_NOMINAL),
    Variable::real_output(vr::THETA_DOT, "theta_dot", RAD_S, "Hub angular velocity (a continuous state)").output_depends_on(&[vr::THETA_DOT]).with_nominal(THETA_DOT_NOMINAL),
    Variable::real_output(vr::Q, "q[1]", M, "Modal coordinate of mode 1 (tip-normalised: the tip deflection for N = 1); a continuous state").output_depends_on(&[vr::Q]).with_nominal(Q_NOMINAL),
    Variable::real_output(vr::Q + 1, "q[2]", M, "Modal coordinate of mode 2 (0 when n_modes < 2); a continuous state").output_depends_on(&[vr::Q + 1]).with_nominal(Q_NOMINAL),
    Variable::real_output(vr::Q + 2, "q[3]", M, "Modal coordinate of mode 3 (0 when n_modes < 3); a continuous state").output_depends_on(&[vr::Q + 2]).with_nominal(Q_NOMINAL),
    Variable::real_output(vr::Q + 3, "q[4]", M, "Modal coordinate of mode 4 (0 when n_modes < 4); a continuous state").output_depends_on(&[vr::Q + 3]).with_nominal(Q_NOMINAL),
    Variable::real_output(vr::Q_DOT, "q_dot[1]", M_S, "Rate of the modal coordinate of mode 1; a continuous state").output_depends_on(&[vr::Q_DOT]).with_nominal(Q_DOT_NOMINAL),
    Variable::real_output(vr::Q_DOT + 1, "q_dot[2]", M_S, "Rate of the modal coordinate of mode 2; a continuous state").output_depends_on(&[vr::Q_DOT + 1]).with_nominal(Q_DOT_NOMINAL),
    Variable::real_output(vr::Q_DOT + 2, "q_dot[3]", M_S, "Rate of the modal coordinate of mode 3; a continuous state").output_depends_on(&[vr::Q_DOT + 2]).with_nominal(Q_DOT_NOMINAL),
    Variable::real_output(vr::Q_DOT + 3, "q_dot[4]", M_S, "Rate of the modal coordinate of mode 4; a continuous state").output_depends_on(&[vr::Q_DOT + 3]).with_nominal(Q_DOT_NOMINAL),
    Variable::real_output(vr::W_TIP, "w_tip", M, "Tip deflection phi(L)^T q").output_depends_on(MODES),
    Variable::real_output(vr::W_TIP_DOT, "w_tip_dot", M_S, "Rate of the tip deflection").output_depends_on(MODE_RATES),
    Variable::real_output(vr::X_TIP, "x_tip", M, "Tip position in the plane, x = L cos(theta) - w_tip sin(theta)").output_depends_on(ANGLE_AND_MODES),
    Variable::real_output(vr::Y_TIP, "y_tip", M, "Tip position in the plane, y = L sin(theta) + w_tip cos(theta)").output_depends_on(ANGLE_AND_MODES),
    Variable::real_output(vr::ENERGY, "energy", Some("J"), "Total mechanical energy T + U").output_depends_on(MOTION),
    Variable::real_output(vr::MOMENTUM, "momentum", Some("kg.m2/s"), "Hub angular momentum (I0 + q^T D q) theta_dot + bv^T q_dot").output_depends_on(MOTION),
    Variable::real_output(vr::M_EFF, "m_eff", KG_M2, "Effective inertia of the reduced (collocated) dynamics").output_depends_on(MODES),
    Variable::real_output(vr::TAU_D_TOTAL, "tau_d_total", NM, "Total disturbance torque applied at the end of the last step (input tau_d plus the built-in profile); in Model Exchange at the time of the last fmi2SetTime"),
    Variable::real_output(vr::M_THETA_THETA, "M_theta_theta", KG_M2, "Mass-matrix entry M[theta,theta] = I0 + q^T D q").output_depends_on(MODES),
    Variable::real_output(vr::M_THETA_Q1, "M_theta_q1", Some("kg.m"), "Mass-matrix entry M[theta,q1] = bv[1]"),
    Variable::real_output(vr::M_Q1_Q1, "M_q1q1", KG, "Mass-matrix entry M[q1,q1] = Mee[1,1]"),
    Variable::real_output(vr::ELASTIC_ENERGY, "elastic_energy", Some("J"), "Energy stored in the elastic coordinates, E_el = 1/2 q^T K q + 1/2 q_dot^T Mee q_dot (strain energy plus the kinetic energy of the modal motion in the rotating frame): 0 exactly when the link is straight and at rest relative to the hub").output_depends_on(ELASTIC),
    Variable::real_output(vr::OMEGA_1, "omega_1", Some("rad/s"), "Lowest natural frequency of the arm linearised at rest with a free hub (constant after initialization)"),
    Variable::real_output(vr::TIP_COUPLING, "tip_coupling", Some("m/rad"), "Tip coupling G = sum_i (Mee^-1 bv)_i: the tip acceleration the hub acceleration causes per rad/s2, with the sign removed (constant after initialization)"),
    Variable::state_derivative(vr::DER_THETA, "der(theta)", vr::THETA, &[vr::THETA_DOT], RAD_S, "Time derivative of the continuous state theta: theta_dot"),
    Variable::state_derivative(vr::DER_THETA_DOT, "der(theta_dot)", vr::THETA_DOT, ACCELERATION, Some("rad/s2"), "Hub angular acceleration theta_ddot = (u + tau_d - h) / m_eff (docs/model.md, section 'Reduced dynamics')"),
    Variable::state_derivative(vr::DER_Q, "der(q[1])", vr::Q, &[vr::Q_DOT], M_S, "Time derivative of the continuous state q[1]: q_dot[1] (exactly 0 while mode 1 is inactive, n_modes < 1)"),
    Variable::state_derivative(vr::DER_Q + 1, "der(q[2])", vr::Q + 1, &[vr::Q_DOT + 1], M_S, "Time derivative of the continuous state q[2]: q_dot[2] (exactly 0 while mode 2 is inactive, n_modes < 2)"),
    Variable::state_derivative(vr::DER_Q + 2, "der(q[3])", vr::Q + 2, &[vr::Q_DOT + 2], M_S, "Time derivative of the continuous state q[3]: q_dot[3] (exactly 0 while mode 3 is inactive, n_modes < 3)"),
    Variable::state_derivative(vr::DER_Q + 3, "der(q[4])", vr::Q + 3, &[vr::Q_DOT + 3], M_S, "Time derivative of the continuous state q[4]: q_dot[4] (exactly 0 while mode 4 is inactive, n_modes < 4)"),
    Variable::state_derivative(vr::DER_Q_DOT, "der(q_dot[1])", vr::Q_DOT, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[1] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[1]; exactly 0 while mode 1 is inactive"),
    Variable::state_derivative(vr::DER_Q_DOT + 1, "der(q_dot[2])", vr::Q_DOT + 1, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[2] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[2]; exactly 0 while mode 2 is inactive"),
    Variable::state_derivative(vr::DER_Q_DOT + 2, "der(q_dot[3])", vr::Q_DOT + 2, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[3] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[3]; exactly 0 while mode 3 is inactive"),
    Variable::state_derivative(vr::DER_Q_DOT + 3, "der(q_dot[4])", vr::Q_DOT + 3, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[4] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[4]; exactly 0 while mode 4 is inactive"),
];

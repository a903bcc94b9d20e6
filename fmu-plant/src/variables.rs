//! The variable table of the FlexibleLink FMU: the single source of truth for
//! `modelDescription/FlexibleLink.xml` (generated from it), and the source of the value references, the Get/Set switch and the
//! serialized variables of [`crate::plant::PlantFmu`]: one declaration per variable (see
//! [`fmi2_export::fmu_variables!`]).

use crate::plant::PlantFmu;
use flexlink_model::ArmModel;
use fmi2_export::ValueReference;

/// The continuous states on which the accelerations depend: `theta_dot`, `q[1..4]`,
/// `q_dot[1..4]` (not `theta`: the arm rotates in the horizontal plane).
const MOTION: &[ValueReference] = &[
    vr::THETA_DOT,
    vr::Q_1,
    vr::Q_2,
    vr::Q_3,
    vr::Q_4,
    vr::Q_DOT_1,
    vr::Q_DOT_2,
    vr::Q_DOT_3,
    vr::Q_DOT_4,
];
/// The accelerations `thdd`, `qdd` depend on the motion and the hub torque `u + tau_d`.
const ACCELERATION: &[ValueReference] = &[
    vr::U,
    vr::TAU_D,
    vr::THETA_DOT,
    vr::Q_1,
    vr::Q_2,
    vr::Q_3,
    vr::Q_4,
    vr::Q_DOT_1,
    vr::Q_DOT_2,
    vr::Q_DOT_3,
    vr::Q_DOT_4,
];
const MODES: &[ValueReference] = &[vr::Q_1, vr::Q_2, vr::Q_3, vr::Q_4];
const MODE_RATES: &[ValueReference] = &[vr::Q_DOT_1, vr::Q_DOT_2, vr::Q_DOT_3, vr::Q_DOT_4];
const ANGLE_AND_MODES: &[ValueReference] = &[vr::THETA, vr::Q_1, vr::Q_2, vr::Q_3, vr::Q_4];
const ELASTIC: &[ValueReference] = &[
    vr::Q_1,
    vr::Q_2,
    vr::Q_3,
    vr::Q_4,
    vr::Q_DOT_1,
    vr::Q_DOT_2,
    vr::Q_DOT_3,
    vr::Q_DOT_4,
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
    /// The classical fourth-order Runge-Kutta method (4 stages per substep).
    pub const RK4: i32 = 0;
    /// Butcher's sixth-order Runge-Kutta method (7 stages per substep), the default.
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

// Every variable of the FlexibleLink FMU, in value-reference order (docs/model.md, section 'Plant').
fmi2_export::fmu_variables! {
    model: PlantFmu;
    N_MODES = 0: integer_parameter("n_modes", 1, "Number of assumed clamped-free modes N (1..4)").with_range(1.0, 4.0)
        => stored(parameters.n_modes);
    RHO = 1: real_parameter("rho", 0.7597, Some("kg/m"), "Linear density of the link")
        => stored(parameters.arm.rho);
    LENGTH = 2: real_parameter("L", 0.22, M, "Length of the link")
        => stored(parameters.arm.length);
    EI = 3: real_parameter("EI", 2.69, Some("N.m2"), "Bending stiffness of the link")
        => stored(parameters.arm.ei);
    IZ = 4: real_parameter("Iz", 0.0007424, KG_M2, "Moment of inertia of the hub")
        => stored(parameters.arm.iz);
    M_P = 5: real_parameter("m_p", 0.0, KG, "Tip payload mass")
        => stored(parameters.arm.m_p);
    J_P = 6: real_parameter("J_p", 0.0, KG_M2, "Tip payload rotary inertia")
        => stored(parameters.arm.j_p);
    BETA_S = 7: real_parameter("beta_s", 0.0, S, "Stiffness-proportional damping coefficient (Cs = beta_s K)")
        => stored(parameters.arm.beta_s);
    THETA_START = 8: real_parameter("theta_start", 0.01, RAD, "Initial hub angle")
        => stored(parameters.theta_start);
    THETA_DOT_START = 9: real_parameter("theta_dot_start", 0.0, RAD_S, "Initial hub angular velocity")
        => stored(parameters.theta_dot_start);
    Q_START_1 = 10: real_parameter("q_start[1]", 0.0, M, "Initial modal coordinate of mode 1 (tip-normalised)")
        => stored(parameters.q_start[0]);
    Q_START_2 = 11: real_parameter("q_start[2]", 0.0, M, "Initial modal coordinate of mode 2 (tip-normalised)")
        => stored(parameters.q_start[1]);
    Q_START_3 = 12: real_parameter("q_start[3]", 0.0, M, "Initial modal coordinate of mode 3 (tip-normalised)")
        => stored(parameters.q_start[2]);
    Q_START_4 = 13: real_parameter("q_start[4]", 0.0, M, "Initial modal coordinate of mode 4 (tip-normalised)")
        => stored(parameters.q_start[3]);
    DISTURBANCE = 14: integer_parameter("disturbance", 0, "0: no built-in disturbance; 1: the hub torque d0 S5((t - 2)/0.5) (1 - S5((t - 8)/0.5)) (0.5 + sin(2 pi (t - 2))), with S5(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1] (0 below, 1 above), is added to tau_d and evaluated at every integrator stage").with_range(0.0, 1.0)
        => stored(parameters.disturbance);
    DISTURBANCE_AMPLITUDE = 15: real_parameter("d0", 1e-3, NM, "Amplitude d0 of the built-in disturbance profile")
        => stored(parameters.disturbance_amplitude);
    INTEGRATOR = 16: integer_parameter("integrator", integrator_code::RK6, "Internal integrator: 0 classical RK4, 1 Butcher's 6th-order RK").with_range(0.0, 1.0)
        => stored(parameters.integrator);
    MAX_SUBSTEP = 17: real_parameter("max_substep", 0.0, S, "Largest internal substep; each DoStep takes ceil(h / max_substep) equal substeps ending exactly at tc + h. 0 (default): the least work within 1e-9 for n_modes with RK6 (1e-4 s for N = 1, 5e-5 s for N = 2, 2e-5 s for N = 3, 4)")
        => stored(parameters.max_substep);
    U = 100: real_input("u", 0.0, NM, "Hub torque, held constant over each communication step")
        => stored(u);
    TAU_D = 101: real_input("tau_d", 0.0, NM, "External disturbance torque at the hub, held constant over each communication step")
        => stored(tau_d);
    THETA = 200: real_output("theta", RAD, "Hub angle (a continuous state)").output_depends_on(&[vr::THETA]).with_nominal(THETA_NOMINAL)
        => read(observed.state.theta);
    THETA_DOT = 201: real_output("theta_dot", RAD_S, "Hub angular velocity (a continuous state)").output_depends_on(&[vr::THETA_DOT]).with_nominal(THETA_DOT_NOMINAL)
        => read(observed.state.theta_dot);
    Q_1 = 202: real_output("q[1]", M, "Modal coordinate of mode 1 (tip-normalised: the tip deflection for N = 1); a continuous state").output_depends_on(&[vr::Q_1]).with_nominal(Q_NOMINAL)
        => read(observed.state.q[0]);
    Q_2 = 203: real_output("q[2]", M, "Modal coordinate of mode 2 (0 when n_modes < 2); a continuous state").output_depends_on(&[vr::Q_2]).with_nominal(Q_NOMINAL)
        => read(observed.state.q[1]);
    Q_3 = 204: real_output("q[3]", M, "Modal coordinate of mode 3 (0 when n_modes < 3); a continuous state").output_depends_on(&[vr::Q_3]).with_nominal(Q_NOMINAL)
        => read(observed.state.q[2]);
    Q_4 = 205: real_output("q[4]", M, "Modal coordinate of mode 4 (0 when n_modes < 4); a continuous state").output_depends_on(&[vr::Q_4]).with_nominal(Q_NOMINAL)
        => read(observed.state.q[3]);
    Q_DOT_1 = 206: real_output("q_dot[1]", M_S, "Rate of the modal coordinate of mode 1; a continuous state").output_depends_on(&[vr::Q_DOT_1]).with_nominal(Q_DOT_NOMINAL)
        => read(observed.state.q_dot[0]);
    Q_DOT_2 = 207: real_output("q_dot[2]", M_S, "Rate of the modal coordinate of mode 2; a continuous state").output_depends_on(&[vr::Q_DOT_2]).with_nominal(Q_DOT_NOMINAL)
        => read(observed.state.q_dot[1]);
    Q_DOT_3 = 208: real_output("q_dot[3]", M_S, "Rate of the modal coordinate of mode 3; a continuous state").output_depends_on(&[vr::Q_DOT_3]).with_nominal(Q_DOT_NOMINAL)
        => read(observed.state.q_dot[2]);
    Q_DOT_4 = 209: real_output("q_dot[4]", M_S, "Rate of the modal coordinate of mode 4; a continuous state").output_depends_on(&[vr::Q_DOT_4]).with_nominal(Q_DOT_NOMINAL)
        => read(observed.state.q_dot[3]);
    W_TIP = 210: real_output("w_tip", M, "Tip deflection phi(L)^T q").output_depends_on(MODES)
        => read(observed.w_tip);
    W_TIP_DOT = 211: real_output("w_tip_dot", M_S, "Rate of the tip deflection").output_depends_on(MODE_RATES)
        => computed(|plant| plant.derived(|arm, s| arm.tip_deflection_rate(&s.q_dot)));
    X_TIP = 212: real_output("x_tip", M, "Tip position in the plane, x = L cos(theta) - w_tip sin(theta)").output_depends_on(ANGLE_AND_MODES)
        => computed(|plant| plant.derived(|arm, s| arm.tip_position(s.theta, &s.q).0));
    Y_TIP = 213: real_output("y_tip", M, "Tip position in the plane, y = L sin(theta) + w_tip cos(theta)").output_depends_on(ANGLE_AND_MODES)
        => computed(|plant| plant.derived(|arm, s| arm.tip_position(s.theta, &s.q).1));
    ENERGY = 214: real_output("energy", Some("J"), "Total mechanical energy T + U").output_depends_on(MOTION)
        => computed(|plant| plant.derived(ArmModel::energy));
    MOMENTUM = 215: real_output("momentum", Some("kg.m2/s"), "Hub angular momentum (I0 + q^T D q) theta_dot + bv^T q_dot").output_depends_on(MOTION)
        => computed(|plant| plant.derived(ArmModel::momentum));
    M_EFF = 216: real_output("m_eff", KG_M2, "Effective inertia of the reduced (collocated) dynamics").output_depends_on(MODES)
        => read(observed.m_eff);
    TAU_D_TOTAL = 217: real_output("tau_d_total", NM, "Total disturbance torque applied at the end of the last step (input tau_d plus the built-in profile); in Model Exchange at the time of the last fmi2SetTime")
        => read(tau_d_total);
    M_THETA_THETA = 218: real_output("M_theta_theta", KG_M2, "Mass-matrix entry M[theta,theta] = I0 + q^T D q").output_depends_on(MODES)
        => read(observed.m_theta_theta);
    M_THETA_Q1 = 219: real_output("M_theta_q1", Some("kg.m"), "Mass-matrix entry M[theta,q1] = bv[1]")
        => read(observed.m_theta_q1);
    M_Q1_Q1 = 220: real_output("M_q1q1", KG, "Mass-matrix entry M[q1,q1] = Mee[1,1]")
        => read(observed.m_q1q1);
    ELASTIC_ENERGY = 221: real_output("elastic_energy", Some("J"), "Energy stored in the elastic coordinates, E_el = 1/2 q^T K q + 1/2 q_dot^T Mee q_dot (strain energy plus the kinetic energy of the modal motion in the rotating frame): 0 exactly when the link is straight and at rest relative to the hub").output_depends_on(ELASTIC)
        => read(observed.elastic_energy);
    OMEGA_1 = 222: real_output("omega_1", Some("rad/s"), "Lowest natural frequency of the arm linearised at rest with a free hub (constant after initialization)")
        => computed(|plant| plant.derived(|arm, _| arm.linearised_frequencies().first().copied().unwrap_or(f64::NAN)));
    TIP_COUPLING = 223: real_output("tip_coupling", Some("m/rad"), "Tip coupling G = sum_i (Mee^-1 bv)_i: the tip acceleration the hub acceleration causes per rad/s2, with the sign removed (constant after initialization)")
        => computed(|plant| plant.derived(|arm, _| arm.mee_inv_bv().iter().sum()));
    /// `der(theta)`; the state derivatives follow in the order of the state vector
    /// `theta, theta_dot, q[1..4], q_dot[1..4]` (each reads component k of `x' = f(t, x, u)`).
    DER_THETA = 230: state_derivative("der(theta)", vr::THETA, &[vr::THETA_DOT], RAD_S, "Time derivative of the continuous state theta: theta_dot")
        => computed(|plant| plant.state_derivative(0));
    DER_THETA_DOT = 231: state_derivative("der(theta_dot)", vr::THETA_DOT, ACCELERATION, Some("rad/s2"), "Hub angular acceleration theta_ddot = (u + tau_d - h) / m_eff (docs/model.md, section 'Reduced dynamics')")
        => computed(|plant| plant.state_derivative(1));
    DER_Q_1 = 232: state_derivative("der(q[1])", vr::Q_1, &[vr::Q_DOT_1], M_S, "Time derivative of the continuous state q[1]: q_dot[1] (exactly 0 while mode 1 is inactive, n_modes < 1)")
        => computed(|plant| plant.state_derivative(2));
    DER_Q_2 = 233: state_derivative("der(q[2])", vr::Q_2, &[vr::Q_DOT_2], M_S, "Time derivative of the continuous state q[2]: q_dot[2] (exactly 0 while mode 2 is inactive, n_modes < 2)")
        => computed(|plant| plant.state_derivative(3));
    DER_Q_3 = 234: state_derivative("der(q[3])", vr::Q_3, &[vr::Q_DOT_3], M_S, "Time derivative of the continuous state q[3]: q_dot[3] (exactly 0 while mode 3 is inactive, n_modes < 3)")
        => computed(|plant| plant.state_derivative(4));
    DER_Q_4 = 235: state_derivative("der(q[4])", vr::Q_4, &[vr::Q_DOT_4], M_S, "Time derivative of the continuous state q[4]: q_dot[4] (exactly 0 while mode 4 is inactive, n_modes < 4)")
        => computed(|plant| plant.state_derivative(5));
    DER_Q_DOT_1 = 236: state_derivative("der(q_dot[1])", vr::Q_DOT_1, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[1] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[1]; exactly 0 while mode 1 is inactive")
        => computed(|plant| plant.state_derivative(6));
    DER_Q_DOT_2 = 237: state_derivative("der(q_dot[2])", vr::Q_DOT_2, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[2] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[2]; exactly 0 while mode 2 is inactive")
        => computed(|plant| plant.state_derivative(7));
    DER_Q_DOT_3 = 238: state_derivative("der(q_dot[3])", vr::Q_DOT_3, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[3] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[3]; exactly 0 while mode 3 is inactive")
        => computed(|plant| plant.state_derivative(8));
    DER_Q_DOT_4 = 239: state_derivative("der(q_dot[4])", vr::Q_DOT_4, ACCELERATION, Some("m/s2"), "Modal acceleration q_ddot[4] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[4]; exactly 0 while mode 4 is inactive")
        => computed(|plant| plant.state_derivative(9));
}

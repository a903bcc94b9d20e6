//! One communication point as the verifier sees it.

/// One communication point: the plant's TRUE state (plant FMU outputs) and
/// the controller's outputs and claims, at time `t`.
///
/// `repr(C)`, all `f64`: after `t` come the sixteen plant signals, then the eleven controller
/// signals, each group in the order the master reads them, so that the master's Gets can write
/// them in place (`master::observe`, which checks every offset at compile time).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Observation {
    /// Time \[s\].
    pub t: f64,
    /// Hub angle \[rad\] (plant).
    pub theta: f64,
    /// Hub rate \[rad/s\] (plant).
    pub theta_dot: f64,
    /// Modal coordinates \[m\] (plant).
    pub q: [f64; 4],
    /// Modal rates \[m/s\] (plant).
    pub q_dot: [f64; 4],
    /// Tip deflection \[m\] (plant).
    pub w_tip: f64,
    /// True effective inertia `m_eff` \[kg m^2\] (plant, docs/model.md, section 'Reduced dynamics').
    pub m_eff: f64,
    /// True `M_thth = I0 + q^T D q` (plant; paper-law `V`).
    pub m_theta_theta: f64,
    /// True `M_thq1 = bv_1` (plant; paper-law `V`).
    pub m_theta_q1: f64,
    /// True `M_q1q1 = Mee_11` (plant; paper-law `V`).
    pub m_q1q1: f64,
    /// Energy stored in the elastic coordinates `1/2 q^T K q + 1/2 qd^T Mee qd` \[J\] (plant).
    pub elastic_energy: f64,
    /// Reference angle \[rad\] (controller).
    pub theta_d: f64,
    /// Reference rate \[rad/s\] (controller).
    pub theta_d_dot: f64,
    /// Hub torque held over the next step \[N m\] (controller).
    pub u: f64,
    /// Surface exponent `p` in use (controller).
    pub p: f64,
    /// Reaching exponent `r` in use (controller).
    pub r: f64,
    /// Nominal effective inertia `m_hat` (controller).
    pub m_hat: f64,
    /// The controller's `s` (paper law: `s_1`).
    pub s_reported: f64,
    /// The controller's `V` (nominal model).
    pub v_reported: f64,
    /// Paper law: the controller's `s_2`.
    pub s2_reported: f64,
    /// Paper law: the torque `tau_2` the flexible coordinate cannot get.
    pub tau2_unapplied: f64,
    /// The controller's band outside which it claims `V` decreases \[rad/s\].
    pub band: f64,
    /// The plant's tip coupling `G = sum_i (Mee^-1 bv)_i` \[m/rad\] (constant).
    pub tip_coupling: f64,
}

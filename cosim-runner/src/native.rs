//! The closed loop of the default scenario written directly over `flexlink-model` and
//! `tsmc-control`, without FMUs: the plant integrated over each communication step with `u`
//! held and the built-in disturbance evaluated at every stage, then the controller stepped on
//! the new measurement (Gauss-Seidel, no delay), as the FMUs do. The floor the benchmark
//! compares the runner with, bare ([`run_native`]) and with the runner's live verifier
//! ([`run_native_verified`]).

use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::integrator::{advance, IntegratorSettings};
use flexlink_model::{ArmModel, ArmParameters, ArmState, ParameterError};
use tsmc_control::{
    Controller, ControllerError, ControllerParameters, ExternalReference, Measurement, Outputs,
};

use crate::verify::{Observation, Verification, Verifier, VerifierSettings};

/// What the native loop is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NativeSetup {
    /// The arm's physical parameters and its number of modes.
    pub arm: ArmParameters,
    /// The controller's law, gains, reference trajectory and fuzzy scheduler.
    pub controller: ControllerParameters,
    /// The plant integrator (method and largest substep in s), as the plant FMU chooses it.
    pub integrator: IntegratorSettings,
    /// The built-in disturbance; `None` for none.
    pub disturbance: Option<DisturbanceProfile>,
    /// The initial hub angle `theta(0)` (rad); the arm starts at rest, undeflected.
    pub theta_start: f64,
}

impl Default for NativeSetup {
    /// The default scenario: default arm (N = 1) and gains, fuzzy collocated law on the bump,
    /// the built-in disturbance, `theta(0) = 0.01 rad`, the plant FMU's automatic integrator
    /// settings for N = 1.
    fn default() -> Self {
        Self {
            arm: ArmParameters::default(),
            controller: ControllerParameters::default(),
            integrator: IntegratorSettings::for_modes(1),
            disturbance: Some(DisturbanceProfile::default()),
            theta_start: 0.01,
        }
    }
}

/// Why the native loop could not be built.
#[derive(Debug, thiserror::Error)]
pub enum NativeError {
    /// The arm's parameters do not describe a valid arm.
    #[error("arm: {0}")]
    Arm(#[from] ParameterError),
    /// The controller's parameters are refused.
    #[error("controller: {0}")]
    Controller(#[from] ControllerError),
}

/// What the controller measures on the arm in state `x`: the plant FMU's outputs.
#[inline]
pub fn measurement(arm: &ArmModel, x: &ArmState) -> Measurement {
    Measurement {
        theta: x.theta,
        theta_dot: x.theta_dot,
        q: x.q,
        q_dot: x.q_dot,
        w_tip: arm.tip_deflection(&x.q),
    }
}

/// Runs `steps` communication steps of `h` from `t = 0`; `observe(k, state, outputs)` is
/// called at every communication point `k h`, `k = 0` included.
pub fn run_native(
    setup: &NativeSetup,
    h: f64,
    steps: u64,
    mut observe: impl FnMut(u64, &ArmState, &Outputs),
) -> Result<(), NativeError> {
    run_native_with_arm(setup, h, steps, |k, _, x, out| observe(k, x, out))
}

/// The runner's whole job without the FMI boundary: [`run_native`] with the live verifier
/// observing every communication point, as the runner does (the same [`Observation`] the
/// runner reads from the two FMUs, and the verifier settings it derives from the controller's
/// gains with the default tolerances).
pub fn run_native_verified(
    setup: &NativeSetup,
    h: f64,
    steps: u64,
) -> Result<Verification, NativeError> {
    let c = &setup.controller;
    let mut verifier = Verifier::new(VerifierSettings {
        law: c.law,
        gamma: c.gamma,
        nominal_modes: c.nominal.n_modes,
        lambda: c.lambda,
        lambda2: c.lambda2,
        k: c.k,
        k2: c.k2,
        eps_e: c.eps_e,
        eps_s: c.eps_s,
        phi_b: c.phi_b,
        step: h,
        vibration_window: arm_vibration_window(&setup.arm)?,
        ..VerifierSettings::default()
    });
    run_native_with_arm(setup, h, steps, |k, arm, x, out| {
        verifier.observe(&observation(k as f64 * h, arm, x, out));
    })?;
    Ok(verifier.finish())
}

/// The window of `vibration_decay` for the arm, from its lowest natural frequency as the plant
/// FMU reports it (`omega_1`).
fn arm_vibration_window(arm: &ArmParameters) -> Result<f64, NativeError> {
    let omega_1 = ArmModel::new(arm)?
        .linearised_frequencies()
        .first()
        .copied()
        .unwrap_or(f64::NAN);
    Ok(crate::verify::settings::vibration_window(omega_1))
}

/// What the runner observes at time `t`, from the native state and controller outputs.
pub fn observation(t: f64, arm: &ArmModel, x: &ArmState, out: &Outputs) -> Observation {
    Observation {
        t,
        theta: x.theta,
        theta_dot: x.theta_dot,
        q: x.q,
        q_dot: x.q_dot,
        w_tip: arm.tip_deflection(&x.q),
        m_eff: arm.m_eff(&x.q),
        m_theta_theta: arm.m_theta_theta(&x.q),
        m_theta_q1: arm.bv()[0],
        m_q1q1: arm.mee()[0][0],
        theta_d: out.theta_d,
        theta_d_dot: out.theta_d_dot,
        u: out.u,
        p: out.p,
        r: out.r,
        m_hat: out.m_hat,
        s_reported: out.s,
        v_reported: out.v,
        s2_reported: out.s2,
        tau2_unapplied: out.tau2_unapplied,
        elastic_energy: arm.elastic_energy(x),
        tip_coupling: arm.mee_inv_bv().iter().sum(),
        band: out.band,
    }
}

/// [`run_native`] with the arm model passed to `observe(k, arm, state, outputs)`.
fn run_native_with_arm(
    setup: &NativeSetup,
    h: f64,
    steps: u64,
    mut observe: impl FnMut(u64, &ArmModel, &ArmState, &Outputs),
) -> Result<(), NativeError> {
    let arm = ArmModel::new(&setup.arm)?;
    let mut controller = Controller::new(setup.controller)?;
    let external = ExternalReference::default();
    let profile = setup.disturbance;
    let mut x = ArmState {
        theta: setup.theta_start,
        ..ArmState::default()
    };
    controller.initialize(0.0, &measurement(&arm, &x), &external);
    observe(0, &arm, &x, controller.outputs());
    // `k as f64` for the step k, counted in floating point (exact below 2^53).
    let mut k_float = 0.0;
    for k in 0..steps {
        let tc = k_float * h;
        k_float += 1.0;
        // As the plant FMU holds it: `u + tau_d` with the external `tau_d = 0`.
        let held = controller.outputs().u + 0.0;
        // One closure per case, so that no stage asks whether there is a disturbance.
        match &profile {
            Some(p) => advance(
                &arm,
                &mut x,
                tc,
                h,
                &|t| held + p.torque(t),
                &setup.integrator,
            ),
            None => advance(&arm, &mut x, tc, h, &|_| held + 0.0, &setup.integrator),
        };
        // The outputs are read where the controller keeps them (`outputs`), not copied.
        controller.step(tc, h, &measurement(&arm, &x), &external);
        observe(k + 1, &arm, &x, controller.outputs());
    }
    Ok(())
}

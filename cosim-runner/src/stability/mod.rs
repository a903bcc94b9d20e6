//! The linearised sampled-data closed loop (docs/verification.md, section 'Sampled-data
//! stability').
//!
//! The loop the runner co-simulates is a discrete-time system on the communication grid: the
//! plant is integrated over `[t_k, t_k + h]` with the torque `u_k` held, then the controller
//! samples the plant at `t_k + h` and computes `u_{k+1}`. Its state at a communication point is
//!
//! `z = [theta, theta_dot, q_1..q_N, qd_1..qd_N, u, p_f, p_scheduled]`
//!
//! (the plant's state, the held torque, the `p` filter and the scheduled `p` it moves to).
//! [`Loop::one_step`] is that map, computed with the same code the FMUs run (`flexlink-model`'s
//! integrator, `tsmc-control`'s controller). [`analyse`] linearises it at the rest point of a
//! constant reference with the disturbance off (everything zero, `p_f = p_scheduled` at the
//! scheduler's value at rest) by central differences, and returns the eigenvalues `lambda` of
//! the Jacobian: the loop is asymptotically stable when the spectral radius is below 1, and
//! `ln|lambda| / h` is the continuous-time growth rate of each mode (`arg(lambda) / (2 pi h)`
//! its frequency).
//!
//! [`analyse_with_plant`] builds the same map on the plant's continuous Jacobian instead, taken
//! from the plant FMU's `fmi2GetDirectionalDerivative` ([`plant_jacobian`], which also
//! cross-checks it against central differences of the native right-hand side), discretised
//! exactly over the step ([`jacobian_with_plant`]).

pub mod plant_jacobian;
pub mod plot;
pub mod setup;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use flexlink_model::integrator::advance;
use flexlink_model::{ArmModel, ArmState, MAX_MODES};
use tsmc_control::{Controller, ExternalReference, Outputs, TrajectoryKind, STATE_WORDS};

use crate::native::{measurement, NativeError, NativeSetup};
pub use plant_jacobian::{PlantJacobian, PlantJacobianError};

/// One eigenvalue of the linearised one-step map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// `|lambda|`.
    pub modulus: f64,
    /// `ln|lambda| / h` \[1/s\]: the amplitude growth rate (negative: decays); `None` (JSON
    /// `null`) for `lambda = 0`, which decays in one step.
    pub rate_per_s: Option<f64>,
    /// `|arg(lambda)| / (2 pi h)` \[Hz\].
    pub frequency_hz: f64,
}

/// The stability of one sampled-data closed loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stability {
    /// The communication step `h` \[s\].
    pub step: f64,
    /// `max |lambda|`.
    pub spectral_radius: f64,
    /// The largest `ln|lambda| / h` \[1/s\]: the growth rate of the least stable mode.
    pub growth_rate_per_s: f64,
    /// Frequency of the least stable mode \[Hz\].
    pub least_stable_frequency_hz: f64,
    /// `spectral_radius < 1`.
    pub stable: bool,
    /// `1 - spectral_radius`: how far inside the unit circle (negative: outside).
    pub margin: f64,
    /// Every eigenvalue, least stable first.
    pub modes: Vec<Mode>,
}

/// The closed loop's state at a communication point (module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopState {
    /// The plant's state: hub angle \[rad\] and rate \[rad/s\], modal coordinates \[m\] and
    /// rates \[m/s\].
    pub arm: ArmState,
    /// The controller's last outputs, which hold `u`, `p_f` (`p`) and `p_scheduled`.
    pub outputs: Outputs,
}

/// The native closed loop of a setup, ready to take one step from any state.
pub struct Loop {
    arm: ArmModel,
    controller: Controller,
    setup: NativeSetup,
    external: ExternalReference,
}

impl Loop {
    /// The loop of `setup`, with the reference held at 0 (the controller follows the
    /// constant external reference `theta_d = 0`) when `hold_reference`.
    pub fn new(setup: &NativeSetup, hold_reference: bool) -> Result<Self, NativeError> {
        let mut setup = *setup;
        if hold_reference {
            setup.controller.trajectory = TrajectoryKind::External;
            setup.disturbance = None;
        }
        Ok(Self {
            arm: ArmModel::new(&setup.arm)?,
            controller: Controller::new(setup.controller)?,
            setup,
            external: ExternalReference::default(),
        })
    }

    /// The arm model.
    pub fn arm(&self) -> &ArmModel {
        &self.arm
    }

    /// The state at time `t` with the arm at `arm` and the controller initialised on it.
    pub fn start(&mut self, t: f64, arm: ArmState) -> LoopState {
        let outputs = self
            .controller
            .initialize(t, &measurement(&self.arm, &arm), &self.external);
        LoopState { arm, outputs }
    }

    /// One communication step `[t, t + h]` from `x`: the plant with `u` held (and the
    /// setup's disturbance), then the controller on the plant at `t + h`, as the
    /// Gauss-Seidel master steps the two FMUs.
    pub fn one_step(&mut self, t: f64, h: f64, x: &LoopState) -> Result<LoopState, NativeError> {
        let mut arm = x.arm;
        let held = x.outputs.u;
        let profile = self.setup.disturbance;
        let torque = |time: f64| held + profile.map_or(0.0, |p| p.torque(time));
        advance(&self.arm, &mut arm, t, h, &torque, &self.setup.integrator);
        let outputs = self.control(t, h, &x.outputs, &arm)?;
        Ok(LoopState { arm, outputs })
    }

    /// The controller's half of [`Loop::one_step`]: its step `[t, t + h]` from the state that
    /// gave `previous`, sampling the plant at `arm` (the plant's state at `t + h`).
    pub fn control(
        &mut self,
        t: f64,
        h: f64,
        previous: &Outputs,
        arm: &ArmState,
    ) -> Result<Outputs, NativeError> {
        let mut words = [0.0; STATE_WORDS];
        self.controller.write_words(&mut words);
        words[1] = 1.0;
        words[2..].copy_from_slice(&previous.to_words());
        self.controller.set_from_words(&words)?;
        Ok(self
            .controller
            .step(t, h, &measurement(&self.arm, arm), &self.external))
    }
}

/// `z` of a loop state with `n` modes (module documentation).
fn to_vector(x: &LoopState, n: usize) -> Vec<f64> {
    let mut z = vec![x.arm.theta, x.arm.theta_dot];
    z.extend_from_slice(&x.arm.q[..n]);
    z.extend_from_slice(&x.arm.q_dot[..n]);
    z.extend([x.outputs.u, x.outputs.p, x.outputs.p_scheduled]);
    z
}

/// The loop state with `z` written into `base`.
fn from_vector(base: &LoopState, z: &[f64], n: usize) -> LoopState {
    let mut x = *base;
    x.arm.theta = z[0];
    x.arm.theta_dot = z[1];
    x.arm.q = [0.0; MAX_MODES];
    x.arm.q_dot = [0.0; MAX_MODES];
    x.arm.q[..n].copy_from_slice(&z[2..2 + n]);
    x.arm.q_dot[..n].copy_from_slice(&z[2 + n..2 + 2 * n]);
    x.outputs.u = z[2 + 2 * n];
    x.outputs.p = z[3 + 2 * n];
    x.outputs.p_scheduled = z[4 + 2 * n];
    x
}

/// Central-difference perturbation of each component of `z`, small against every band of the
/// law (`eps_e = 1e-4 rad`, `eps_s = 1e-3 rad/s`) so that the differences see the linear part
/// of the regularised powers.
fn perturbation(index: usize, n: usize) -> f64 {
    match index {
        0 => 1e-9,                   // theta [rad]
        1 => 1e-8,                   // theta_dot [rad/s]
        i if i < 2 + n => 1e-11,     // q [m]
        i if i < 2 + 2 * n => 1e-9,  // q_dot [m/s]
        i if i == 2 + 2 * n => 1e-9, // u [N m]
        _ => 1e-7,                   // p_f, p_scheduled
    }
}

/// The Jacobian of the one-step map at the rest point, with the rest point's time `t`.
pub fn jacobian(setup: &NativeSetup, h: f64, t: f64) -> Result<DMatrix<f64>, NativeError> {
    let mut closed_loop = Loop::new(setup, true)?;
    let n = closed_loop.arm().n_modes();
    let rest = closed_loop.start(t, ArmState::default());
    let z0 = to_vector(&rest, n);
    let dim = z0.len();
    let mut jacobian = DMatrix::zeros(dim, dim);
    for j in 0..dim {
        let delta = perturbation(j, n);
        let mut image = |sign: f64| -> Result<Vec<f64>, NativeError> {
            let mut z = z0.clone();
            z[j] += sign * delta;
            let next = closed_loop.one_step(t, h, &from_vector(&rest, &z, n))?;
            Ok(to_vector(&next, n))
        };
        let plus = image(1.0)?;
        let minus = image(-1.0)?;
        for i in 0..dim {
            jacobian[(i, j)] = (plus[i] - minus[i]) / (2.0 * delta);
        }
    }
    Ok(jacobian)
}

/// The Jacobian of the one-step map at the rest point built on the plant's continuous Jacobian
/// `x' = A x + b u` at the rest point (from the FMU's `fmi2GetDirectionalDerivative`, say)
/// instead of the integrated nonlinear plant: the plant's step is its exact discretisation
/// with `u` held over the step,
///
/// `x_{k+1} = Phi x_k + Gamma (u_k - u_0)`, `Phi = exp(A h)`, `Gamma = int_0^h exp(A s) ds b`
///
/// (both from one matrix exponential, `exp([[A, b], [0, 0]] h) = [[Phi, Gamma], [0, 1]]`;
/// `u_0` is the rest point's torque, at which the plant is at rest), followed by the
/// controller's step ([`Loop::control`]); the Jacobian of that map is taken by the same
/// central differences as [`jacobian`], so that the two differ by the plant alone.
pub fn jacobian_with_plant(
    setup: &NativeSetup,
    h: f64,
    t: f64,
    plant: &PlantJacobian,
) -> Result<DMatrix<f64>, PlantJacobianError> {
    let mut closed_loop = Loop::new(setup, true)?;
    let n = closed_loop.arm().n_modes();
    let nx = 2 + 2 * n;
    if plant.a.shape() != (nx, nx) || plant.b.len() != nx {
        return Err(PlantJacobianError::Shape {
            states: nx,
            rows: plant.a.nrows(),
            columns: plant.a.ncols(),
            inputs: plant.b.len(),
        });
    }
    let rest = closed_loop.start(t, ArmState::default());
    let z0 = to_vector(&rest, n);
    let dim = z0.len();
    let mut augmented = DMatrix::zeros(nx + 1, nx + 1);
    augmented
        .view_mut((0, 0), (nx, nx))
        .copy_from(&(&plant.a * h));
    augmented
        .view_mut((0, nx), (nx, 1))
        .copy_from(&(&plant.b * h));
    // [Phi, Gamma]: the plant's rows of the one-step map over (x_k, u_k).
    let discrete = augmented.exp().rows(0, nx).into_owned();
    let mut jacobian = DMatrix::zeros(dim, dim);
    for j in 0..dim {
        let delta = perturbation(j, n);
        let mut image = |sign: f64| -> Result<Vec<f64>, NativeError> {
            let mut z = z0.clone();
            z[j] += sign * delta;
            let previous = from_vector(&rest, &z, n).outputs;
            let mut plant_input = DVector::from_column_slice(&z[..=nx]);
            plant_input[nx] -= rest.outputs.u;
            z[..nx].copy_from_slice((&discrete * plant_input).as_slice());
            let arm = from_vector(&rest, &z, n).arm;
            let outputs = closed_loop.control(t, h, &previous, &arm)?;
            Ok(to_vector(&LoopState { arm, outputs }, n))
        };
        let plus = image(1.0)?;
        let minus = image(-1.0)?;
        for i in 0..dim {
            jacobian[(i, j)] = (plus[i] - minus[i]) / (2.0 * delta);
        }
    }
    Ok(jacobian)
}

/// The eigenvalues of the linearised loop of `setup` at step `h` (module documentation).
pub fn analyse(setup: &NativeSetup, h: f64) -> Result<Stability, NativeError> {
    // A time long after any trajectory's start: the reference is held constant anyway.
    Ok(stability_of(&jacobian(setup, h, 0.0)?, h))
}

/// [`analyse`] with the one-step map built on the plant's continuous Jacobian `plant`
/// ([`jacobian_with_plant`]).
pub fn analyse_with_plant(
    setup: &NativeSetup,
    h: f64,
    plant: &PlantJacobian,
) -> Result<Stability, PlantJacobianError> {
    Ok(stability_of(&jacobian_with_plant(setup, h, 0.0, plant)?, h))
}

/// The eigenvalues of the one-step map's Jacobian `jacobian` at step `h`.
fn stability_of(jacobian: &DMatrix<f64>, h: f64) -> Stability {
    let mut modes: Vec<Mode> = jacobian
        .complex_eigenvalues()
        .iter()
        .map(|lambda| {
            let modulus = lambda.norm();
            Mode {
                re: lambda.re,
                im: lambda.im,
                modulus,
                rate_per_s: (modulus > 0.0).then(|| modulus.ln() / h),
                frequency_hz: lambda.im.atan2(lambda.re).abs() / (std::f64::consts::TAU * h),
            }
        })
        .collect();
    modes.sort_by(|a, b| b.modulus.total_cmp(&a.modulus));
    let least = modes.first().copied().unwrap_or(Mode {
        re: 0.0,
        im: 0.0,
        modulus: 0.0,
        rate_per_s: None,
        frequency_hz: 0.0,
    });
    let spectral_radius = least.modulus;
    Stability {
        step: h,
        spectral_radius,
        growth_rate_per_s: least.rate_per_s.unwrap_or(f64::NEG_INFINITY),
        least_stable_frequency_hz: least.frequency_hz,
        stable: spectral_radius < 1.0,
        margin: 1.0 - spectral_radius,
        modes,
    }
}

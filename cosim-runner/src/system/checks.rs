//! Plant-side checks for any controller connected to `FlexibleLink` (docs/verification.md,
//! section 'Checks by need'): the plant instance (model name [`PLANT_MODEL`]) and the instance
//! driving its `u` are found from the connections; the verifier reads the plant's true state,
//! the torque the plant holds, and whatever of the controller's claims the controller exposes
//! (`theta_d` from the system's reference when the controller has none). After the run every
//! check that reads an absent variable ([`crate::verify::needs()`]) is marked not applicable.

use std::collections::BTreeSet;

use crate::import::{BaseType, Causality, Fmu};
use crate::master::member::Member;
use crate::master::observe::{
    ControllerGains, ControllerSignals, PlantConstants, PlantSignals, CONTROLLER_GAINS,
    CONTROLLER_SIGNALS, PLANT_CONSTANTS, PLANT_SIGNALS,
};
use crate::master::MasterError;
use crate::verify::bounds::{bound_check, DEFLECTION_BOUNDED, TORQUE_BOUNDED};
use crate::verify::settings::vibration_window;
use crate::verify::{needs, Law, Observation, Verification, Verifier, VerifierSettings};

use super::error::SystemError;
use super::{split_endpoint, ReferenceSpec, System};

/// The model name of the project's plant FMU.
pub const PLANT_MODEL: &str = "FlexibleLink";

/// What the plant-side verifier reads, resolved before the run.
#[derive(Debug, Clone)]
pub struct PlantSide {
    /// Index of the `FlexibleLink` instance.
    pub plant: usize,
    /// Index of the instance whose output drives the plant's `u`, if any.
    pub controller: Option<usize>,
    plant_signals: PlantSignals<u32>,
    /// The plant's input `u` \[N m\]: the torque it holds over the next step.
    torque: u32,
    constants: PlantConstants<u32>,
    /// The controller's Real outputs among [`CONTROLLER_SIGNALS`] (`u` excepted: the plant's
    /// input is read).
    controller_signals: ControllerSignals<Option<u32>>,
    gains: Option<ControllerGains<u32, u32>>,
    reference: Option<ReferenceSpec>,
    /// `plant.NAME` and `controller.NAME` the run does not have.
    missing: BTreeSet<String>,
}

fn real_output(fmu: &Fmu, name: &str) -> Option<u32> {
    fmu.variable(name)
        .filter(|v| v.base_type == BaseType::Real && v.causality == Causality::Output)
        .map(|v| v.value_reference)
}

fn variable(fmu: &Fmu, name: &str, base: BaseType) -> Option<u32> {
    fmu.variable(name)
        .filter(|v| v.base_type == base)
        .map(|v| v.value_reference)
}

impl PlantSide {
    /// The plant side of `system`, or `None` when no instance is a `FlexibleLink`.
    pub fn resolve(system: &System, fmus: &[Fmu]) -> Result<Option<Self>, SystemError> {
        let Some(plant) = fmus
            .iter()
            .position(|f| f.model_description().model_name == PLANT_MODEL)
        else {
            return Ok(None);
        };
        let plant_name = &system.instances[plant].name;
        let plant_fmu = &fmus[plant];
        let required = |name: &str| {
            real_output(plant_fmu, name).ok_or_else(|| SystemError::Variable {
                fmu: system.instances[plant].fmu.clone(),
                instance: plant_name.clone(),
                name: name.to_string(),
                where_: "observed by the verifier".into(),
                reason: format!("{PLANT_MODEL} has no such Real output"),
            })
        };
        let plant_signals = PLANT_SIGNALS.try_map(required)?;
        let constants = PlantConstants {
            omega_1: required(PLANT_CONSTANTS.omega_1)?,
            tip_coupling: required(PLANT_CONSTANTS.tip_coupling)?,
        };
        let torque =
            variable(plant_fmu, "u", BaseType::Real).ok_or_else(|| SystemError::Variable {
                fmu: system.instances[plant].fmu.clone(),
                instance: plant_name.clone(),
                name: "u".into(),
                where_: "observed by the verifier".into(),
                reason: format!("{PLANT_MODEL} has no Real input u"),
            })?;
        let controller = system.connections.iter().find_map(|[from, to]| {
            let (to_instance, to_variable) = split_endpoint(to)?;
            let (from_instance, _) = split_endpoint(from)?;
            (to_instance == plant_name.as_str() && to_variable == "u")
                .then(|| {
                    system
                        .instances
                        .iter()
                        .position(|i| i.name == from_instance)
                })
                .flatten()
        });
        let mut missing = BTreeSet::new();
        if controller.is_none() {
            missing.insert("plant.u".to_string());
        }
        let controller_fmu = controller.map(|c| &fmus[c]);
        let output = |name: &'static str| controller_fmu.and_then(|f| real_output(f, name));
        let controller_signals =
            CONTROLLER_SIGNALS.try_map(|name| Ok::<_, SystemError>(output(name)))?;
        let gains = controller_fmu.and_then(|f| {
            let integer = |n| variable(f, n, BaseType::Integer);
            let real = |n| variable(f, n, BaseType::Real);
            let g = CONTROLLER_GAINS;
            Some(ControllerGains {
                law: integer(g.law)?,
                nominal_modes: integer(g.nominal_modes)?,
                lambda: real(g.lambda)?,
                k: real(g.k)?,
                eps_e: real(g.eps_e)?,
                eps_s: real(g.eps_s)?,
                lambda2: real(g.lambda2)?,
                k2: real(g.k2)?,
                phi_b: real(g.phi_b)?,
                gamma: real(g.gamma)?,
            })
        });
        let reference = system.reference;
        let side = Self {
            plant,
            controller,
            plant_signals,
            torque,
            constants,
            controller_signals,
            gains,
            reference,
            missing,
        };
        let mut missing = side.missing.clone();
        for check in CHECKS {
            for name in needs(check) {
                if !side.has(fmus, name) {
                    missing.insert(name.to_string());
                }
            }
        }
        Ok(Some(Self { missing, ..side }))
    }

    /// Whether the run has `role.NAME` (`plant.` or `controller.`).
    fn has(&self, fmus: &[Fmu], qualified: &str) -> bool {
        let Some((role, name)) = split_endpoint(qualified) else {
            return false;
        };
        let reference = self.reference.is_some() && matches!(name, "theta_d" | "theta_d_dot");
        match role {
            "plant" => {
                fmus[self.plant].variable(name).is_some() && !self.missing.contains(qualified)
            }
            "controller" => {
                reference
                    || self
                        .controller
                        .is_some_and(|c| fmus[c].variable(name).is_some())
            }
            _ => false,
        }
    }

    /// The verifier's settings: the controller's law and gains when it exposes them all, else
    /// the defaults; the window of `vibration_decay` from the plant's lowest natural frequency;
    /// tolerances and expectations from the system.
    pub(crate) fn settings(
        &self,
        system: &System,
        members: &mut [Member],
        omega_1: f64,
    ) -> Result<VerifierSettings, MasterError> {
        let defaults = VerifierSettings::default();
        let mut settings = VerifierSettings {
            step: system.step,
            decrease_tolerance: system
                .checks
                .tolerances
                .decrease
                .unwrap_or(defaults.decrease_tolerance),
            rate_tolerance: system
                .checks
                .tolerances
                .rate
                .unwrap_or(defaults.rate_tolerance),
            settle_time: system.settle_time.unwrap_or(defaults.settle_time),
            tracking_tolerance: system
                .bounds
                .tracking
                .unwrap_or(defaults.tracking_tolerance),
            vibration_window: if omega_1.is_finite() && omega_1 > 0.0 {
                vibration_window(omega_1)
            } else {
                defaults.vibration_window
            },
            expectations: system.checks.expectations.clone(),
            ..defaults
        };
        if let (Some(g), Some(c)) = (&self.gains, self.controller) {
            let controller = &mut members[c];
            let mut codes = [0; 2];
            let result = controller
                .instance
                .get_integer(&[g.law, g.nominal_modes], &mut codes);
            result.map_err(controller.fail())?;
            let mut values = [0.0; 8];
            controller.get(
                &[
                    g.lambda, g.k, g.eps_e, g.eps_s, g.lambda2, g.k2, g.phi_b, g.gamma,
                ],
                &mut values,
            )?;
            let [lambda, k, eps_e, eps_s, lambda2, k2, phi_b, gamma] = values;
            if let Some(law) = Law::from_code(codes[0]) {
                settings = VerifierSettings {
                    law,
                    lambda,
                    k,
                    eps_e,
                    eps_s,
                    lambda2,
                    k2,
                    phi_b,
                    gamma,
                    nominal_modes: usize::try_from(codes[1]).unwrap_or(1).clamp(1, 4),
                    ..settings
                };
            }
        }
        Ok(settings)
    }

    /// The plant's constants `omega_1` \[rad/s\] and `tip_coupling` \[m/rad\], read once after
    /// initialization.
    pub(crate) fn constants(
        &self,
        members: &mut [Member],
    ) -> Result<PlantConstants<f64>, MasterError> {
        let mut values = [0.0; 2];
        members[self.plant].get(
            &[self.constants.omega_1, self.constants.tip_coupling],
            &mut values,
        )?;
        Ok(PlantConstants {
            omega_1: values[0],
            tip_coupling: values[1],
        })
    }

    /// The observation at `t`: absent controller values are NaN (the checks reading them are
    /// marked not applicable at the end).
    pub(crate) fn observe(
        &self,
        t: f64,
        members: &mut [Member],
        constants: &PlantConstants<f64>,
    ) -> Result<Observation, MasterError> {
        let s = &self.plant_signals;
        let vrs = [
            s.theta,
            s.theta_dot,
            s.q[0],
            s.q[1],
            s.q[2],
            s.q[3],
            s.q_dot[0],
            s.q_dot[1],
            s.q_dot[2],
            s.q_dot[3],
            s.w_tip,
            s.m_eff,
            s.m_theta_theta,
            s.m_theta_q1,
            s.m_q1q1,
            s.elastic_energy,
            self.torque,
        ];
        let mut p = [0.0; 17];
        members[self.plant].get(&vrs, &mut p)?;
        let mut read = |vr: Option<u32>| -> Result<f64, MasterError> {
            match (vr, self.controller) {
                (Some(vr), Some(c)) => {
                    let mut value = [0.0];
                    members[c].get(&[vr], &mut value)?;
                    Ok(value[0])
                }
                _ => Ok(f64::NAN),
            }
        };
        let c = &self.controller_signals;
        let (mut theta_d, mut theta_d_dot) = (read(c.theta_d)?, read(c.theta_d_dot)?);
        if c.theta_d.is_none() {
            if let Some(reference) = &self.reference {
                (theta_d, theta_d_dot) = reference.sample(t);
            }
        }
        Ok(Observation {
            t,
            theta: p[0],
            theta_dot: p[1],
            q: [p[2], p[3], p[4], p[5]],
            q_dot: [p[6], p[7], p[8], p[9]],
            w_tip: p[10],
            m_eff: p[11],
            m_theta_theta: p[12],
            m_theta_q1: p[13],
            m_q1q1: p[14],
            elastic_energy: p[15],
            u: p[16],
            tip_coupling: constants.tip_coupling,
            theta_d,
            theta_d_dot,
            p: read(c.p)?,
            r: read(c.r)?,
            m_hat: read(c.m_hat)?,
            s_reported: read(c.s)?,
            v_reported: read(c.v)?,
            s2_reported: read(c.s2)?,
            tau2_unapplied: read(c.tau2_unapplied)?,
            band: read(c.band)?,
        })
    }

    /// The verdict: the verifier's checks and the bound checks, each marked not applicable
    /// when a variable it reads is absent.
    pub fn finish(&self, system: &System, verifier: Verifier) -> Verification {
        let mut verification = verifier.finish();
        let settings = verification.settings.clone();
        verification.checks.push(bound_check(
            &settings,
            TORQUE_BOUNDED,
            "max_abs_u",
            "N m",
            system.bounds.torque,
            &verification.figures,
        ));
        verification.checks.push(bound_check(
            &settings,
            DEFLECTION_BOUNDED,
            "max_abs_w_tip",
            "m",
            system.bounds.deflection,
            &verification.figures,
        ));
        for check in &mut verification.checks {
            let absent: Vec<String> = needs(&check.name)
                .into_iter()
                .filter(|n| self.missing.contains(*n))
                .map(str::to_string)
                .collect();
            if !absent.is_empty() && check.applicable {
                check.not_applicable(&absent);
            }
        }
        verification
    }
}

/// Every check the plant side reports, in the order of `verification.json`.
const CHECKS: [&str; 9] = [
    crate::verify::lyapunov_decrease::NAME,
    crate::verify::finite_time_rate::NAME,
    crate::verify::reaching::REACHING,
    crate::verify::reaching::SLIDING,
    crate::verify::s_consistency::NAME,
    crate::verify::tracking::TRACKING_BOUNDED,
    crate::verify::vibration::NAME,
    TORQUE_BOUNDED,
    DEFLECTION_BOUNDED,
];

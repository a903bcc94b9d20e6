//! The arm model of model.md section 1: constant Ritz integrals and the equations of motion.

use crate::{ArmParameters, Modal, ParameterError, MAX_MODES};

/// State of the arm (model.md section 1): hub angle, its rate, modal coordinates and rates.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ArmState {
    pub theta: f64,
    pub theta_dot: f64,
    pub q: Modal,
    pub q_dot: Modal,
}

/// Reduced (collocated) dynamics `m_eff thdd + h = u + tau_d` (model.md section 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reduced {
    pub m_eff: f64,
    pub h: f64,
}

/// The arm of model.md section 1 with its constant integrals precomputed.
#[derive(Clone, Debug)]
pub struct ArmModel {
    params: ArmParameters,
    i0: f64,
    d: [[f64; MAX_MODES]; MAX_MODES],
    mee: [[f64; MAX_MODES]; MAX_MODES],
    bv: Modal,
    stiffness: [[f64; MAX_MODES]; MAX_MODES],
    phi_tip: Modal,
}

impl ArmModel {
    pub fn new(p: &ArmParameters) -> Result<ArmModel, ParameterError> {
        p.validate()?;
        todo!()
    }
    pub fn parameters(&self) -> &ArmParameters {
        &self.params
    }
    pub fn n_modes(&self) -> usize {
        self.params.n_modes
    }
    pub fn i0(&self) -> f64 {
        self.i0
    }
    pub fn d(&self) -> &[[f64; 4]; 4] {
        &self.d
    }
    pub fn mee(&self) -> &[[f64; 4]; 4] {
        &self.mee
    }
    pub fn bv(&self) -> &Modal {
        &self.bv
    }
    pub fn stiffness(&self) -> &[[f64; 4]; 4] {
        &self.stiffness
    }
    pub fn phi_tip(&self) -> &Modal {
        &self.phi_tip
    }
    pub fn m_theta_theta(&self, _q: &Modal) -> f64 {
        todo!()
    }
    pub fn reduced(&self, _q: &Modal, _theta_dot: f64, _q_dot: &Modal) -> Reduced {
        todo!()
    }
    pub fn accelerations(&self, _s: &ArmState, _torque: f64) -> (f64, Modal) {
        todo!()
    }
    pub fn energy(&self, _s: &ArmState) -> f64 {
        todo!()
    }
    pub fn momentum(&self, _s: &ArmState) -> f64 {
        todo!()
    }
    pub fn tip_deflection(&self, _q: &Modal) -> f64 {
        todo!()
    }
    pub fn tip_deflection_rate(&self, _q_dot: &Modal) -> f64 {
        todo!()
    }
    pub fn tip_position(&self, _theta: f64, _q: &Modal) -> (f64, f64) {
        todo!()
    }
    pub fn linearised_frequencies(&self) -> Vec<f64> {
        todo!()
    }
}

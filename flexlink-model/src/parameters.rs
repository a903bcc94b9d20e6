//! Physical parameters of the arm (docs/model.md, section 'Parameters': the paper's Table 1).

use crate::MAX_MODES;

/// Parameters of the plant of docs/model.md, section 'Parameters'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmParameters {
    /// Number of assumed cantilever modes `N` (1..=4).
    pub n_modes: usize,
    /// Linear density of the beam `rho` (kg/m).
    pub rho: f64,
    /// Beam length `L` (m).
    pub length: f64,
    /// Bending stiffness `EI` (N m^2).
    pub ei: f64,
    /// Hub inertia `Iz` (kg m^2).
    pub iz: f64,
    /// Tip payload mass `m_p` (kg).
    pub m_p: f64,
    /// Tip payload rotary inertia `J_p` (kg m^2).
    pub j_p: f64,
    /// Stiffness-proportional damping coefficient `beta_s` (s) (`Cs = beta_s K`).
    pub beta_s: f64,
}

impl Default for ArmParameters {
    /// Paper Table 1 as restated in docs/model.md, section 'Parameters': `N = 1`, `rho = 0.7597`,
    /// `L = 0.22`, `EI = 2.69`, `Iz = 0.0007424`, no payload, no damping.
    fn default() -> Self {
        ArmParameters {
            n_modes: 1,
            rho: 0.7597,
            length: 0.22,
            ei: 2.69,
            iz: 0.0007424,
            m_p: 0.0,
            j_p: 0.0,
            beta_s: 0.0,
        }
    }
}

/// A parameter value outside its admissible range.
///
/// `parameter` is the name the plant FMU gives the variable:
/// `"n_modes"`, `"rho"`, `"L"`, `"EI"`, `"Iz"`, `"m_p"`, `"J_p"`, `"beta_s"`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid parameter {parameter} = {value}: {reason}")]
pub struct ParameterError {
    /// The FMU's name of the offending parameter.
    pub parameter: &'static str,
    /// Its value (`n_modes` converted to `f64`).
    pub value: f64,
    /// The violated condition.
    pub reason: &'static str,
}

impl ArmParameters {
    /// Checks the ranges of docs/model.md, section 'Parameters': `n_modes` in `1..=4`;
    /// `rho`, `L`, `EI`, `Iz` finite and `> 0`; `m_p`, `J_p`, `beta_s` finite and `>= 0`.
    pub fn validate(&self) -> Result<(), ParameterError> {
        if self.n_modes < 1 || self.n_modes > MAX_MODES {
            return Err(ParameterError {
                parameter: "n_modes",
                value: self.n_modes as f64,
                reason: "must be in 1..=4",
            });
        }
        let positive = [
            ("rho", self.rho),
            ("L", self.length),
            ("EI", self.ei),
            ("Iz", self.iz),
        ];
        for (parameter, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ParameterError {
                    parameter,
                    value,
                    reason: "must be finite and > 0",
                });
            }
        }
        let non_negative = [
            ("m_p", self.m_p),
            ("J_p", self.j_p),
            ("beta_s", self.beta_s),
        ];
        for (parameter, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ParameterError {
                    parameter,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        Ok(())
    }
}

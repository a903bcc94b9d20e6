//! One observation with its recomputed sliding state, and the running
//! infima/suprema the bounds need.

use super::observation::Observation;
use super::sliding_variable::SlidingState;

/// An observation together with what the verifier recomputed from it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// The observation.
    pub o: Observation,
    /// `s`, `|s|`, `V` recomputed from the plant's true state.
    pub sliding: SlidingState,
    /// `c = inf(m_hat / m_eff)` over the run up to and including this sample.
    pub c_min: f64,
    /// Paper law: sup of the largest eigenvalue of the true `(theta, q_1)`
    /// block of `M` up to and including this sample.
    pub m_bar_max: f64,
}

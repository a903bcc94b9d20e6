//! The sampled-data controller: parameters and their validation, the `p`
//! filter, the scheduling and the law (docs/model.md, sections 'Trajectories
//! and disturbance' to 'Fuzzy scheduler'), with its complete dynamic state
//! serialisable as words.

use flexlink_model::{ArmModel, ArmParameters, Modal, ParameterError};

use crate::fuzzy::{fuzzy_inputs, schedule};
use crate::law::{
    collocated, paper, tip_rate, CollocatedGains, CollocatedInputs, PaperGains, PaperInputs,
    PaperNominal, TipRateGains, TipRateInputs,
};
use crate::robust::{tip_coupling, BoundError, ModelErrorBound, UncertaintyBox};
use crate::trajectory::{BumpShape, Reference, SineShape, TrajectoryKind};

/// Which control law runs; the controller FMU's `law` parameter holds its [`Law::code`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Law {
    /// The sound collocated law of docs/model.md, section 'Collocated law'.
    #[default]
    Collocated,
    /// The paper-faithful two-channel law of docs/model.md, section 'Paper law'.
    Paper,
    /// The tip-rate law: a sliding surface with a tip-rate term that damps the elastic
    /// modes, a robust gain over an uncertainty box and a reaching term limited for the
    /// sample time (docs/model.md, section 'Tip-rate law').
    TipRate,
}

impl Law {
    /// The code of the FMU parameter `law`: 0 collocated, 1 paper, 2 tip-rate.
    pub const fn code(self) -> i32 {
        match self {
            Self::Collocated => 0,
            Self::Paper => 1,
            Self::TipRate => 2,
        }
    }

    /// The law of a `law` code; `None` for any other code.
    pub const fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Self::Collocated),
            1 => Some(Self::Paper),
            2 => Some(Self::TipRate),
            _ => None,
        }
    }
}

/// All parameters of the controller; `Default` is docs/model.md, sections
/// 'Trajectories and disturbance' to 'Fuzzy scheduler'.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParameters {
    /// Control law (default collocated).
    pub law: Law,
    /// Fuzzy scheduling of `p`, `r` (docs/model.md, section 'Fuzzy scheduler'); `false`
    /// uses `p_fixed`, `r_fixed`.
    pub fuzzy: bool,
    /// `p` without the scheduler, in `(0.5, 1]` (default 0.75).
    pub p_fixed: f64,
    /// `r` without the scheduler, in `(0, 1]` (default 0.5).
    pub r_fixed: f64,
    /// `lambda` \[1/s\] (default 10); paper law: `Lambda_11`.
    pub lambda: f64,
    /// `k` (default 10); paper law: `K_gain_11`.
    pub k: f64,
    /// `k_b` \[rad/s^2\] (default 3); 0 turns the boundary-layer term off.
    pub k_b: f64,
    /// `phi_b` \[rad/s\] (default 1e-3).
    pub phi_b: f64,
    /// `eps_e` \[rad\] (default 1e-4).
    pub eps_e: f64,
    /// `eps_s` \[rad/s\] (default 1e-3).
    pub eps_s: f64,
    /// Time constant `tau_p` of the `p` filter \[s\] (default 0.02).
    pub tau_p: f64,
    /// Scale `E1` of the fuzzy input `sat(e / E1)` \[rad\] (default 0.01).
    pub e1: f64,
    /// Scale `E2` of the fuzzy input `sat(w_tip / E2)` \[m\] (default 1e-4).
    pub e2: f64,
    /// Paper law: `Lambda_22` (default 10).
    pub lambda2: f64,
    /// Paper law: `K_gain_22` (default 10).
    pub k2: f64,
    /// Paper law: robust bound `rho_xi` (default 25963; 0 turns it off).
    pub rho_xi: f64,
    /// Tip-rate law: `gamma` of the tip-rate term \[rad/m\] (default 2).
    pub gamma: f64,
    /// Tip-rate law: the fraction `beta` of `|s|` one held step may remove, in `(0, 1)`
    /// (default 0.5).
    pub reaching_fraction: f64,
    /// Tip-rate law: the plants the robust gain covers (default [`UncertaintyBox::default`]).
    pub uncertainty: UncertaintyBox,
    /// The controller's nominal plant (default paper Table 1, `N = 1`).
    pub nominal: ArmParameters,
    /// Reference trajectory (default bump).
    pub trajectory: TrajectoryKind,
    /// Bump shape (docs/model.md, section 'Bump').
    pub bump: BumpShape,
    /// Sine shape (docs/model.md, section 'Windowed sine').
    pub sine: SineShape,
}

impl Default for ControllerParameters {
    fn default() -> Self {
        Self {
            law: Law::Collocated,
            fuzzy: true,
            p_fixed: 0.75,
            r_fixed: 0.5,
            lambda: 10.0,
            k: 10.0,
            k_b: 3.0,
            phi_b: 1e-3,
            eps_e: 1e-4,
            eps_s: 1e-3,
            tau_p: 0.02,
            e1: 0.01,
            e2: 1e-4,
            lambda2: 10.0,
            k2: 10.0,
            rho_xi: 25963.0,
            gamma: 2.0,
            reaching_fraction: 0.5,
            uncertainty: UncertaintyBox::default(),
            nominal: ArmParameters::default(),
            trajectory: TrajectoryKind::Bump,
            bump: BumpShape::default(),
            sine: SineShape::default(),
        }
    }
}

/// Why the tip-rate law refuses more than one modelled mode ([`ControllerError::TipRateModes`]).
pub const TIP_RATE_MODES_REASON: &str = "the law is designed for one modelled mode; with more, \
     its tip-rate term anti-damps the second mode on the sliding surface and the loop is unstable";

/// Why a controller could not be built, or a state not restored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// A controller parameter is outside its range. `parameter` is the field
    /// name of [`ControllerParameters`] (`"bump.duration"` for nested ones).
    #[error("invalid controller parameter {parameter} = {value}: {reason}")]
    InvalidParameter {
        /// The field name of [`ControllerParameters`] that is out of range.
        parameter: &'static str,
        /// The value it was given, in the field's unit.
        value: f64,
        /// The range it must lie in, for example `"must be in (0.5, 1]"`.
        reason: &'static str,
    },
    /// A parameter of the nominal plant is outside its range (its
    /// `parameter` is the name flexlink-model uses, e.g. `"L"`).
    #[error(
        "invalid nominal plant parameter nominal.{} = {}: {}",
        .0.parameter,
        .0.value,
        .0.reason
    )]
    InvalidNominal(ParameterError),
    /// A serialised state has the wrong length or layout.
    #[error("invalid controller state: {reason}")]
    InvalidState {
        /// What is wrong with the words, for example `"unknown layout tag"`.
        reason: &'static str,
    },
    /// The tip-rate gain reverses the sign of the input gain of `s` at some plant of the
    /// uncertainty box: `1 - gamma G` is the factor there.
    #[error(
        "invalid controller parameter gamma = {gamma}: 1 - gamma G = {factor} <= 0 at a plant of \
         the uncertainty box (the tip-rate term would reverse the sign of the input gain of s); \
         lower gamma"
    )]
    TipRateSign {
        /// The tip-rate gain `gamma` that was asked for \[rad/m\].
        gamma: f64,
        /// The factor `1 - gamma G` (dimensionless, `<= 0`) at the first plant checked (the
        /// corners of the uncertainty box, then the nominal plant) where it is not positive.
        factor: f64,
    },
    /// The tip-rate law with more than one modelled mode
    /// ([`ControllerParameters::check_tip_rate_design`]): its tip-rate term anti-damps the
    /// second mode on the sliding surface, so the loop its design describes is unstable.
    #[error(
        "invalid controller parameter nominal.n_modes = {n_modes} with law = 2 (tip-rate): \
         {TIP_RATE_MODES_REASON} (docs/model.md, section 'Tip-rate sliding variable'); set \
         nominal.n_modes = 1"
    )]
    TipRateModes {
        /// The nominal `n_modes` that was asked for (`> 1`).
        n_modes: usize,
    },
}

impl ControllerError {
    /// Name of the offending parameter, if the error is about one
    /// (nominal ones prefixed with `nominal.`).
    pub fn parameter(&self) -> Option<String> {
        match self {
            Self::InvalidParameter { parameter, .. } => Some((*parameter).to_string()),
            Self::InvalidNominal(err) => Some(format!("nominal.{}", err.parameter)),
            Self::TipRateSign { .. } => Some("gamma".to_string()),
            Self::TipRateModes { .. } => Some("nominal.n_modes".to_string()),
            Self::InvalidState { .. } => None,
        }
    }
}

impl From<ParameterError> for ControllerError {
    fn from(err: ParameterError) -> Self {
        Self::InvalidNominal(err)
    }
}

fn check(
    parameter: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), ControllerError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ControllerError::InvalidParameter {
            parameter,
            value,
            reason,
        })
    }
}

impl ControllerParameters {
    /// Checks every range; the error names the first offending parameter.
    /// All values must be finite; `p_fixed` in `(0.5, 1]` (docs/model.md,
    /// section 'Default gains', and erratum E5), `r_fixed` in `(0, 1]`; `lambda`, `k`, `lambda2`,
    /// `k2`, `phi_b`, `eps_e`, `eps_s`, `tau_p`, `e1`, `e2` `> 0`; `k_b` and
    /// `rho_xi` `>= 0` (0 turns the term off); trajectory durations `> 0`,
    /// frequency `>= 0`; the nominal plant as flexlink-model checks it.
    pub fn validate(&self) -> Result<(), ControllerError> {
        const POSITIVE: &str = "must be finite and > 0";
        const NON_NEGATIVE: &str = "must be finite and >= 0";
        check(
            "p_fixed",
            self.p_fixed,
            self.p_fixed > 0.5 && self.p_fixed <= 1.0,
            "must be in (0.5, 1]",
        )?;
        check(
            "r_fixed",
            self.r_fixed,
            self.r_fixed > 0.0 && self.r_fixed <= 1.0,
            "must be in (0, 1]",
        )?;
        for (name, value) in [
            ("lambda", self.lambda),
            ("k", self.k),
            ("phi_b", self.phi_b),
            ("eps_e", self.eps_e),
            ("eps_s", self.eps_s),
            ("tau_p", self.tau_p),
            ("e1", self.e1),
            ("e2", self.e2),
            ("lambda2", self.lambda2),
            ("k2", self.k2),
            ("bump.duration", self.bump.duration),
            ("sine.window", self.sine.window),
        ] {
            check(name, value, value > 0.0, POSITIVE)?;
        }
        for (name, value) in [
            ("k_b", self.k_b),
            ("rho_xi", self.rho_xi),
            ("sine.frequency", self.sine.frequency),
            ("gamma", self.gamma),
            ("uncertainty.payload", self.uncertainty.payload),
            ("uncertainty.damping", self.uncertainty.damping),
        ] {
            check(name, value, value >= 0.0, NON_NEGATIVE)?;
        }
        check(
            "reaching_fraction",
            self.reaching_fraction,
            self.reaching_fraction > 0.0 && self.reaching_fraction < 1.0,
            "must be in (0, 1)",
        )?;
        for (name, value) in [
            ("uncertainty.length", self.uncertainty.length),
            ("uncertainty.stiffness", self.uncertainty.stiffness),
        ] {
            check(
                name,
                value,
                (0.0..1.0).contains(&value),
                "must be in [0, 1)",
            )?;
        }
        for (name, value) in [
            ("bump.amplitude", self.bump.amplitude),
            ("bump.start", self.bump.start),
            ("sine.amplitude", self.sine.amplitude),
            ("sine.start", self.sine.start),
        ] {
            check(name, value, true, "must be finite")?;
        }
        self.nominal.validate()?;
        Ok(())
    }

    /// Refuses a tip-rate design (`law` = [`Law::TipRate`]) with more than one modelled mode
    /// (`nominal.n_modes > 1`); every other configuration passes.
    ///
    /// The tip-rate term `gamma sum_i qd_i` of `s` damps mode `i` on the sliding surface by
    /// about `gamma bv_i lambda' omega_i^2 / (2 Mee_ii (lambda'^2 + omega_i^2))` \[1/s\]
    /// (docs/model.md, section 'Tip-rate sliding variable'). With tip-normalised modes `bv_2`
    /// is negative, so the term anti-damps the second mode: at the default gains the zero
    /// dynamics of `s` grow at +16.6 /s near 127 Hz for `N_hat = 2` without any sampling, and
    /// the sampled loop follows them. The FMU calls this at initialization; [`Controller::new`]
    /// does not, so that the stability analysis can still build and linearise such a loop to
    /// show why it is refused.
    pub fn check_tip_rate_design(&self) -> Result<(), ControllerError> {
        if self.law == Law::TipRate && self.nominal.n_modes > 1 {
            return Err(ControllerError::TipRateModes {
                n_modes: self.nominal.n_modes,
            });
        }
        Ok(())
    }
}

/// What the controller measures on the plant at one communication point. `repr(C)`: the
/// fields lie in declaration order, the order of the FMU's inputs, so that a Set of all of them
/// writes one block.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct Measurement {
    /// Hub angle \[rad\].
    pub theta: f64,
    /// Hub rate \[rad/s\].
    pub theta_dot: f64,
    /// Modal coordinates (entries beyond the nominal `N` are ignored).
    pub q: Modal,
    /// Modal rates.
    pub q_dot: Modal,
    /// Tip deflection `w_tip` \[m\] (fuzzy input, docs/model.md, section 'Fuzzy scheduler').
    pub w_tip: f64,
}

/// Reference given as inputs, used when the trajectory is
/// [`TrajectoryKind::External`].
pub type ExternalReference = Reference;

/// Number of words of [`Outputs::to_words`].
pub const OUTPUT_WORDS: usize = 22;

/// Everything the controller computes at one communication point.
///
/// `repr(C)` with the eleven values a co-simulation master reads at every communication point
/// first, side by side in the order it reads them (`theta_d` to `band`), so that the FMU's
/// layer copies them as one block; the order of the serialised words is that of
/// [`Outputs::to_words`], not this one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct Outputs {
    /// Time of the sample \[s\].
    pub time: f64,
    /// Reference angle `theta_d` \[rad\].
    pub theta_d: f64,
    /// Reference rate `theta_d_dot` \[rad/s\].
    pub theta_d_dot: f64,
    /// Hub torque to hold over the next step \[N m\].
    pub u: f64,
    /// Surface exponent `p = p_f` in use (filter state).
    pub p: f64,
    /// Reaching exponent `r`.
    pub r: f64,
    /// Nominal `m_hat = m_eff` on the measured state.
    pub m_hat: f64,
    /// Sliding variable (paper law: first channel `s_1`).
    pub s: f64,
    /// Lyapunov function the controller can compute: `s^2/2` (collocated);
    /// `1/2 s^T M_hat s` with the nominal `M` (paper law).
    pub v: f64,
    /// Paper law: second sliding variable `s_2` (0 for the collocated law).
    pub s2: f64,
    /// Paper law: `tau_2`, the torque the flexible coordinate would need but
    /// cannot get (0 for the collocated law).
    pub tau2_unapplied: f64,
    /// The band outside which `V` is claimed to decrease at every sample \[rad/s\]:
    /// `max(eps_s, phi_b)` for the collocated and paper laws; the tip-rate law's
    /// quasi-sliding band ([`crate::law::TipRateLaw::band`]).
    pub band: f64,
    /// Reference acceleration `theta_d_ddot` \[rad/s^2\].
    pub theta_d_ddot: f64,
    /// Tracking error `e = theta - theta_d` of the measured hub angle \[rad\].
    pub e: f64,
    /// Its rate `e_dot = theta_dot - theta_d_dot` \[rad/s\].
    pub e_dot: f64,
    /// Scheduled `p_fuzzy` held over the next step (or `p_fixed`).
    pub p_scheduled: f64,
    /// `p_f' = (p_scheduled - p) / tau_p`.
    pub p_rate: f64,
    /// `alpha` of `V_dot <= -alpha V^n` (docs/model.md, section 'Finite-time bounds';
    /// see the crate docs for `c`).
    pub alpha: f64,
    /// `n = (1 + r)/2`.
    pub n: f64,
    /// Nominal `h_hat` on the measured state.
    pub h_hat: f64,
    /// Reference acceleration `a_r` (paper law: first channel).
    pub a_r: f64,
    /// Tip-rate law: the robust gain `k_robust` of this sample \[rad/s^2\]; `k_b` otherwise.
    pub k_robust: f64,
}

impl Outputs {
    /// The fields in declaration order.
    pub fn to_words(&self) -> [f64; OUTPUT_WORDS] {
        [
            self.time,
            self.u,
            self.theta_d,
            self.theta_d_dot,
            self.theta_d_ddot,
            self.e,
            self.e_dot,
            self.s,
            self.v,
            self.p,
            self.p_scheduled,
            self.p_rate,
            self.r,
            self.alpha,
            self.n,
            self.m_hat,
            self.h_hat,
            self.a_r,
            self.s2,
            self.tau2_unapplied,
            self.band,
            self.k_robust,
        ]
    }

    /// Inverse of [`Outputs::to_words`].
    pub fn from_words(w: &[f64; OUTPUT_WORDS]) -> Self {
        Self {
            time: w[0],
            u: w[1],
            theta_d: w[2],
            theta_d_dot: w[3],
            theta_d_ddot: w[4],
            e: w[5],
            e_dot: w[6],
            s: w[7],
            v: w[8],
            p: w[9],
            p_scheduled: w[10],
            p_rate: w[11],
            r: w[12],
            alpha: w[13],
            n: w[14],
            m_hat: w[15],
            h_hat: w[16],
            a_r: w[17],
            s2: w[18],
            tau2_unapplied: w[19],
            band: w[20],
            k_robust: w[21],
        }
    }
}

/// First word of a serialised state: layout tag, bumped when it changes.
pub const STATE_TAG: f64 = 7_301_002.0;

/// Number of words of [`Controller::to_words`]: tag, initialised flag, outputs.
pub const STATE_WORDS: usize = 2 + OUTPUT_WORDS;

/// The sampled-data controller (semantics in the crate documentation).
#[derive(Debug, Clone)]
pub struct Controller {
    params: ControllerParameters,
    nominal: ArmModel,
    collocated_gains: CollocatedGains,
    paper_gains: PaperGains,
    paper_nominal: PaperNominal,
    tip_rate_gains: TipRateGains,
    /// Tip-rate law: the model-error bound over the uncertainty box, and `G_hat`.
    tip_rate_bound: Option<(ModelErrorBound, f64)>,
    /// The `p` filter's decay over the last step: `(h, exp(-h / tau_p))`, so that a constant
    /// step computes the exponential once (not part of the state: a function of `h` alone).
    filter_decay: (f64, f64),
    initialized: bool,
    last: Outputs,
}

impl Controller {
    /// Validates `params` and builds the nominal model.
    pub fn new(params: ControllerParameters) -> Result<Self, ControllerError> {
        params.validate()?;
        let nominal = ArmModel::new(&params.nominal)?;
        let paper_nominal = PaperNominal::from_model(&nominal);
        let collocated_gains = CollocatedGains::new(
            params.lambda,
            params.k,
            params.k_b,
            params.phi_b,
            params.eps_e,
            params.eps_s,
        );
        let tip_rate_bound = match params.law {
            Law::TipRate => {
                let bound = ModelErrorBound::new(&nominal, params.gamma, &params.uncertainty)
                    .map_err(|e| match e {
                        BoundError::Corner(e) => ControllerError::InvalidNominal(e),
                        BoundError::InputGainSign(factor) => ControllerError::TipRateSign {
                            gamma: params.gamma,
                            factor,
                        },
                    })?;
                Some((bound, tip_coupling(&nominal, nominal.n_modes())))
            }
            Law::Collocated | Law::Paper => None,
        };
        Ok(Self {
            collocated_gains,
            tip_rate_gains: TipRateGains {
                collocated: collocated_gains,
                gamma: params.gamma,
                reaching_fraction: params.reaching_fraction,
            },
            tip_rate_bound,
            paper_gains: PaperGains {
                lambda: [params.lambda, params.lambda2],
                k: [params.k, params.k2],
                rho_xi: params.rho_xi,
                eps_e: params.eps_e,
                eps_s: params.eps_s,
            },
            paper_nominal,
            params,
            nominal,
            filter_decay: (f64::NAN, f64::NAN),
            initialized: false,
            last: Outputs::default(),
        })
    }

    /// The parameters.
    pub fn parameters(&self) -> &ControllerParameters {
        &self.params
    }

    /// The nominal plant model.
    pub fn nominal(&self) -> &ArmModel {
        &self.nominal
    }

    /// Whether [`Controller::initialize`] (or a first step) has run.
    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// The outputs of the last `initialize` or `step`.
    pub fn outputs(&self) -> &Outputs {
        &self.last
    }

    /// The reference at time `t`.
    #[inline]
    pub fn reference(&self, t: f64, external: &ExternalReference) -> Reference {
        match self.params.trajectory {
            TrajectoryKind::Bump => self.params.bump.sample(t),
            TrajectoryKind::Sine => self.params.sine.sample(t),
            TrajectoryKind::External => *external,
        }
    }

    /// `u` at the start time `t0` from the inputs at `t0`; the `p` filter
    /// starts at the scheduled value of these inputs (or `p_fixed`).
    pub fn initialize(
        &mut self,
        t0: f64,
        measurement: &Measurement,
        external: &ExternalReference,
    ) -> Outputs {
        let reference = self.reference(t0, external);
        let e = measurement.theta - reference.theta_d;
        let (p_scheduled, r) = self.schedule(e, measurement.w_tip);
        self.last = self.evaluate(
            t0,
            0.0,
            measurement,
            &reference,
            p_scheduled,
            p_scheduled,
            r,
        );
        self.initialized = true;
        self.last
    }

    /// One communication step `[tc, tc + h]`. `measurement` is the plant at
    /// `tc + h` (Gauss-Seidel: the plant was stepped first with the held `u`).
    /// The `p` filter is advanced exactly over the step with the `p_fuzzy`
    /// scheduled at `tc` held; then `p_fuzzy`, `r` and `u` are computed for
    /// `tc + h`. A negative or NaN `h` counts as 0. Before any
    /// `initialize`, this initialises at `tc + h` instead.
    #[inline]
    pub fn step(
        &mut self,
        tc: f64,
        h: f64,
        measurement: &Measurement,
        external: &ExternalReference,
    ) -> Outputs {
        let h = h.max(0.0);
        let t = tc + h;
        if !self.initialized {
            return self.initialize(t, measurement, external);
        }
        let held = self.last.p_scheduled;
        let decay = self.filter_decay(h);
        let p = held + (self.last.p - held) * decay;
        let reference = self.reference(t, external);
        let e = measurement.theta - reference.theta_d;
        let (p_scheduled, r) = self.schedule(e, measurement.w_tip);
        self.last = self.evaluate(t, h, measurement, &reference, p, p_scheduled, r);
        self.last
    }

    /// The `p` filter's decay `exp(-h / tau_p)` over a step `h >= 0`, recomputed only when `h`
    /// differs from the last step's.
    #[inline]
    fn filter_decay(&mut self, h: f64) -> f64 {
        let (last_h, last_decay) = self.filter_decay;
        if h == last_h {
            return last_decay;
        }
        let decay = (-h / self.params.tau_p).exp();
        self.filter_decay = (h, decay);
        decay
    }

    /// `(p_fuzzy, r)` for error `e` and tip deflection `w_tip`, or the fixed
    /// exponents.
    #[inline]
    fn schedule(&self, e: f64, w_tip: f64) -> (f64, f64) {
        if self.params.fuzzy {
            let (x1, x2) = fuzzy_inputs(e, w_tip, self.params.e1, self.params.e2);
            let scheduled = schedule(x1, x2);
            (scheduled.p, scheduled.r)
        } else {
            (self.params.p_fixed, self.params.r_fixed)
        }
    }

    /// The outputs at `t` for the measurement `m`; `h` is the step the torque will be held
    /// for (0 when unknown, at initialization).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn evaluate(
        &self,
        t: f64,
        h: f64,
        m: &Measurement,
        reference: &Reference,
        p: f64,
        p_scheduled: f64,
        r: f64,
    ) -> Outputs {
        // The same arithmetic as `reduced`, with the free modal accelerations the tip-rate law
        // needs kept.
        let (reduced, free) =
            self.nominal
                .reduced_and_free_modal_acceleration(&m.q, m.theta_dot, &m.q_dot);
        let e = m.theta - reference.theta_d;
        let e_dot = m.theta_dot - reference.theta_d_dot;
        let p_rate = (p_scheduled - p) / self.params.tau_p;
        let n = 0.5 * (1.0 + r);
        let mut out = Outputs {
            time: t,
            theta_d: reference.theta_d,
            theta_d_dot: reference.theta_d_dot,
            theta_d_ddot: reference.theta_d_ddot,
            e,
            e_dot,
            p,
            p_scheduled,
            p_rate,
            r,
            n,
            m_hat: reduced.m_eff,
            h_hat: reduced.h,
            band: self.params.eps_s.max(self.params.phi_b),
            k_robust: self.params.k_b,
            ..Outputs::default()
        };
        match self.params.law {
            Law::Collocated => {
                let law = collocated(
                    &self.collocated_gains,
                    &CollocatedInputs {
                        e,
                        e_dot,
                        theta_d_ddot: reference.theta_d_ddot,
                        p,
                        p_rate,
                        r,
                        m_hat: reduced.m_eff,
                        h_hat: reduced.h,
                    },
                );
                out.u = law.u;
                out.s = law.sliding_variable;
                out.a_r = law.a_r;
                out.v = 0.5 * law.sliding_variable * law.sliding_variable;
                out.alpha = n.exp2() * self.params.k;
            }
            Law::TipRate => self.evaluate_tip_rate(h, m, reference, &free, &mut out),
            Law::Paper => {
                let law = paper(
                    &self.paper_gains,
                    &self.paper_nominal,
                    &PaperInputs {
                        theta_dot: m.theta_dot,
                        q: m.q[0],
                        q_dot: m.q_dot[0],
                        e,
                        e_dot,
                        theta_d_dot: reference.theta_d_dot,
                        theta_d_ddot: reference.theta_d_ddot,
                        p,
                        r,
                    },
                );
                let [s1, s2] = law.sliding_variable;
                let mass = self.paper_nominal.mass_matrix(m.q[0]);
                out.u = law.tau[0];
                out.tau2_unapplied = law.tau[1];
                out.s = s1;
                out.s2 = s2;
                out.a_r = law.a_r[0];
                out.v = 0.5
                    * (mass[0][0] * s1 * s1 + 2.0 * mass[0][1] * s1 * s2 + mass[1][1] * s2 * s2);
                let half_trace = 0.5 * (mass[0][0] + mass[1][1]);
                let half_gap = 0.5 * (mass[0][0] - mass[1][1]);
                let m_max = half_trace + half_gap.hypot(mass[0][1]);
                out.alpha = self.params.k.min(self.params.k2) * (2.0 / m_max).powf(n);
            }
        }
        out
    }

    /// The tip-rate law on `m` into `out` (which holds the reference, errors, exponents and
    /// the nominal `m_hat`, `h_hat` already); `free` are the nominal model's free modal
    /// accelerations `Mee^-1 (thd^2 D q - K q - Cs qd)`. `m_hat` becomes the inertia of the
    /// sliding dynamics `m_s_hat = m_eff_hat / (1 - gamma G_hat)`.
    #[inline]
    fn evaluate_tip_rate(
        &self,
        h: f64,
        m: &Measurement,
        reference: &Reference,
        free: &Modal,
        out: &mut Outputs,
    ) {
        let Some((bound, tip_coupling)) = &self.tip_rate_bound else {
            return;
        };
        let n_modes = self.nominal.n_modes();
        let tip_rate_measured: f64 = m.q_dot.iter().take(n_modes).sum();
        let free_tip_acceleration: f64 = free.iter().take(n_modes).sum();
        let collocated = CollocatedInputs {
            e: out.e,
            e_dot: out.e_dot,
            theta_d_ddot: reference.theta_d_ddot,
            p: out.p,
            p_rate: out.p_rate,
            r: out.r,
            m_hat: out.m_hat,
            h_hat: out.h_hat,
        };
        let law = tip_rate(
            &self.tip_rate_gains,
            &TipRateInputs {
                collocated,
                tip_rate: tip_rate_measured,
                tip_coupling: *tip_coupling,
                free_tip_acceleration,
                step: h,
            },
            |a| bound.robust_gain(self.params.k_b, m.theta_dot, &m.q, &m.q_dot, a),
        );
        out.u = law.u;
        out.s = law.sliding_variable;
        out.a_r = law.a_r;
        out.v = 0.5 * law.sliding_variable * law.sliding_variable;
        out.alpha = out.n.exp2() * self.params.k;
        out.m_hat = law.m_s;
        out.band = law.band;
        out.k_robust = law.k_robust;
    }

    /// Writes the complete dynamic state (tag, initialised flag, the last
    /// outputs, which hold the time, the filter state `p` and the held
    /// `p_scheduled`) into `words`, allocation-free.
    pub fn write_words(&self, words: &mut [f64; STATE_WORDS]) {
        words[0] = STATE_TAG;
        words[1] = if self.initialized { 1.0 } else { 0.0 };
        words[2..].copy_from_slice(&self.last.to_words());
    }

    /// The complete dynamic state as [`STATE_WORDS`] words.
    pub fn to_words(&self) -> Vec<f64> {
        let mut words = [0.0; STATE_WORDS];
        self.write_words(&mut words);
        words.to_vec()
    }

    /// Restores a state written by [`Controller::to_words`] of a controller
    /// with the same parameters (parameters are not part of the state).
    pub fn set_from_words(&mut self, words: &[f64]) -> Result<(), ControllerError> {
        if words.len() != STATE_WORDS {
            return Err(ControllerError::InvalidState {
                reason: "wrong number of words",
            });
        }
        if words[0] != STATE_TAG {
            return Err(ControllerError::InvalidState {
                reason: "unknown layout tag",
            });
        }
        let initialized = match words[1] {
            0.0 => false,
            1.0 => true,
            _ => {
                return Err(ControllerError::InvalidState {
                    reason: "initialised flag is neither 0 nor 1",
                })
            }
        };
        let mut outputs = [0.0; OUTPUT_WORDS];
        outputs.copy_from_slice(&words[2..]);
        self.initialized = initialized;
        self.last = Outputs::from_words(&outputs);
        Ok(())
    }
}

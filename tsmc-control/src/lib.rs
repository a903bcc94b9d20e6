//! Fuzzy terminal sliding mode control of one flexible link: the math of the
//! FuzzyTSMC controller, without any FMI. The design reference is
//! `docs/model.md` in this repository; the section names below are its sections.
//!
//! - [`power`]: the C1-regularised signed power `S_a(x)` and its derivatives
//!   in `x` and in `a` (section 'Regularised signed power').
//! - [`trajectory`]: bump, windowed sine and external references (section
//!   'Trajectories and disturbance').
//! - [`fuzzy`]: the Mamdani scheduler of `p` and `r` (section 'Fuzzy scheduler'), literal
//!   oracle and exact fast form.
//! - [`law`]: the collocated law (section 'Collocated law') and the paper law (section
//!   'Paper law').
//! - [`controller`]: parameters, validation and the sampled-data
//!   [`Controller`] that an FMU wraps one to one.
//!
//! # Sampled-data semantics (choices made here)
//!
//! The controller is a discrete system sampled at the communication points.
//! [`Controller::initialize`] computes `u(t0)` from the inputs at `t0`, with
//! the `p` filter started at the scheduled value of those inputs, so
//! `p_f'(t0) = 0`. [`Controller::step`]`(tc, h, ..)` receives the plant's
//! measurement at `tc + h` (Gauss-Seidel: the plant was advanced first with
//! `u` held) and
//!
//! 1. advances the filter `p_f' = (p_fuzzy - p_f)/tau_p` exactly over
//!    `[tc, tc + h]` with the `p_fuzzy` scheduled at `tc` held (zero-order
//!    hold, like `u`): `p_f(tc+h) = p_fuzzy(tc) + (p_f(tc) - p_fuzzy(tc))
//!    exp(-h/tau_p)`. This is the filter the continuous law sees between
//!    samples, so it is exact, stable for any `h`, and keeps `p_f` inside the
//!    convex hull of the scheduled values (`[0.54, 0.96]`);
//! 2. schedules `p_fuzzy(tc+h)`, `r(tc+h)` from `e(tc+h)`, `w_tip(tc+h)`;
//! 3. evaluates the law at `tc + h` with `p = p_f(tc+h)` and
//!    `p_f' = (p_fuzzy(tc+h) - p_f(tc+h))/tau_p`, the filter rate over the
//!    coming step, which is what the `-lambda (dS_p/dp) p_f'` term of `a_r`
//!    must compensate while `u` is held.
//!
//! The reported `p` is `p_f`, the exponent in the reported `s`; a verifier
//! recomputing `s` from the true plant state, `theta_d`, `p` and `lambda`
//! gets the controller's `s` when the measurement is exact.
//!
//! # What `alpha` means here
//!
//! Section 'Finite-time bounds' gives `alpha = 2^n c k` with `c = inf(m_hat/m)`. The
//! controller only knows its nominal model, so it reports `c = 1`
//! (`alpha = 2^n k`, exact when the nominal equals the plant); a verifier
//! that knows the true plant recomputes `c`. For the paper law the
//! controller reports `alpha = min(k, k2) (2/m_bar)^n` (erratum E10) with
//! `m_bar` the largest eigenvalue of its nominal `M(q)`, and `V` is
//! `1/2 s^T M_hat s` with the nominal `M`.
//!
//! # Paper law
//!
//! `eta0 = [I0, D_11, bv_1, K_11]` comes from the first mode of the nominal
//! model, `q = q_1`; both channels use the same `p`, `r`, `eps_e`, `eps_s`.
//! It uses the same filtered `p` signal as the collocated law (so the
//! reported `p` is the one in `s`) but, as the paper, no `dp/dt` term (E13).
//! Only `tau_1` is applied; `tau_2` is reported as `tau2_unapplied`. The
//! regressor of section 'Paper law' assumes `Mee = D` (no payload rotary inertia); the
//! reported `V` uses the nominal `Mee`.
//!
//! With the paper's `rho_xi = 25963` the sampled loop diverges within a few
//! steps at any practical `h` (tested at 1e-4 s; also seen at 1e-5 and
//! 1e-6 s): the robust term adds about `rho_xi a_r1` to the hub torque, and
//! `a_r1 = -lambda S_p'(e) e_dot`, so one held step multiplies `e_dot` by
//! about `rho_xi lambda S_p'(e) h / m_eff` (~1e6 at 1e-4 s). The controller
//! does not clip anything: it reports the huge or non-finite `u`. With
//! `rho_xi = 0` the law runs, and `s2` alternates sign each sample without
//! converging (`tests/closed_loop.rs`).
//!
//! # Gains
//!
//! `k_b = 0` and `rho_xi = 0` are accepted: they turn the boundary-layer
//! and the robust terms off; every other gain must be `> 0`.

#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod controller;
pub mod fuzzy;
pub mod law;
pub mod power;
pub mod robust;
pub mod trajectory;

pub use controller::{
    Controller, ControllerError, ControllerParameters, ExternalReference, Law, Measurement,
    Outputs, OUTPUT_WORDS, STATE_TAG, STATE_WORDS, TIP_RATE_MODES_REASON,
};
pub use fuzzy::{schedule, schedule_literal, Schedule};
pub use trajectory::{BumpShape, Reference, SineShape, TrajectoryKind};

//! Live verification of the controller's claims (docs/verification.md).
//!
//! A [`Verifier`] takes one [`Observation`] per communication point — the
//! plant's true state and the controller's outputs — recomputes the sliding
//! variable `s` and the Lyapunov function `V` from the plant's state and the
//! controller's `theta_d`, `theta_d_dot`, `p` and the settings' `lambda`
//! (collocated: `s = e_dot + lambda S_p(e)`, `V = s^2/2`, docs/model.md, section
//! 'Collocated law'; paper law: `s = e_dot + Lambda S_p(e)` with `e = [theta - theta_d, q_1]`,
//! `V = 1/2 s^T M s` with the true `M` block, section 'Paper law'), and evaluates, in
//! one streaming pass (O(1) per observation):
//!
//! - [`lyapunov_decrease`]: `V(t_k+1) <= V(t_k)` while `|s(t_k)| > eps_s`;
//! - [`finite_time_rate`]: the integrated `V_dot <= -alpha V^n` per step
//!   while `|s| > max(eps_s, phi_b)`;
//! - [`reaching`]: `reaching_time` against `t_r`, `sliding_time` against `t_s`;
//! - [`s_consistency`]: the reported `s` against the recomputed one;
//! - [`tracking`]: `tracking_bounded`, `max |e|` after the settle time within
//!   `tracking_tolerance` (a run-level check);
//! - [`vibration`]: `vibration_decay`, the fitted growth rate of the plant's elastic energy
//!   after the settle time (a run-level check of the whole state);
//! - [`bounds`]: `torque_bounded` and `deflection_bounded`, `max |u|` and `max |w_tip|` within
//!   bounds a general system declares (not applicable when it declares none).
//!
//! Each check declares the variables it reads ([`needs()`]); in a general system
//! ([`crate::system`]) a check whose variables are absent is reported as not applicable.
//!
//! The exact inequalities and tolerances are in each module. Summary figures
//! ([`Verification::figures`]): `samples`, `duration`,
//! `max_abs_e_after_settle`, `rms_e_after_settle` (over `t >= settle_time`),
//! `max_abs_w_tip`, `max_abs_w_tip_after_settle`, `max_abs_u`, `control_effort_u2_integral` (`sum u_k^2 dt`,
//! `u` held), `chattering_u_variation_per_s` (total variation of `u` over
//! the duration), `min_v`, `final_abs_s`, `v_increases` (all samples),
//! `max_v_increase_ratio` (largest `V(t_k+1)/V(t_k)` where the decrease is
//! checked), `reaching_time`, `reaching_time_bound`, `c_min`; paper law also
//! `max_abs_s2`, `max_abs_tau2_unapplied`. Non-finite figures (a bound that
//! is infinite, a phase never reached) serialise as JSON `null`.

pub mod bounds;
pub mod check;
pub mod finite_time_rate;
pub mod lyapunov_decrease;
pub mod needs;
pub mod observation;
pub mod reaching;
pub mod run_figures;
pub mod s_consistency;
pub mod sample;
pub mod settings;
pub mod sliding_variable;
pub mod tracking;
pub mod verifier;
pub mod vibration;

pub use check::{Check, Violation, MAX_RECORDED_VIOLATIONS};
pub use needs::needs;
pub use observation::Observation;
pub use settings::{Law, VerifierSettings};
pub use verifier::{Verification, Verifier};

//! FlexibleLink as a Model Exchange FMU through its C functions: the derivatives are the
//! model's right-hand side with the built-in disturbance at the time of `fmi2SetTime`, and
//! `fmi2GetDirectionalDerivative` equals central finite differences of `fmi2GetDerivatives`
//! and `fmi2GetReal` to 1e-7 (relative to each row's scale) for N = 1..4 at random states, with
//! respect to every state and both inputs, in Model Exchange and in Co-Simulation.

use flexible_link::plant::continuous::STATES;
use flexible_link::variables::vr;
use flexible_link::DEFINITION;
use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::{ArmModel, ArmParameters, ArmState, MAX_MODES};
use fmi2_conformance::TestInstance;
use fmi2_export::sys::fmi2Status::{fmi2Discard, fmi2OK};
use fmi2_export::ValueReference;

/// splitmix64, deterministic.
struct Random(u64);

impl Random {
    fn symmetric(&mut self, scale: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        let unit = ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64;
        scale * (2.0 * unit - 1.0)
    }
}

/// The state vector's value references, in order, and their typical sizes.
fn states() -> Vec<(ValueReference, f64)> {
    let mut out = vec![(vr::THETA, 1.0), (vr::THETA_DOT, 1.0)];
    out.extend((0..4).map(|i| (vr::Q_1 + i, 1e-3)));
    out.extend((0..4).map(|i| (vr::Q_DOT_1 + i, 0.3)));
    out
}

fn model_exchange(n_modes: i32, beta_s: f64) -> TestInstance {
    let instance = TestInstance::model_exchange(&DEFINITION, "me").expect("instantiate");
    instance.set_integer("n_modes", n_modes).expect("n_modes");
    instance.set_real("beta_s", beta_s).expect("beta_s");
    instance.set_real("m_p", 0.01).expect("m_p");
    instance.set_integer("disturbance", 1).expect("disturbance");
    instance.initialize_model_exchange(0.0).expect("initialize");
    instance
}

#[test]
fn the_derivatives_are_the_right_hand_side_at_the_time_set() {
    let instance = model_exchange(2, 1e-3);
    let arm = ArmModel::new(&ArmParameters {
        n_modes: 2,
        beta_s: 1e-3,
        m_p: 0.01,
        ..ArmParameters::default()
    })
    .expect("arm");
    let s = ArmState {
        theta: 0.2,
        theta_dot: -0.05,
        q: [2e-5, -1e-6, 0.0, 0.0],
        q_dot: [1e-3, 2e-4, 0.0, 0.0],
    };
    let x = [
        s.theta,
        s.theta_dot,
        s.q[0],
        s.q[1],
        0.0,
        0.0,
        s.q_dot[0],
        s.q_dot[1],
        0.0,
        0.0,
    ];
    let t = 5.25;
    // tau_d_total is the disturbance at the time of the last fmi2SetTime, with the tau_d of
    // that moment: the inputs come first.
    instance.set_real("u", 2e-3).expect("u");
    instance.set_real("tau_d", -5e-4).expect("tau_d");
    assert_eq!(instance.set_time(t), fmi2OK);
    assert_eq!(instance.set_states(&x), fmi2OK);
    let torque = 2e-3 - 5e-4 + DisturbanceProfile::default().torque(t);
    let rate = arm.state_rate(&s, torque);
    let expected = [
        rate.theta,
        rate.theta_dot,
        rate.q[0],
        rate.q[1],
        0.0,
        0.0,
        rate.q_dot[0],
        rate.q_dot[1],
        0.0,
        0.0,
    ];
    let got = instance.derivatives(STATES).expect("derivatives");
    assert_eq!(
        got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        expected.map(f64::to_bits).to_vec(),
        "bit for bit"
    );
    assert_eq!(instance.get_real("tau_d_total"), Ok(torque - 2e-3));
}

#[test]
fn directional_derivatives_equal_central_differences_for_n_1_to_4() {
    let mut random = Random(2026);
    let states = states();
    let knowns: Vec<(ValueReference, f64)> = states
        .iter()
        .copied()
        .chain([(vr::U, 1e-2), (vr::TAU_D, 1e-2)])
        .collect();
    let derivatives: Vec<ValueReference> = (0..STATES as u32).map(|k| vr::DER_THETA + k).collect();
    let outputs = [
        vr::W_TIP,
        vr::X_TIP,
        vr::Y_TIP,
        vr::ENERGY,
        vr::MOMENTUM,
        vr::M_EFF,
        vr::ELASTIC_ENERGY,
        vr::Q_2,
    ];
    let unknowns: Vec<ValueReference> = derivatives.iter().copied().chain(outputs).collect();
    for n in 1..=MAX_MODES as i32 {
        for trial in 0..5 {
            let instance = model_exchange(n, 5e-4);
            let t = 2.0 + 6.0 * random.symmetric(0.5).abs();
            assert_eq!(instance.set_time(t), fmi2OK);
            let x: Vec<f64> = states
                .iter()
                .enumerate()
                .map(|(k, &(_, size))| {
                    // Inactive modes stay at 0, as a solver keeps them.
                    let mode = if k < 2 { 0 } else { (k - 2) % MAX_MODES + 1 };
                    if mode as i32 > n {
                        0.0
                    } else {
                        random.symmetric(size)
                    }
                })
                .collect();
            let inputs = [random.symmetric(1e-2), random.symmetric(1e-2)];
            let set = |x: &[f64], inputs: [f64; 2]| {
                assert_eq!(instance.set_states(x), fmi2OK);
                instance.set_real("u", inputs[0]).expect("u");
                instance.set_real("tau_d", inputs[1]).expect("tau_d");
            };
            set(&x, inputs);
            let mut exact = Vec::new();
            let mut central = Vec::new();
            for (column, &(known, size)) in knowns.iter().enumerate() {
                exact.push(
                    instance
                        .directional_derivative(&unknowns, &[known], &[size])
                        .expect("directional derivative"),
                );
                // Two steps, 1e-4 and 1e-2 of the typical size: the central difference of an
                // output that depends weakly on a state (m_eff on q) loses digits to rounding at
                // the small step, one that is strongly nonlinear to truncation at the large one;
                // the exact value must agree with one of them (a wrong one agrees with neither).
                let differences: Vec<Vec<f64>> = [1e-4, 1e-2]
                    .iter()
                    .map(|&step| {
                        let at = |sign: f64| {
                            let (mut x, mut inputs) = (x.clone(), inputs);
                            match column.checked_sub(STATES) {
                                None => x[column] += sign * step * size,
                                Some(i) => inputs[i] += sign * step * size,
                            }
                            set(&x, inputs);
                            instance.get_reals(&unknowns).expect("values")
                        };
                        let (plus, minus) = (at(1.0), at(-1.0));
                        plus.iter()
                            .zip(&minus)
                            .map(|(p, m)| (p - m) / (2.0 * step))
                            .collect()
                    })
                    .collect();
                central.push(differences);
                set(&x, inputs);
            }
            for (row, unknown) in unknowns.iter().enumerate() {
                let scale = exact.iter().map(|c| c[row].abs()).fold(0.0, f64::max);
                for column in 0..knowns.len() {
                    let e = exact[column][row];
                    let d: Vec<f64> = central[column].iter().map(|c| c[row]).collect();
                    assert!(
                        d.iter().any(|d| (e - d).abs() <= 1e-7 * scale),
                        "N = {n}, trial {trial}: d vr {unknown} / d vr {}: exact {e:e}, central {d:?}, scale {scale:e}",
                        knowns[column].0
                    );
                }
            }
        }
    }
}

#[test]
fn co_simulation_gives_the_same_directional_derivatives_after_a_step() {
    let cs = TestInstance::new(&DEFINITION, "cs").expect("instantiate");
    cs.set_real("theta_dot_start", 0.1).expect("start");
    cs.set_real("q_start[1]", 1e-4).expect("start");
    cs.initialize(0.0).expect("initialize");
    assert_eq!(cs.do_step(0.0, 1e-3), fmi2OK);
    // The Model Exchange instance at the Co-Simulation instance's state, default parameters
    // in both.
    let x: Vec<f64> = states()
        .iter()
        .map(|&(v, _)| cs.get_reals(&[v]).expect("state")[0])
        .collect();
    let me = TestInstance::model_exchange(&DEFINITION, "me").expect("instantiate");
    me.initialize_model_exchange(0.0).expect("initialize");
    assert_eq!(me.set_time(1e-3), fmi2OK);
    assert_eq!(me.set_states(&x), fmi2OK);
    let unknowns = [vr::DER_THETA_DOT, vr::DER_Q_DOT_1, vr::ENERGY];
    let knowns = [vr::Q_1, vr::THETA_DOT, vr::U];
    let direction = [1e-5, 0.01, 1e-3];
    assert_eq!(
        cs.directional_derivative(&unknowns, &knowns, &direction),
        me.directional_derivative(&unknowns, &knowns, &direction)
    );
}

#[test]
fn the_derivatives_conserve_the_energy_of_the_free_plant_exactly() {
    // dE/dt = (dE/dx) x' = (u + tau_d) theta_dot - q_dot^T Cs q_dot (docs/model.md, section
    // 'Invariants'): through fmi2GetDirectionalDerivative of the energy along fmi2GetDerivatives.
    let mut random = Random(7);
    for n in 1..=MAX_MODES as i32 {
        for (beta_s, u) in [(0.0, 0.0), (1e-3, 2e-3)] {
            let instance =
                TestInstance::model_exchange(&DEFINITION, "energy").expect("instantiate");
            instance.set_integer("n_modes", n).expect("n_modes");
            instance.set_real("beta_s", beta_s).expect("beta_s");
            instance.initialize_model_exchange(0.0).expect("initialize");
            instance.set_real("u", u).expect("u");
            let x: Vec<f64> = states()
                .iter()
                .enumerate()
                .map(|(k, &(_, size))| {
                    let mode = if k < 2 { 0 } else { (k - 2) % MAX_MODES + 1 };
                    if mode as i32 > n {
                        0.0
                    } else {
                        random.symmetric(size)
                    }
                })
                .collect();
            assert_eq!(instance.set_states(&x), fmi2OK);
            let dx = instance.derivatives(STATES).expect("derivatives");
            let vrs: Vec<ValueReference> = states().iter().map(|s| s.0).collect();
            let rate = instance
                .directional_derivative(&[vr::ENERGY], &vrs, &dx)
                .expect("energy rate")[0];
            let arm = ArmModel::new(&ArmParameters {
                n_modes: n as usize,
                beta_s,
                ..ArmParameters::default()
            })
            .expect("arm");
            let q_dot: [f64; MAX_MODES] = x[2 + MAX_MODES..].try_into().expect("four rates");
            let k_qd: Vec<f64> = (0..n as usize)
                .map(|i| {
                    (0..n as usize)
                        .map(|j| arm.stiffness()[i][j] * q_dot[j])
                        .sum()
                })
                .collect();
            let dissipation: f64 =
                beta_s * (0..n as usize).map(|i| q_dot[i] * k_qd[i]).sum::<f64>();
            let expected = u * x[1] - dissipation;
            // The size of the terms that cancel: sum_k |dE/dx_k dx_k|.
            let scale: f64 = vrs
                .iter()
                .zip(&dx)
                .map(|(&v, &d)| {
                    let term = instance.directional_derivative(&[vr::ENERGY], &[v], &[d]);
                    term.expect("term")[0].abs()
                })
                .sum();
            assert!(
                (rate - expected).abs() <= 1e-12 * scale,
                "N = {n}, beta_s = {beta_s}: dE/dt = {rate:e}, expected {expected:e}"
            );
        }
    }
}

#[test]
fn a_derivative_that_overflows_is_discarded_naming_it_and_the_instance_goes_on() {
    let instance = model_exchange(1, 0.0);
    let nx = STATES;
    // Finite states far outside the arm's range: the hub acceleration is inf - inf.
    assert_eq!(instance.set_states(&vec![1e300; nx]), fmi2OK);
    instance.take_lines();
    let mut dx = vec![0.0; nx];
    // SAFETY: `dx` holds `nx` writable elements.
    let status = unsafe {
        fmi2_export::model_exchange::fmi2GetDerivatives(instance.component(), dx.as_mut_ptr(), nx)
    };
    let lines = instance.take_lines();
    assert_eq!(status, fmi2Discard, "{dx:?} {lines:?}");
    assert!(
        matches!(lines.as_slice(), [line] if line.status == fmi2Discard
            && line.message.starts_with("fmi2GetDerivatives: derivatives[1] (der(theta_dot)) = ")
            && line.message.contains("is not finite")),
        "{lines:?}"
    );
    // Still in continuous-time mode: states within range give finite derivatives again.
    assert_eq!(instance.set_states(&vec![0.0; nx]), fmi2OK);
    let dx = instance.derivatives(nx).expect("finite derivatives");
    assert!(dx.iter().all(|v| v.is_finite()), "{dx:?}");
}

//! The exact directional derivative of the right-hand side (`ArmModel::state_rate_derivative`)
//! against central finite differences of `ArmModel::state_rate`, for N = 1..4 at random states
//! of random arms (payload and damping included), along every state and input direction.

use flexlink_model::{ArmModel, ArmParameters, ArmState, StateRate, MAX_MODES};

/// splitmix64: a small deterministic generator, so that a failure can be reproduced.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[-scale, scale]`.
    fn symmetric(&mut self, scale: f64) -> f64 {
        scale * (2.0 * self.next() - 1.0)
    }
}

/// The state as the vector `(theta, thd, q[0..n], qd[0..n])` and back.
fn to_vector(s: &StateRate, n: usize) -> Vec<f64> {
    let mut v = vec![s.theta, s.theta_dot];
    v.extend_from_slice(&s.q[..n]);
    v.extend_from_slice(&s.q_dot[..n]);
    v
}

fn from_vector(v: &[f64], n: usize) -> ArmState {
    let mut s = ArmState {
        theta: v[0],
        theta_dot: v[1],
        ..ArmState::default()
    };
    s.q[..n].copy_from_slice(&v[2..2 + n]);
    s.q_dot[..n].copy_from_slice(&v[2 + n..2 + 2 * n]);
    s
}

#[test]
fn directional_derivatives_equal_central_differences_to_1e_7_for_n_1_to_4() {
    let mut random = Random(17);
    for n in 1..=MAX_MODES {
        for trial in 0..20 {
            let parameters = ArmParameters {
                n_modes: n,
                m_p: 0.02 * random.next(),
                j_p: 1e-5 * random.next(),
                beta_s: 1e-3 * random.next(),
                ..ArmParameters::default()
            };
            let model = ArmModel::new(&parameters).expect("valid arm");
            // Magnitudes of the states seen in the scenarios, and beyond.
            let scale = [std::f64::consts::PI, 1.0, 1e-3, 0.3];
            let mut x = vec![random.symmetric(scale[0]), random.symmetric(scale[1])];
            x.extend((0..n).map(|_| random.symmetric(scale[2])));
            x.extend((0..n).map(|_| random.symmetric(scale[3])));
            let torque = random.symmetric(1e-2);
            let s = from_vector(&x, n);
            let width = |k: usize| match k {
                0 => scale[0],
                1 => scale[1],
                k if k < 2 + n => scale[2],
                _ => scale[3],
            };
            // Columns: every state, then the torque; each scaled by its typical size, so that
            // the comparison is relative in the scaled variables.
            let columns = x.len() + 1;
            let mut exact = Vec::with_capacity(columns);
            let mut differences = Vec::with_capacity(columns);
            for column in 0..columns {
                let (mut ds, mut dtorque) = (vec![0.0; x.len()], 0.0);
                if column < x.len() {
                    ds[column] = width(column);
                } else {
                    dtorque = 1e-2;
                }
                exact.push(to_vector(
                    &model.state_rate_derivative(&s, torque, &from_vector(&ds, n), dtorque),
                    n,
                ));
                let step = 1e-6;
                let shifted = |sign: f64| {
                    let moved: Vec<f64> = x
                        .iter()
                        .zip(&ds)
                        .map(|(x, d)| x + sign * step * d)
                        .collect();
                    let torque = torque + sign * step * dtorque;
                    to_vector(&model.state_rate(&from_vector(&moved, n), torque), n)
                };
                let (plus, minus) = (shifted(1.0), shifted(-1.0));
                differences.push(
                    plus.iter()
                        .zip(&minus)
                        .map(|(p, m)| (p - m) / (2.0 * step))
                        .collect::<Vec<f64>>(),
                );
            }
            for row in 0..x.len() {
                let row_scale = exact.iter().map(|c| c[row].abs()).fold(0.0, f64::max);
                for column in 0..columns {
                    let (e, d) = (exact[column][row], differences[column][row]);
                    assert!(
                        (e - d).abs() <= 1e-7 * row_scale,
                        "N = {n}, trial {trial}, row {row}, column {column}: exact {e:e}, \
                         central difference {d:e}, row scale {row_scale:e}"
                    );
                }
            }
        }
    }
}

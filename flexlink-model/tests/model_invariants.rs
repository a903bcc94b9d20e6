//! Static invariants of the arm model against docs/model.md, section 'Plant' (integrals,
//! frequencies, reduced dynamics, mass matrix, payload case of erratum E15, parameter validation).

use flexlink_model::{ArmModel, ArmParameters, ArmState, Modal, ParameterError, MAX_MODES};

fn model(n_modes: usize) -> ArmModel {
    let params = ArmParameters {
        n_modes,
        ..ArmParameters::default()
    };
    ArmModel::new(&params).expect("default parameters are valid")
}

fn relative_error(value: f64, reference: f64) -> f64 {
    ((value - reference) / reference).abs()
}

/// `value` rounds to `printed`, whose last printed digit has the weight `unit`.
fn assert_matches_printed(name: &str, value: f64, printed: f64, unit: f64) {
    let tolerance = 0.5 * unit * (1.0 + 1e-6);
    assert!(
        (value - printed).abs() <= tolerance,
        "{name} = {value:.12e} does not round to the printed {printed:e} (unit {unit:e})"
    );
}

/// Independent check of the N = 1 integrals: the first cantilever mode coded directly
/// from docs/model.md, section 'Basis' (plain cosh/cos form, not the crate's cancellation-free
/// form) and integrated by composite Simpson's rule with 4000 intervals (error ~ (bL/4000)^4,
/// below 1e-12 relative), not by the crate's Gauss–Legendre rule.
struct IndependentMode1 {
    b: f64,
    sigma: f64,
    c: f64,
}

impl IndependentMode1 {
    fn new(length: f64) -> Self {
        let bl: f64 = 1.875104069;
        let sigma = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
        let raw_tip = bl.cosh() - bl.cos() - sigma * (bl.sinh() - bl.sin());
        IndependentMode1 {
            b: bl / length,
            sigma,
            c: 1.0 / raw_tip,
        }
    }
    fn phi(&self, x: f64) -> f64 {
        let z = self.b * x;
        self.c * (z.cosh() - z.cos() - self.sigma * (z.sinh() - z.sin()))
    }
    fn phi_xx(&self, x: f64) -> f64 {
        let z = self.b * x;
        self.c * self.b * self.b * (z.cosh() + z.cos() - self.sigma * (z.sinh() + z.sin()))
    }
}

fn simpson(length: f64, f: impl Fn(f64) -> f64) -> f64 {
    let intervals = 4000;
    let h = length / intervals as f64;
    let mut sum = f(0.0) + f(length);
    for k in 1..intervals {
        let weight = if k % 2 == 1 { 4.0 } else { 2.0 };
        sum += weight * f(k as f64 * h);
    }
    sum * h / 3.0
}

#[test]
fn n1_integrals_match_model_md() {
    let m = model(1);
    let p = *m.parameters();
    // Printed digits of docs/model.md, section 'Invariants', to half a unit of the last digit.
    assert_matches_printed("I0", m.i0(), 3.4388285e-3, 1e-10);
    assert_matches_printed("D", m.d()[0][0], 0.0417835, 1e-7);
    assert_matches_printed("bv", m.bv()[0], 0.0104577134, 1e-10);
    assert_matches_printed("K", m.stiffness()[0][0], 780.774734, 1e-6);

    // bv (9 digits) and K (9 digits) are printed precisely enough for 1e-8 relative.
    assert!(relative_error(m.bv()[0], 0.0104577134) < 1e-8);
    assert!(relative_error(m.stiffness()[0][0], 780.774734) < 1e-8);

    // I0 (8 digits) and D (6 digits) are not: compare all four to 1e-10 relative
    // against the independent computation described at `IndependentMode1`.
    let mode = IndependentMode1::new(p.length);
    let i0 = p.iz + p.rho * p.length.powi(3) / 3.0;
    let d = p.rho * simpson(p.length, |x| mode.phi(x) * mode.phi(x));
    let bv = p.rho * simpson(p.length, |x| x * mode.phi(x));
    let k = p.ei * simpson(p.length, |x| mode.phi_xx(x) * mode.phi_xx(x));
    assert!(relative_error(m.i0(), i0) < 1e-10, "I0 {} vs {i0}", m.i0());
    assert!(
        relative_error(m.d()[0][0], d) < 1e-10,
        "D {} vs {d}",
        m.d()[0][0]
    );
    assert!(
        relative_error(m.bv()[0], bv) < 1e-10,
        "bv {} vs {bv}",
        m.bv()[0]
    );
    assert!(
        relative_error(m.stiffness()[0][0], k) < 1e-10,
        "K {} vs {k}",
        m.stiffness()[0][0]
    );

    // Erratum E2: rho int phi dx = 0.0654323 kg m is NOT bv.
    let int_phi = p.rho * simpson(p.length, |x| mode.phi(x));
    assert_matches_printed("rho int phi", int_phi, 0.0654323, 1e-7);
    assert!((m.bv()[0] - int_phi).abs() > 0.05);
}

#[test]
fn modal_matrices_are_diagonal_to_root_precision_and_tip_normalised() {
    // Cantilever modes are orthogonal in int phi phi and int phi'' phi''; with the
    // 10-digit roots of docs/model.md the off-diagonal terms stay at rounding of the roots.
    let m = model(4);
    for i in 0..MAX_MODES {
        assert!((m.phi_tip()[i] - 1.0).abs() < 1e-14);
        for j in 0..MAX_MODES {
            if i != j {
                assert!(m.d()[i][j].abs() < 1e-8 * m.d()[i][i]);
                assert!(m.stiffness()[i][j].abs() < 1e-8 * m.stiffness()[i][i]);
            }
        }
        // int phi_i^2 = L c_i^2 = L / 4 for tip normalisation (|raw phi(L)| = 2).
        assert!(relative_error(m.d()[i][i], 0.7597 * 0.22 / 4.0) < 1e-8);
    }
}

#[test]
fn linearised_frequencies_and_effective_inertia_match_table() {
    let table: [(&[f64], f64); 4] = [
        (&[279.6910296], 8.214372275e-4),
        (&[278.6769151, 896.9404695], 7.547927615e-4),
        (&[278.6621983, 896.8627190, 2412.654969], 7.462923676e-4),
        (&[278.6612105, 896.8580227, 2412.639857], 7.440787440e-4),
    ];
    for (index, (omegas, m_eff0)) in table.iter().enumerate() {
        let n = index + 1;
        let m = model(n);
        let computed = m.linearised_frequencies();
        assert_eq!(computed.len(), n);
        assert!(computed.windows(2).all(|w| w[0] < w[1]));
        for (i, &omega) in omegas.iter().enumerate() {
            let err = relative_error(computed[i], omega);
            assert!(
                err < 1e-6,
                "N={n} omega_{} = {} vs {omega}",
                i + 1,
                computed[i]
            );
        }
        let zero = [0.0; MAX_MODES];
        let reduced = m.reduced(&zero, 0.0, &zero);
        assert!(
            relative_error(reduced.m_eff, *m_eff0) < 1e-8,
            "N={n} m_eff(0) = {} vs {m_eff0}",
            reduced.m_eff
        );
        assert!(relative_error(m.m_eff(&zero), *m_eff0) < 1e-8);
    }
}

/// The characteristic function of the hub with the continuous beam (docs/model.md, section
/// 'Invariants'), at the angular frequency `omega` \[rad/s\]: the determinant of the three
/// boundary conditions on `w = A (cosh - cos)(beta x) + B sinh(beta x) + C sin(beta x)` (which
/// has `w(0) = 0`), `beta^4 = rho omega^2 / EI` \[1/m^4\]: the hub that rotates freely,
/// `EI w''(0) + Iz omega^2 w'(0) = 0`, and the free tip, `w''(L) = w'''(L) = 0`. Divided by
/// `cosh(beta L)^2`, so that it stays of order 1 over the range searched.
fn hub_beam_characteristic(p: &ArmParameters, omega: f64) -> f64 {
    let beta = (p.rho * omega * omega / p.ei).powf(0.25);
    let z = beta * p.length;
    let (ch, sh, c, s) = (z.cosh(), z.sinh(), z.cos(), z.sin());
    let hub = [
        2.0 * p.ei * beta * beta,
        p.iz * omega * omega * beta,
        p.iz * omega * omega * beta,
    ];
    let moment = [ch + c, sh, -s];
    let shear = [sh - s, ch, -c];
    let det = hub[0] * (moment[1] * shear[2] - moment[2] * shear[1])
        - hub[1] * (moment[0] * shear[2] - moment[2] * shear[0])
        + hub[2] * (moment[0] * shear[1] - moment[1] * shear[0]);
    det / (ch * ch)
}

/// The roots of [`hub_beam_characteristic`] in `(from, to)` \[rad/s\]: sign changes on a grid
/// of `1e-2 rad/s`, each refined by bisection to the last bit.
fn hub_beam_frequencies(p: &ArmParameters, from: f64, to: f64) -> Vec<f64> {
    let f = |omega: f64| hub_beam_characteristic(p, omega);
    let steps = ((to - from) / 1e-2) as usize;
    let mut roots = Vec::new();
    for k in 0..steps {
        let (mut lo, mut hi) = (from + k as f64 * 1e-2, from + (k + 1) as f64 * 1e-2);
        if f(lo).signum() == f(hi).signum() {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if f(mid).signum() == f(lo).signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        roots.push(0.5 * (lo + hi));
    }
    roots
}

#[test]
fn exact_beam_frequencies_bound_the_ritz_model() {
    let p = ArmParameters::default();
    let exact = hub_beam_frequencies(&p, 10.0, 3000.0);
    assert_eq!(exact.len(), 3, "{exact:?}");
    // The row 'exact beam' of docs/model.md, section 'Invariants', to half a unit of the last
    // printed digit.
    let printed = [278.6610414, 896.8572372, 2412.637775];
    let units = [1e-7, 1e-7, 1e-6];
    for i in 0..3 {
        assert_matches_printed("exact omega", exact[i], printed[i], units[i]);
    }
    // The Ritz model converges to them from above (its fourth frequency lies above 3000 rad/s).
    for n in 1..=MAX_MODES {
        let ritz = model(n).linearised_frequencies();
        for (i, (omega, bound)) in ritz.iter().zip(&exact).enumerate() {
            assert!(omega > bound, "N={n}: omega_{} = {omega} <= {bound}", i + 1);
        }
    }
}

#[test]
fn payload_case_of_erratum_e15() {
    // +10 % length, tip payload of 10 % of the (nominal) link mass, N = 1 (docs/model.md,
    // section 'Uncertainty case').
    let nominal = ArmParameters::default();
    let loaded = ArmParameters {
        length: 1.1 * nominal.length,
        m_p: 0.1 * nominal.rho * nominal.length,
        ..nominal
    };
    let a = ArmModel::new(&nominal).expect("valid");
    let b = ArmModel::new(&loaded).expect("valid");
    let eta_tilde = [
        b.i0() - a.i0(),
        b.d()[0][0] - a.d()[0][0],
        b.bv()[0] - a.bv()[0],
        b.stiffness()[0][0] - a.stiffness()[0][0],
    ];
    let printed = [1.87132e-3, 2.08918e-2, 6.24076e-3, -194.167];
    let units = [1e-8, 1e-7, 1e-8, 1e-3];
    for i in 0..4 {
        assert_matches_printed("eta_tilde", eta_tilde[i], printed[i], units[i]);
    }
}

/// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG), to avoid a dependency.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn modal(&mut self, n: usize, scale: f64) -> Modal {
        let mut v = [0.0; MAX_MODES];
        for entry in v.iter_mut().take(n) {
            *entry = scale * self.next();
        }
        v
    }
}

fn loaded_parameters(n_modes: usize) -> ArmParameters {
    ArmParameters {
        n_modes,
        m_p: 0.02,
        j_p: 1e-5,
        beta_s: 1e-4,
        ..ArmParameters::default()
    }
}

#[test]
fn reduced_dynamics_agree_with_full_equations_of_motion() {
    let mut rng = Lcg(7);
    for n in 1..=MAX_MODES {
        for params in [
            ArmParameters {
                n_modes: n,
                ..ArmParameters::default()
            },
            loaded_parameters(n),
        ] {
            let m = ArmModel::new(&params).expect("valid");
            for _ in 0..200 {
                let s = ArmState {
                    theta: rng.next(),
                    theta_dot: rng.next(),
                    q: rng.modal(n, 1e-2),
                    q_dot: rng.modal(n, 1.0),
                };
                let torque = 1e-2 * rng.next();
                let (theta_ddot, q_ddot) = m.accelerations(&s, torque);
                let reduced = m.reduced(&s.q, s.theta_dot, &s.q_dot);
                let lhs = reduced.m_eff * theta_ddot + reduced.h;
                let scale = torque.abs() + reduced.h.abs() + (reduced.m_eff * theta_ddot).abs();
                assert!(
                    (lhs - torque).abs() <= 1e-12 * scale,
                    "N={n}: {lhs} vs {torque}"
                );

                // Residual of M a + C v + [0; K q + Cs qd] = [torque; 0], docs/model.md,
                // section 'Equations of motion', assembled entry by entry from the public matrices.
                let mass = m.mass_matrix(&s.q);
                let (d, k) = (m.d(), m.stiffness());
                let dq: Vec<f64> = (0..n)
                    .map(|i| (0..n).map(|j| d[i][j] * s.q[j]).sum())
                    .collect();
                let q_d_qdot: f64 = (0..n).map(|i| dq[i] * s.q_dot[i]).sum();
                let mut accel = vec![theta_ddot];
                accel.extend_from_slice(&q_ddot[..n]);
                let m_a = |row: usize| (0..=n).map(|j| mass[row][j] * accel[j]).sum::<f64>();
                let r0 = m_a(0) + 2.0 * s.theta_dot * q_d_qdot - torque;
                assert!(r0.abs() <= 1e-12 * scale, "theta row residual {r0}");
                for i in 0..n {
                    let kq: f64 = (0..n)
                        .map(|j| k[i][j] * (s.q[j] + params.beta_s * s.q_dot[j]))
                        .sum();
                    let terms = [m_a(i + 1), -s.theta_dot * s.theta_dot * dq[i], kq];
                    let residual: f64 = terms.iter().sum();
                    let size: f64 = terms.iter().map(|t| t.abs()).sum();
                    assert!(
                        residual.abs() <= 1e-11 * size,
                        "q row {i} residual {residual}"
                    );
                }
                assert!(q_ddot[n..].iter().all(|&x| x == 0.0));
            }
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = Lcg(11);
    for n in 1..=MAX_MODES {
        let m = ArmModel::new(&loaded_parameters(n)).expect("valid");
        for _ in 0..50 {
            let q = rng.modal(n, 5e-2);
            let mass = m.mass_matrix(&q);
            let size = n + 1;
            let matrix = nalgebra::DMatrix::from_fn(size, size, |i, j| mass[i][j]);
            assert_eq!(matrix, matrix.transpose());
            let eigen = nalgebra::SymmetricEigen::new(matrix.clone());
            assert!(eigen.eigenvalues.iter().all(|&lambda| lambda > 0.0));
            assert!(matrix.cholesky().is_some());
            assert!(mass[0][0] > m.i0());
            // Energy is a positive definite quadratic form in the velocities.
            let s = ArmState {
                theta: 0.0,
                theta_dot: rng.next(),
                q,
                q_dot: rng.modal(n, 1.0),
            };
            assert!(m.energy(&s) > 0.0);
        }
        // Zero-padding beyond n_modes + 1.
        let mass = m.mass_matrix(&[0.0; MAX_MODES]);
        assert!(mass
            .iter()
            .flatten()
            .skip((n + 1) * (MAX_MODES + 1))
            .all(|&x| x == 0.0));
    }
}

#[test]
fn energy_and_momentum_formulas() {
    let m = model(2);
    let s = ArmState {
        theta: 0.3,
        theta_dot: 0.5,
        q: [1e-3, -2e-4, 0.0, 0.0],
        q_dot: [0.1, 0.2, 0.0, 0.0],
    };
    let mass = m.mass_matrix(&s.q);
    let v = [s.theta_dot, s.q_dot[0], s.q_dot[1]];
    let mut kinetic = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            kinetic += 0.5 * v[i] * mass[i][j] * v[j];
        }
    }
    let k = m.stiffness();
    let potential = 0.5
        * (k[0][0] * s.q[0] * s.q[0] + 2.0 * k[0][1] * s.q[0] * s.q[1] + k[1][1] * s.q[1] * s.q[1]);
    assert!(relative_error(m.energy(&s), kinetic + potential) < 1e-14);
    let momentum: f64 = (0..3).map(|j| mass[0][j] * v[j]).sum();
    assert!(relative_error(m.momentum(&s), momentum) < 1e-14);
}

#[test]
fn tip_outputs() {
    let m = model(3);
    let q = [1e-3, -4e-4, 1e-4, 0.0];
    let w = m.tip_deflection(&q);
    assert!((w - 7e-4).abs() < 1e-15);
    assert!((m.tip_deflection_rate(&[0.5, 0.25, -0.125, 0.0]) - 0.625).abs() < 1e-15);
    let (x, y) = m.tip_position(0.0, &q);
    assert!((x - 0.22).abs() < 1e-15 && (y - w).abs() < 1e-15);
    let (x, y) = m.tip_position(std::f64::consts::FRAC_PI_2, &q);
    assert!((x + w).abs() < 1e-15 && (y - 0.22).abs() < 1e-15);
}

#[test]
fn each_bad_parameter_is_named() {
    let good = ArmParameters::default();
    let cases: Vec<(&str, ArmParameters)> = vec![
        ("n_modes", ArmParameters { n_modes: 0, ..good }),
        ("n_modes", ArmParameters { n_modes: 5, ..good }),
        ("rho", ArmParameters { rho: 0.0, ..good }),
        (
            "rho",
            ArmParameters {
                rho: f64::NAN,
                ..good
            },
        ),
        (
            "L",
            ArmParameters {
                length: -0.22,
                ..good
            },
        ),
        (
            "L",
            ArmParameters {
                length: f64::INFINITY,
                ..good
            },
        ),
        ("EI", ArmParameters { ei: 0.0, ..good }),
        ("EI", ArmParameters { ei: 1e308, ..good }),
        ("Iz", ArmParameters { iz: -1e-4, ..good }),
        (
            "Iz",
            ArmParameters {
                iz: f64::NAN,
                ..good
            },
        ),
        ("m_p", ArmParameters { m_p: -1e-3, ..good }),
        (
            "m_p",
            ArmParameters {
                m_p: f64::INFINITY,
                ..good
            },
        ),
        ("J_p", ArmParameters { j_p: -1e-6, ..good }),
        (
            "J_p",
            ArmParameters {
                j_p: f64::NAN,
                ..good
            },
        ),
        (
            "beta_s",
            ArmParameters {
                beta_s: -1e-4,
                ..good
            },
        ),
        (
            "beta_s",
            ArmParameters {
                beta_s: f64::NEG_INFINITY,
                ..good
            },
        ),
    ];
    for (name, params) in cases {
        let error: ParameterError = ArmModel::new(&params).expect_err(name);
        assert_eq!(error.parameter, name, "{params:?}");
        assert!(error.to_string().contains(name), "{error}");
    }
    // Boundary values that are allowed.
    let edge = ArmParameters {
        n_modes: 4,
        m_p: 0.0,
        j_p: 0.0,
        beta_s: 0.0,
        ..good
    };
    assert!(ArmModel::new(&edge).is_ok());
    assert_eq!(ArmModel::new(&good).expect("valid").parameters(), &good);
}

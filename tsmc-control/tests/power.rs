//! The regularised signed power of docs/model.md, section 'Regularised signed power'.

use tsmc_control::power::{signed_power, signed_power_with_derivatives};

const EXPONENTS: [f64; 6] = [0.08, 0.3, 0.5, 0.75, 0.96, 1.0];
const EPS: [f64; 3] = [1e-4, 1e-3, 0.1];

#[test]
fn value_and_slope_continuous_at_the_band_edge() {
    for a in EXPONENTS {
        for eps in EPS {
            for sign in [-1.0, 1.0] {
                let x = sign * eps;
                let inside = signed_power_with_derivatives(x * (1.0 - 1e-12), a, eps);
                let edge = signed_power_with_derivatives(x, a, eps);
                let scale = eps.powf(a);
                assert!(
                    (inside.value - edge.value).abs() <= 1e-10 * scale,
                    "value jump at a={a}, eps={x}: {} vs {}",
                    inside.value,
                    edge.value
                );
                assert!(
                    (inside.d_dx - edge.d_dx).abs() <= 1e-9 * scale / eps,
                    "slope jump at a={a}, eps={x}: {} vs {}",
                    inside.d_dx,
                    edge.d_dx
                );
                assert!(
                    (inside.d_da - edge.d_da).abs() <= 1e-9 * scale * eps.ln().abs(),
                    "d/da jump at a={a}, eps={x}: {} vs {}",
                    inside.d_da,
                    edge.d_da
                );
                assert!((edge.value - sign * scale).abs() <= 1e-15 * scale);
            }
        }
    }
}

#[test]
fn derivatives_match_central_differences() {
    let eps = 1e-3;
    let points = [
        -0.4, -2e-3, -9e-4, -3e-4, 1e-5, 5e-4, 9.9e-4, 1.5e-3, 0.02, 0.7,
    ];
    for a in [0.3, 0.54, 0.75, 0.96] {
        for x in points {
            let s = signed_power_with_derivatives(x, a, eps);
            assert_eq!(s.value, signed_power(x, a, eps));
            let hx = 1e-6 * x.abs().max(eps);
            let fd_x = (signed_power(x + hx, a, eps) - signed_power(x - hx, a, eps)) / (2.0 * hx);
            let ha = 1e-6;
            let fd_a = (signed_power(x, a + ha, eps) - signed_power(x, a - ha, eps)) / (2.0 * ha);
            assert!(
                (fd_x - s.d_dx).abs() <= 1e-6 * s.d_dx.abs().max(1.0),
                "dS/dx at a={a} x={x}: {} vs fd {fd_x}",
                s.d_dx
            );
            assert!(
                (fd_a - s.d_da).abs() <= 1e-7 * s.d_da.abs().max(1e-6),
                "dS/da at a={a} x={x}: {} vs fd {fd_a}",
                s.d_da
            );
        }
    }
}

#[test]
fn band_coefficients_of_section_3() {
    // l1 = (2 - a) eps^(a-1), l2 = (a - 1) eps^(a-2): at x = eps/2,
    // S = eps^a (2 - a)/2 + eps^a (a - 1)/4.
    let (a, eps) = (0.75f64, 1e-4f64);
    let x = 0.5 * eps;
    let expected = eps.powf(a) * ((2.0 - a) / 2.0 + (a - 1.0) / 4.0);
    assert!((signed_power(x, a, eps) - expected).abs() < 1e-15 * eps.powf(a));
    assert!((signed_power(-x, a, eps) + expected).abs() < 1e-15 * eps.powf(a));
    let slope0 = signed_power_with_derivatives(0.0, a, eps).d_dx;
    assert!((slope0 - (2.0 - a) * eps.powf(a - 1.0)).abs() < 1e-12 * slope0);
}

#[test]
fn a_logarithm_of_eps_given_once_gives_the_bits_of_the_computed_one() {
    use std::cell::Cell;
    use tsmc_control::power::signed_power_with_derivatives_ln;
    let bits = |s: tsmc_control::power::SignedPower| {
        [s.value.to_bits(), s.d_dx.to_bits(), s.d_da.to_bits()]
    };
    for eps in [1e-4f64, 1e-3, 0.3] {
        let ln_eps = eps.ln();
        for a in [0.55, 0.75, 0.96] {
            let asked = Cell::new(0);
            for k in -300..=300 {
                // |x| up to 3 eps: inside and outside the band, and its edges.
                let x = eps * (k as f64 / 100.0);
                let given = signed_power_with_derivatives_ln(x, a, eps, || {
                    asked.set(asked.get() + 1);
                    ln_eps
                });
                assert_eq!(
                    bits(given),
                    bits(signed_power_with_derivatives(x, a, eps)),
                    "x = {x:e}, a = {a}, eps = {eps:e}"
                );
            }
            // Only the points inside the band (|k| < 100) need the logarithm.
            assert_eq!(asked.get(), 199, "a = {a}, eps = {eps:e}");
        }
    }
}

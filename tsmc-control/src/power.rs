//! The C1-regularised signed power `S_a(x)` of docs/model.md, section
//! 'Regularised signed power'.
//!
//! ```text
//! S_a(x) = sig(x)^a = |x|^a sign(x)     for |x| >= eps
//!        = l1 x + l2 x |x|              for |x| <  eps
//! l1 = (2 - a) eps^(a-1),  l2 = (a - 1) eps^(a-2)
//! ```
//!
//! Value and slope match at `|x| = eps`, so `S_a` is C1 in `x`; it is also
//! continuous in `a`, and so is its derivative `dS_a/da`, which the
//! collocated law needs for the `-lambda (dS_p/dp)(e) p_f'` compensation
//! term (docs/model.md, section 'The p filter', erratum E13).

/// `S_a(x)` together with its derivatives in `x` and in the exponent `a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedPower {
    /// `S_a(x)`.
    pub value: f64,
    /// `dS_a/dx`.
    pub d_dx: f64,
    /// `dS_a/da`.
    pub d_da: f64,
}

/// `S_a(x)` with regularisation half-width `eps > 0` (docs/model.md,
/// section 'Regularised signed power').
#[inline]
pub fn signed_power(x: f64, a: f64, eps: f64) -> f64 {
    let ax = x.abs();
    if ax >= eps {
        ax.powf(a).copysign(x)
    } else {
        let eps_a1 = eps.powf(a) / eps;
        let l1 = (2.0 - a) * eps_a1;
        let l2 = (a - 1.0) * (eps_a1 / eps);
        x * (l1 + l2 * ax)
    }
}

/// `S_a(x)`, `dS_a/dx` and `dS_a/da` in one evaluation (one `powf`, at most
/// one `ln`), for the hot path of the controller.
///
/// Outside the band: `dS/dx = a |x|^(a-1)`, `dS/da = sig(x)^a ln|x|`.
/// Inside: `dS/dx = l1 + 2 l2 |x|`, `dS/da = x dl1/da + x|x| dl2/da` with
/// `dl1/da = eps^(a-1) ((2-a) ln eps - 1)` and
/// `dl2/da = eps^(a-2) ((a-1) ln eps + 1)`, which meet the outer
/// expressions at `|x| = eps`.
#[inline]
pub fn signed_power_with_derivatives(x: f64, a: f64, eps: f64) -> SignedPower {
    signed_power_with_derivatives_ln(x, a, eps, || eps.ln())
}

/// [`signed_power_with_derivatives`] with `ln eps` given by `ln_eps` (called only inside the
/// band), so that a caller with a constant `eps` computes the logarithm once; `ln_eps()` must
/// be `eps.ln()`.
#[inline]
pub fn signed_power_with_derivatives_ln(
    x: f64,
    a: f64,
    eps: f64,
    ln_eps: impl FnOnce() -> f64,
) -> SignedPower {
    let ax = x.abs();
    if ax >= eps {
        let pow = ax.powf(a);
        SignedPower {
            value: pow.copysign(x),
            d_dx: a * pow / ax,
            d_da: pow.copysign(x) * ax.ln(),
        }
    } else {
        let eps_a = eps.powf(a);
        let eps_a1 = eps_a / eps;
        let eps_a2 = eps_a1 / eps;
        let l1 = (2.0 - a) * eps_a1;
        let l2 = (a - 1.0) * eps_a2;
        let ln_eps = ln_eps();
        let dl1_da = eps_a1 * ((2.0 - a) * ln_eps - 1.0);
        let dl2_da = eps_a2 * ((a - 1.0) * ln_eps + 1.0);
        SignedPower {
            value: x * (l1 + l2 * ax),
            d_dx: l1 + 2.0 * l2 * ax,
            d_da: x * (dl1_da + dl2_da * ax),
        }
    }
}

/// Saturation `sat(x) = clamp(x, -1, 1)` used by the boundary-layer term and
/// the fuzzy inputs (docs/model.md, sections 'Collocated law' and 'Fuzzy
/// scheduler'). NaN stays NaN.
#[inline]
pub fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_and_matches_plain_power_outside_band() {
        let s = signed_power_with_derivatives(-0.25, 0.5, 1e-3);
        assert!((s.value + 0.5).abs() < 1e-15);
        assert!((s.d_dx - 1.0).abs() < 1e-15);
        assert!((s.d_da - (-0.5 * 0.25f64.ln())).abs() < 1e-15);
        assert_eq!(signed_power(0.0, 0.7, 1e-4), 0.0);
    }

    #[test]
    fn exponent_one_is_identity() {
        for x in [-2.0, -1e-5, 0.0, 3e-5, 0.5] {
            assert!((signed_power(x, 1.0, 1e-4) - x).abs() < 1e-18);
        }
    }
}

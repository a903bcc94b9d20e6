//! Gauss–Legendre quadrature for the constant integrals of docs/model.md, section
//! 'Energy integrals'.

/// Number of Gauss–Legendre points used for the modal integrals.
///
/// The integrands of docs/model.md, section 'Energy integrals', are products of two
/// cantilever shapes (at most `b_4 L = 11`), i.e. entire functions of moderate frequency on
/// `[0, L]`; 48 points integrate them to rounding level (checked against closed forms in the tests).
pub const POINTS: usize = 48;

/// Nodes and weights of an `n`-point Gauss–Legendre rule on `[-1, 1]`, by Newton's
/// method on the Legendre polynomial `P_n` (three-term recurrence).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for k in 0..n.div_ceil(2) {
        // Tricomi's initial guess for the k-th largest root.
        let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (nf + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            let (p, dp) = legendre_with_derivative(n, x);
            derivative = dp;
            let dx = p / dp;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        let (_, dp) = legendre_with_derivative(n, x);
        if dp.is_finite() {
            derivative = dp;
        }
        let w = 2.0 / ((1.0 - x * x) * derivative * derivative);
        nodes[k] = x;
        weights[k] = w;
        nodes[n - 1 - k] = -x;
        weights[n - 1 - k] = w;
    }
    (nodes, weights)
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence.
fn legendre_with_derivative(n: usize, x: f64) -> (f64, f64) {
    let mut p_prev = 1.0;
    let mut p = x;
    if n == 0 {
        return (1.0, 0.0);
    }
    for j in 2..=n {
        let jf = j as f64;
        let p_next = ((2.0 * jf - 1.0) * x * p - (jf - 1.0) * p_prev) / jf;
        p_prev = p;
        p = p_next;
    }
    let nf = n as f64;
    let dp = nf * (x * p - p_prev) / (x * x - 1.0);
    (p, dp)
}

/// Integral over `[a, b]` of `f` with the rule `(nodes, weights)` on `[-1, 1]`.
pub fn integrate(nodes: &[f64], weights: &[f64], a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (b + a);
    nodes
        .iter()
        .zip(weights)
        .map(|(&x, &w)| w * f(mid + half * x))
        .sum::<f64>()
        * half
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_two_and_polynomials_are_exact() {
        let (x, w) = gauss_legendre(POINTS);
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
        // Exact for degree 2n-1 = 95: test x^94 (integral 2/95) and an odd power (0).
        let even = integrate(&x, &w, -1.0, 1.0, |t| t.powi(94));
        assert!((even - 2.0 / 95.0).abs() < 1e-14, "{even}");
        let odd = integrate(&x, &w, -1.0, 1.0, |t| t.powi(93));
        assert!(odd.abs() < 1e-15, "{odd}");
    }

    #[test]
    fn exponential_integral_is_exact_to_rounding() {
        let (x, w) = gauss_legendre(POINTS);
        let value = integrate(&x, &w, 0.0, 22.0, f64::exp);
        let exact = 22f64.exp_m1();
        assert!(((value - exact) / exact).abs() < 1e-14, "{value} {exact}");
    }
}

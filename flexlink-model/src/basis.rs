//! Clamped-free (cantilever) mode shapes, tip-normalised (docs/model.md, section 'Basis').

/// `b_i L`, the first four roots of `cos(bL) cosh(bL) = -1` (docs/model.md, section 'Basis').
pub const BETA_L: [f64; 4] = [1.875104069, 4.694091133, 7.854757438, 10.99554073];

/// One cantilever mode
/// `phi(x) = c [cosh(b x) - cos(b x) - sigma (sinh(b x) - sin(b x))]`, `phi(L) = 1`.
///
/// `cosh - sigma sinh` is evaluated as `((1 - sigma) e^z + (1 + sigma) e^-z) / 2` with
/// `1 - sigma` formed without cancellation, so the higher modes keep full precision
/// near the free end.
#[derive(Clone, Copy, Debug)]
pub struct CantileverMode {
    /// Wave number `b` (1/m).
    pub b: f64,
    /// `sigma = (cosh bL + cos bL) / (sinh bL + sin bL)`.
    pub sigma: f64,
    one_minus_sigma: f64,
    /// Tip normalisation `c = 1 / raw_phi(L)`.
    pub c: f64,
}

impl CantileverMode {
    /// Mode `i` (0-based) of a beam of length `length`.
    pub fn new(i: usize, length: f64) -> CantileverMode {
        let bl = BETA_L[i];
        let (sinh, cosh) = (bl.sinh(), bl.cosh());
        let (sin, cos) = bl.sin_cos();
        let denominator = sinh + sin;
        let sigma = (cosh + cos) / denominator;
        // 1 - sigma = (sinh + sin - cosh - cos)/(sinh + sin), with sinh - cosh = -e^-bL.
        let one_minus_sigma = (sin - cos - (-bl).exp()) / denominator;
        let mut mode = CantileverMode {
            b: bl / length,
            sigma,
            one_minus_sigma,
            c: 1.0,
        };
        mode.c = 1.0 / mode.value(length);
        mode
    }

    /// `(A, B)` with `A = cosh z - sigma sinh z`, `B = sinh z - sigma cosh z`, `z = b x`.
    fn hyperbolic(&self, z: f64) -> (f64, f64) {
        let ep = 0.5 * z.exp();
        let em = 0.5 * (-z).exp();
        let one_plus_sigma = 1.0 + self.sigma;
        (
            self.one_minus_sigma * ep + one_plus_sigma * em,
            self.one_minus_sigma * ep - one_plus_sigma * em,
        )
    }

    /// `phi(x)`.
    pub fn value(&self, x: f64) -> f64 {
        let z = self.b * x;
        let (a, _) = self.hyperbolic(z);
        let (sin, cos) = z.sin_cos();
        self.c * (a - cos + self.sigma * sin)
    }

    /// `phi'(x)`.
    pub fn slope(&self, x: f64) -> f64 {
        let z = self.b * x;
        let (_, b) = self.hyperbolic(z);
        let (sin, cos) = z.sin_cos();
        self.c * self.b * (b + sin + self.sigma * cos)
    }

    /// `phi''(x)`.
    pub fn curvature(&self, x: f64) -> f64 {
        let z = self.b * x;
        let (a, _) = self.hyperbolic(z);
        let (sin, cos) = z.sin_cos();
        self.c * self.b * self.b * (a + cos - self.sigma * sin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_satisfy_clamped_free_boundary_conditions() {
        let length = 0.22;
        for i in 0..4 {
            let mode = CantileverMode::new(i, length);
            assert!(mode.value(0.0).abs() < 1e-15);
            assert!(mode.slope(0.0).abs() < 1e-12);
            assert!((mode.value(length) - 1.0).abs() < 1e-15);
            // Free end: zero bending moment (phi'' relative to its hub value).
            let scale = mode.curvature(0.0).abs();
            assert!(mode.curvature(length).abs() < 1e-8 * scale, "mode {i}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let mode = CantileverMode::new(3, 0.22);
        let (x, dx) = (0.13, 1e-6);
        let fd_slope = (mode.value(x + dx) - mode.value(x - dx)) / (2.0 * dx);
        let fd_curv = (mode.slope(x + dx) - mode.slope(x - dx)) / (2.0 * dx);
        assert!((fd_slope - mode.slope(x)).abs() < 1e-6 * mode.slope(x).abs().max(1.0));
        assert!((fd_curv - mode.curvature(x)).abs() < 1e-6 * mode.curvature(x).abs().max(1.0));
    }
}

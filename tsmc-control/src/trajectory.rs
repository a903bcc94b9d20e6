//! Reference trajectories of docs/model.md, section 'Trajectories and
//! disturbance': the C2 bump, the S5-windowed sine, and an external reference
//! given as inputs. All derivatives are analytic.

use core::f64::consts::PI;

/// A reference sample: `theta_d` and its first two time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Desired hub angle \[rad\].
    pub theta_d: f64,
    /// Desired hub rate \[rad/s\].
    pub theta_d_dot: f64,
    /// Desired hub acceleration \[rad/s^2\].
    pub theta_d_ddot: f64,
}

/// Which reference the controller follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrajectoryKind {
    /// `theta_d = A 64 tau^3 (1 - tau)^3` (docs/model.md, section 'Bump').
    #[default]
    Bump,
    /// `theta_d = A S5((t - t0)/Tw) sin(2 pi f (t - t0))` (docs/model.md, section
    /// 'Windowed sine').
    Sine,
    /// `theta_d`, `theta_d_dot`, `theta_d_ddot` are inputs of the controller.
    External,
}

/// Shape of the bump: `tau = (t - t0)/T` on `[0, 1]`, zero elsewhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BumpShape {
    /// `A` \[rad\], default 0.15.
    pub amplitude: f64,
    /// `t0` \[s\], default 1.
    pub start: f64,
    /// `T` \[s\], default 5.
    pub duration: f64,
}

impl Default for BumpShape {
    fn default() -> Self {
        Self {
            amplitude: 0.15,
            start: 1.0,
            duration: 5.0,
        }
    }
}

/// Shape of the windowed sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineShape {
    /// `A` \[rad\], default 0.032.
    pub amplitude: f64,
    /// `f` \[Hz\], default 0.2.
    pub frequency: f64,
    /// `t0` \[s\], default 1.
    pub start: f64,
    /// `Tw` \[s\], length of the S5 fade-in window, default 2.5.
    pub window: f64,
}

impl Default for SineShape {
    fn default() -> Self {
        Self {
            amplitude: 0.032,
            frequency: 0.2,
            start: 1.0,
            window: 2.5,
        }
    }
}

/// `S5(x) = 10x^3 - 15x^4 + 6x^5` on `[0, 1]`, 0 below, 1 above, with its
/// first and second derivatives in `x` (docs/model.md, section 'Notation').
#[inline]
pub fn smoothstep5(x: f64) -> (f64, f64, f64) {
    if x <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if x >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let x2 = x * x;
        let value = x2 * x * (10.0 + x * (-15.0 + 6.0 * x));
        let d1 = 30.0 * x2 * (1.0 - x) * (1.0 - x);
        let d2 = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
        (value, d1, d2)
    }
}

impl BumpShape {
    /// The bump at time `t`. With `g = tau (1 - tau)`:
    /// `theta_d = 64 A g^3`, `theta_d_dot = 192 A g^2 (1 - 2 tau) / T`,
    /// `theta_d_ddot = 384 A g ((1 - 2 tau)^2 - g) / T^2`.
    #[inline]
    pub fn sample(&self, t: f64) -> Reference {
        let tau = (t - self.start) / self.duration;
        if !(tau > 0.0 && tau < 1.0) {
            return Reference::default();
        }
        let g = tau * (1.0 - tau);
        let dg = 1.0 - 2.0 * tau;
        let a = self.amplitude;
        let inv_t = 1.0 / self.duration;
        Reference {
            theta_d: 64.0 * a * g * g * g,
            theta_d_dot: 192.0 * a * g * g * dg * inv_t,
            theta_d_ddot: 384.0 * a * g * (dg * dg - g) * inv_t * inv_t,
        }
    }
}

impl SineShape {
    /// The windowed sine at time `t` (zero for `t <= t0`).
    #[inline]
    pub fn sample(&self, t: f64) -> Reference {
        let elapsed = t - self.start;
        if elapsed.is_nan() || elapsed <= 0.0 {
            return Reference::default();
        }
        let (w, dw, ddw) = smoothstep5(elapsed / self.window);
        let inv_tw = 1.0 / self.window;
        let omega = 2.0 * PI * self.frequency;
        let (sin, cos) = (omega * elapsed).sin_cos();
        let a = self.amplitude;
        Reference {
            theta_d: a * w * sin,
            theta_d_dot: a * (dw * inv_tw * sin + w * omega * cos),
            theta_d_ddot: a
                * (ddw * inv_tw * inv_tw * sin + 2.0 * dw * inv_tw * omega * cos
                    - w * omega * omega * sin),
        }
    }
}

//! Disturbance torque at the hub (docs/model.md, section 'Disturbance').

/// The smooth step `S5(x) = 10x^3 - 15x^4 + 6x^5` on `[0,1]`, 0 below, 1 above
/// (docs/model.md, section 'Notation').
pub fn s5(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
    }
}

/// The hub disturbance of docs/model.md, section 'Disturbance':
/// `tau_d = d0 S5((t - t_on)/Tr) (1 - S5((t - t_off)/Tr)) (bias + sin(2 pi fd (t - t_on)))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceProfile {
    /// Amplitude `d0` (N m).
    pub d0: f64,
    /// Switch-on time `t_on` (s).
    pub t_on: f64,
    /// Switch-off time `t_off` (s).
    pub t_off: f64,
    /// Ramp duration `Tr` (s).
    pub t_ramp: f64,
    /// Frequency `fd` (Hz).
    pub frequency: f64,
    /// Constant part `bias` (relative to `d0`).
    pub bias: f64,
}

impl Default for DisturbanceProfile {
    /// docs/model.md, section 'Disturbance': `d0 = 1e-3 N m`, `t_on = 2 s`, `t_off = 8 s`,
    /// `Tr = 0.5 s`, `fd = 1 Hz`, `bias = 0.5`.
    fn default() -> Self {
        DisturbanceProfile {
            d0: 1e-3,
            t_on: 2.0,
            t_off: 8.0,
            t_ramp: 0.5,
            frequency: 1.0,
            bias: 0.5,
        }
    }
}

impl DisturbanceProfile {
    /// The disturbance torque `tau_d(t)` (N m) (docs/model.md, section 'Disturbance').
    pub fn torque(&self, t: f64) -> f64 {
        let on = s5((t - self.t_on) / self.t_ramp);
        if on == 0.0 {
            return 0.0;
        }
        let off = 1.0 - s5((t - self.t_off) / self.t_ramp);
        let wave =
            self.bias + (2.0 * std::f64::consts::PI * self.frequency * (t - self.t_on)).sin();
        self.d0 * on * off * wave
    }
}

/// `tau_d(t)` of docs/model.md, section 'Disturbance', with the default profile.
pub fn tau_d(t: f64) -> f64 {
    DisturbanceProfile::default().torque(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_values_of_model_md_section_2() {
        assert_eq!(tau_d(0.0), 0.0);
        assert_eq!(tau_d(2.0), 0.0);
        // Half way up the ramp: S5(1/2) = 1/2, sin(2 pi 0.25) = 1.
        assert!((tau_d(2.25) - 0.5e-3 * 1.5).abs() < 1e-15);
        // Fully on: bias + sin(2 pi 3) = 0.5.
        assert!((tau_d(5.0) - 0.5e-3).abs() < 1e-15);
        assert!((tau_d(5.25) - 1.5e-3).abs() < 1e-15);
        assert!(
            (tau_d(8.25) - 0.5e-3 * (0.5 + (2.0 * std::f64::consts::PI * 6.25).sin())).abs()
                < 1e-15
        );
        assert_eq!(tau_d(8.5), 0.0);
        assert_eq!(tau_d(20.0), 0.0);
        let custom = DisturbanceProfile {
            d0: 2e-3,
            ..DisturbanceProfile::default()
        };
        assert!((custom.torque(5.0) - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn smooth_step_is_c2() {
        assert_eq!(
            (s5(-1.0), s5(0.0), s5(0.5), s5(1.0), s5(2.0)),
            (0.0, 0.0, 0.5, 1.0, 1.0)
        );
        // First and second derivatives vanish at both ends: S5(dx) ~ 10 dx^3.
        let dx = 1e-3;
        assert!((s5(dx) - 10.0 * dx.powi(3)).abs() < 20.0 * dx.powi(4));
        assert!((1.0 - s5(1.0 - dx) - 10.0 * dx.powi(3)).abs() < 20.0 * dx.powi(4));
    }
}

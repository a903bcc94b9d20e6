//! Reference trajectories of docs/model.md, section 'Trajectories and disturbance'.

use tsmc_control::trajectory::{smoothstep5, BumpShape, Reference, SineShape};

/// Central differences at `times`, which avoid the ends of the supports
/// (there the third derivative jumps and the difference error is O(h)).
fn check_derivatives(sample: impl Fn(f64) -> Reference, times: &[f64]) {
    let h = 1e-5;
    for &t in times {
        let r = sample(t);
        let (m, p) = (sample(t - h), sample(t + h));
        let fd1 = (p.theta_d - m.theta_d) / (2.0 * h);
        let fd2 = (p.theta_d_dot - m.theta_d_dot) / (2.0 * h);
        assert!(
            (fd1 - r.theta_d_dot).abs() < 1e-8,
            "t = {t}: theta_d_dot {} vs fd {fd1}",
            r.theta_d_dot
        );
        assert!(
            (fd2 - r.theta_d_ddot).abs() < 1e-8,
            "t = {t}: theta_d_ddot {} vs fd {fd2}",
            r.theta_d_ddot
        );
    }
}

fn peak_rate(sample: impl Fn(f64) -> Reference) -> f64 {
    (0..=200_000)
        .map(|i| sample(i as f64 * 1e-4).theta_d_dot.abs())
        .fold(0.0, f64::max)
}

#[test]
fn bump_derivatives_and_peak() {
    let bump = BumpShape::default();
    let times: Vec<f64> = (0..=140).map(|i| 0.5123 + 0.05 * i as f64).collect();
    check_derivatives(|t| bump.sample(t), &times);
    let peak = peak_rate(|t| bump.sample(t));
    assert!((peak - 0.1030).abs() < 5e-5, "peak bump rate {peak}");
    // Peak at 2 * 64 * 0.15 = 19.2 tau^3(1-tau)^3 at tau = 1/2: 0.15 rad.
    assert!((bump.sample(3.5).theta_d - 0.15).abs() < 1e-15);
    assert_eq!(bump.sample(0.9), Reference::default());
    assert_eq!(bump.sample(6.2), Reference::default());
}

#[test]
fn sine_derivatives_and_peak() {
    let sine = SineShape::default();
    let times: Vec<f64> = (0..=180).map(|i| 0.5123 + 0.05 * i as f64).collect();
    check_derivatives(|t| sine.sample(t), &times);
    let peak = peak_rate(|t| sine.sample(t));
    assert!((peak - 0.0402).abs() < 5e-5, "peak sine rate {peak}");
    // After the window, a plain sine of amplitude A.
    let t = 1.0 + 5.0 + 1.25;
    assert!((sine.sample(t).theta_d - 0.032).abs() < 1e-12);
    assert_eq!(sine.sample(1.0), Reference::default());
}

#[test]
fn smoothstep_is_c2_at_its_ends() {
    assert_eq!(smoothstep5(0.0), (0.0, 0.0, 0.0));
    assert_eq!(smoothstep5(1.0), (1.0, 0.0, 0.0));
    let (v, d1, d2) = smoothstep5(1e-6);
    assert!(v < 1e-16 && d1 < 1e-10 && d2 < 1e-4);
    let (v, d1, d2) = smoothstep5(0.5);
    assert!((v - 0.5).abs() < 1e-15 && (d1 - 1.875).abs() < 1e-15 && d2.abs() < 1e-15);
}

//! The scheduler of docs/model.md, section 'Fuzzy scheduler': reference values, range,
//! `r = 2p - 1` and fast form == literal oracle.

use proptest::prelude::*;
use tsmc_control::fuzzy::{fuzzy_inputs, schedule, schedule_literal};

const REFERENCE: [((f64, f64), (f64, f64)); 6] = [
    ((0.0, 0.0), (0.75, 0.5)),
    ((1.0, 1.0), (0.96, 0.92)),
    ((-1.0, -1.0), (0.54, 0.08)),
    ((0.25, 0.25), (0.8125, 0.625)),
    ((0.5, 0.0), (0.875, 0.75)),
    ((0.3, -0.7), (0.6975806451613, 0.3951612903226)),
];

#[test]
fn reference_values_of_section_5() {
    for ((x1, x2), (p, r)) in REFERENCE {
        // The last reference is printed with 13 digits.
        let tol = if x2 == -0.7 { 1e-12 } else { 1e-14 };
        for (name, got) in [
            ("fast", schedule(x1, x2)),
            ("literal", schedule_literal(x1, x2)),
        ] {
            assert!(
                (got.p - p).abs() <= tol && (got.r - r).abs() <= tol,
                "{name} ({x1}, {x2}) -> ({}, {}), expected ({p}, {r})",
                got.p,
                got.r
            );
        }
    }
}

#[test]
fn exact_fraction_of_the_last_reference() {
    // (0.3, -0.7): clip levels NH = 0.4, Z = 0.6; the sums are rational and
    // give r = 49/124.
    let got = schedule(0.3, -0.7);
    assert!((got.r - 49.0 / 124.0).abs() < 1e-15, "{}", got.r);
}

#[test]
fn inputs_are_saturated() {
    assert_eq!(fuzzy_inputs(0.05, -3e-4, 0.01, 1e-4), (1.0, -1.0));
    let (x1, x2) = fuzzy_inputs(0.003, 2e-5, 0.01, 1e-4);
    assert!((x1 - 0.3).abs() < 1e-15 && (x2 - 0.2).abs() < 1e-15);
    let far = schedule(7.0, -9.0);
    let edge = schedule(1.0, -1.0);
    assert_eq!(far, edge);
}

#[test]
fn fast_equals_literal_on_a_dense_grid() {
    // 205 x 205 grid of step 0.01 on [-1.02, 1.02]: hits every peak and
    // kink (multiples of 0.25) and both saturation boundaries, plus points
    // just beyond them.
    let mut worst: f64 = 0.0;
    let n = 204;
    for i in 0..=n {
        for j in 0..=n {
            let x1 = -1.02 + 2.04 * i as f64 / n as f64;
            let x2 = -1.02 + 2.04 * j as f64 / n as f64;
            let fast = schedule(x1, x2);
            let literal = schedule_literal(x1, x2);
            worst = worst
                .max((fast.p - literal.p).abs())
                .max((fast.r - literal.r).abs());
        }
    }
    for x1 in [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0] {
        for x2 in [-1.0, -0.5, -0.125, 0.0, 0.375, 0.5, 1.0] {
            for d in [-1e-12, 0.0, 1e-12] {
                let fast = schedule(x1 + d, x2 - d);
                let literal = schedule_literal(x1 + d, x2 - d);
                worst = worst
                    .max((fast.p - literal.p).abs())
                    .max((fast.r - literal.r).abs());
            }
        }
    }
    assert!(worst <= 1e-12, "worst difference {worst:e}");
}

#[test]
fn nan_input_gives_nan() {
    assert!(schedule(f64::NAN, 0.0).p.is_nan());
    assert!(schedule_literal(0.0, f64::NAN).r.is_nan());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn surface_range_shared_table_and_oracle(x1 in -1.2f64..1.2, x2 in -1.2f64..1.2) {
        let fast = schedule(x1, x2);
        let literal = schedule_literal(x1, x2);
        prop_assert!(fast.p >= 0.54 - 1e-15 && fast.p <= 0.96 + 1e-15, "p = {}", fast.p);
        prop_assert!(fast.r >= 0.08 - 1e-15 && fast.r <= 0.92 + 1e-15, "r = {}", fast.r);
        prop_assert!((fast.r - (2.0 * fast.p - 1.0)).abs() <= 2e-15);
        prop_assert!((literal.r - (2.0 * literal.p - 1.0)).abs() <= 1e-14);
        prop_assert!((fast.p - literal.p).abs() <= 1e-12, "p {} vs {}", fast.p, literal.p);
        prop_assert!((fast.r - literal.r).abs() <= 1e-12, "r {} vs {}", fast.r, literal.r);
    }
}

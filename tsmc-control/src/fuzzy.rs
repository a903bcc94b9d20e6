//! The Mamdani scheduler of `p` and `r` (docs/model.md, section 'Fuzzy scheduler').
//!
//! Inputs `x1 = sat(e / E1)`, `x2 = sat(w_tip / E2)`; five triangular input
//! sets NO, NH, Z, PH, PO (peaks -1, -0.5, 0, 0.5, 1, half-width 0.5); the
//! 25 rules of [`RULES`]; AND = min, implication = min, aggregation = max;
//! centroid over 101 equally spaced points of the output universe, with five
//! triangular output sets centred at `lo + k (hi - lo)/4`, half-width
//! `(hi - lo)/4`, on `p in [0.5, 1]` and `r in [0, 1]`.
//!
//! Two implementations:
//! - [`schedule_literal`] evaluates all 25 rules at all 101 points for each
//!   output, exactly as written; it is the test oracle.
//! - [`schedule`] is the exact fast form the controller uses. At most two
//!   input sets are nonzero per input, so at most four rules fire. Both
//!   output universes carry the same normalised aggregate (the output sets
//!   are the same triangles mapped affinely), so one centroid `c` in
//!   `[0, 1]` gives `r = c` and `p = 0.5 + 0.5 c`. The aggregate is
//!   piecewise linear with at most four pieces per quarter of the universe;
//!   the 101-point sums of `A` and `u A` over each piece are arithmetic
//!   series, summed in closed form.

use crate::power::sat;

/// Index of the linguistic sets NO, NH, Z, PH, PO.
pub const SET_NAMES: [&str; 5] = ["NO", "NH", "Z", "PH", "PO"];

/// Rule table (paper Table 3): `RULES[i][j]` is the output set for `e1` in
/// set `i` and `e2` in set `j` (0 = NO .. 4 = PO).
pub const RULES: [[usize; 5]; 5] = [
    [0, 0, 1, 2, 2],
    [1, 1, 2, 2, 3],
    [1, 2, 2, 3, 3],
    [2, 2, 3, 3, 4],
    [2, 3, 3, 4, 4],
];

/// Number of points of the centroid sum over the output universe.
pub const OUTPUT_POINTS: usize = 101;

/// Universe of `p`.
pub const P_UNIVERSE: (f64, f64) = (0.5, 1.0);
/// Universe of `r`.
pub const R_UNIVERSE: (f64, f64) = (0.0, 1.0);

/// Scheduled exponents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Exponent of the sliding surface, in `[0.54, 0.96]`.
    pub p: f64,
    /// Exponent of the reaching law, in `[0.08, 0.92]`.
    pub r: f64,
}

/// The normalised fuzzy inputs `(sat(e / E1), sat(w_tip / E2))`.
#[inline]
pub fn fuzzy_inputs(e: f64, w_tip: f64, e1: f64, e2: f64) -> (f64, f64) {
    (sat(e / e1), sat(w_tip / e2))
}

#[inline]
fn triangle(x: f64, centre: f64, half_width: f64) -> f64 {
    (1.0 - (x - centre).abs() / half_width).max(0.0)
}

/// Literal Mamdani evaluation (25 rules x 101 points per output); the test
/// oracle for [`schedule`]. Inputs are saturated to `[-1, 1]` first.
pub fn schedule_literal(x1: f64, x2: f64) -> Schedule {
    let (x1, x2) = (sat(x1), sat(x2));
    if x1.is_nan() || x2.is_nan() {
        return Schedule {
            p: f64::NAN,
            r: f64::NAN,
        };
    }
    let mut mu1 = [0.0; 5];
    let mut mu2 = [0.0; 5];
    for i in 0..5 {
        let centre = -1.0 + 0.5 * i as f64;
        mu1[i] = triangle(x1, centre, 0.5);
        mu2[i] = triangle(x2, centre, 0.5);
    }
    let centroid = |(lo, hi): (f64, f64)| {
        let width = hi - lo;
        let (mut num, mut den) = (0.0, 0.0);
        for m in 0..OUTPUT_POINTS {
            let y = lo + width * m as f64 / (OUTPUT_POINTS - 1) as f64;
            let mut aggregate: f64 = 0.0;
            for (i, row) in RULES.iter().enumerate() {
                for (j, &k) in row.iter().enumerate() {
                    let firing = mu1[i].min(mu2[j]);
                    let centre = lo + k as f64 * width / 4.0;
                    let implied = firing.min(triangle(y, centre, width / 4.0));
                    aggregate = aggregate.max(implied);
                }
            }
            num += y * aggregate;
            den += aggregate;
        }
        num / den
    };
    Schedule {
        p: centroid(P_UNIVERSE),
        r: centroid(R_UNIVERSE),
    }
}

/// The two nonzero memberships of `x in [-1, 1]`: lower set index and the
/// memberships of that set and the next one.
#[inline]
fn memberships(x: f64) -> (usize, f64, f64) {
    let y = 2.0 * (x + 1.0);
    // y is in [0, 4]; the truncating cast is floor here.
    let lower = (y as usize).min(3);
    let frac = y - lower as f64;
    (lower, 1.0 - frac, frac)
}

/// `ceil(x)` for `x` in `[0, 25]` without the library call.
#[inline]
fn ceil_small(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) < x {
        i + 1
    } else {
        i
    }
}

/// Points per quarter of the output universe.
const QUARTER: f64 = 25.0;

/// Adds `sum_j (alpha + beta j/25)` and `sum_j (alpha + beta j/25) u_j`, with
/// `u_j = (25 quarter + j)/100`, over the grid points `j` with
/// `t_start <= j/25 < t_end` (boundaries given already as `ceil(25 t)`).
#[inline]
fn add_piece(sums: &mut (f64, f64), quarter: f64, j_start: i64, j_end: i64, alpha: f64, beta: f64) {
    if j_end <= j_start {
        return;
    }
    let (lo, hi) = (j_start as f64, (j_end - 1) as f64);
    let count = hi - lo + 1.0;
    let sum_j = 0.5 * (lo + hi) * count;
    let cumulative_sq = |m: f64| m * (m + 1.0) * (2.0 * m + 1.0) / 6.0;
    let sum_j2 = cumulative_sq(hi) - cumulative_sq(lo - 1.0);
    let sum_a = alpha * count + beta * sum_j / QUARTER;
    let sum_ja = alpha * sum_j + beta * sum_j2 / QUARTER;
    sums.0 += sum_a;
    sums.1 += (QUARTER * quarter * sum_a + sum_ja) / 100.0;
}

/// Fast exact scheduler (see the module documentation); agrees with
/// [`schedule_literal`] to rounding (about 1e-15). Inputs are saturated to
/// `[-1, 1]` first; a NaN input gives NaN outputs.
#[inline]
pub fn schedule(x1: f64, x2: f64) -> Schedule {
    let (x1, x2) = (sat(x1), sat(x2));
    if x1.is_nan() || x2.is_nan() {
        return Schedule {
            p: f64::NAN,
            r: f64::NAN,
        };
    }
    let (i0, a0, a1) = memberships(x1);
    let (j0, b0, b1) = memberships(x2);
    // Clip level of each output set: max over the (at most 4) firing rules.
    let mut clip = [0.0f64; 5];
    for (i, mu_i) in [(i0, a0), (i0 + 1, a1)] {
        for (j, mu_j) in [(j0, b0), (j0 + 1, b1)] {
            let k = RULES[i][j];
            clip[k] = clip[k].max(mu_i.min(mu_j));
        }
    }
    // On quarter k (t in [0, 1)), the aggregate is
    // max(min(a, 1 - t), min(b, t)) with a = clip[k], b = clip[k + 1]:
    // the falling part up to the crossing t*, the rising part after it.
    let mut sums = (0.0, 0.0);
    for k in 0..4 {
        let (a, b) = (clip[k], clip[k + 1]);
        if a == 0.0 && b == 0.0 {
            // At most three adjacent sets fire: this quarter is all zero.
            continue;
        }
        let t_cross = if a >= 0.5 && b >= 0.5 {
            0.5
        } else if a <= b {
            a
        } else {
            1.0 - b
        };
        let t_fall = (1.0 - a).min(t_cross);
        let t_rise_end = b.max(t_cross);
        let j_fall = ceil_small(QUARTER * t_fall);
        let j_cross = ceil_small(QUARTER * t_cross);
        let j_rise_end = ceil_small(QUARTER * t_rise_end);
        let j_last = QUARTER as i64;
        let quarter = k as f64;
        add_piece(&mut sums, quarter, 0, j_fall, a, 0.0);
        add_piece(&mut sums, quarter, j_fall, j_cross, 1.0, -1.0);
        add_piece(&mut sums, quarter, j_cross, j_rise_end, 0.0, 1.0);
        add_piece(&mut sums, quarter, j_rise_end, j_last, b, 0.0);
    }
    // The end point u = 1 (t = 1 on the last quarter), where A = clip[4].
    sums.0 += clip[4];
    sums.1 += clip[4];
    let centroid = sums.1 / sums.0;
    Schedule {
        p: P_UNIVERSE.0 + (P_UNIVERSE.1 - P_UNIVERSE.0) * centroid,
        r: R_UNIVERSE.0 + (R_UNIVERSE.1 - R_UNIVERSE.0) * centroid,
    }
}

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
    let lower = (y as i64).clamp(0, 3) as usize;
    let frac = y - lower as f64;
    (lower, 1.0 - frac, frac)
}

/// `ceil(x)` for `x` in `[0, 25]` without the library call, as a table index (below
/// [`INDICES`] for any `x`).
#[inline]
fn ceil_small(x: f64) -> usize {
    // Adding 2^52 rounds x to the nearest integer, which the low bits of the sum then hold
    // (no float-to-integer conversion).
    const SHIFT: f64 = 4_503_599_627_370_496.0;
    let shifted = x + SHIFT;
    let nearest = shifted - SHIFT;
    let index = (shifted.to_bits() & 0x1f) as usize;
    index + usize::from(nearest < x)
}

/// Points per quarter of the output universe.
const QUARTER: f64 = 25.0;

/// [`QUARTER`] as an index: the grid points `j = 0..25` of a quarter, `j / 25` its `t`.
const QUARTER_POINTS: usize = 25;

/// `25 k`, the first grid point of quarter `k` of the output universe (exact).
const QUARTER_OFFSETS: [f64; 4] = [0.0, QUARTER, 2.0 * QUARTER, 3.0 * QUARTER];

/// Entries of the tables indexed by [`ceil_small`]: every index its 5 low bits and one more can
/// give (only `0..=25` occur), so that the look-ups need no bounds check.
const INDICES: usize = 33;

/// `sum_j (alpha + beta j/25)` and `sum_j (alpha + beta j/25) j` over the grid points
/// `j_start <= j < j_end` of a quarter, `(0, 0)` for an empty range: the count, `sum j` and
/// `sum j^2` are exact integers (below 2^16) and the two sums are
/// `alpha count + beta (sum j)/25` and `alpha (sum j) + beta (sum j^2)/25`, rounded in that
/// order. Evaluated at compile time for the falling and rising pieces ([`FALLING`],
/// [`RISING`]), whose `alpha`, `beta` are constants.
const fn piece_sums(j_start: usize, j_end: usize, alpha: f64, beta: f64) -> (f64, f64) {
    if j_end <= j_start {
        return (0.0, 0.0);
    }
    let (lo, hi) = (j_start as f64, (j_end - 1) as f64);
    let count = hi - lo + 1.0;
    let sum_j = 0.5 * (lo + hi) * count;
    let sum_j2 = cumulative_squares(hi) - cumulative_squares(lo - 1.0);
    (
        alpha * count + beta * sum_j / QUARTER,
        alpha * sum_j + beta * sum_j2 / QUARTER,
    )
}

/// `sum_{j <= m} j^2 = m (m + 1) (2 m + 1) / 6` for an integer `m >= -1` (exact here).
const fn cumulative_squares(m: f64) -> f64 {
    m * (m + 1.0) * (2.0 * m + 1.0) / 6.0
}

/// A table of [`piece_sums`] over all `j_start, j_end` below [`INDICES`].
type PieceTable = [[(f64, f64); INDICES]; INDICES];

const fn piece_table(alpha: f64, beta: f64) -> PieceTable {
    let mut table = [[(0.0, 0.0); INDICES]; INDICES];
    let mut j_start = 0;
    while j_start < INDICES {
        let mut j_end = 0;
        while j_end < INDICES {
            table[j_start][j_end] = piece_sums(j_start, j_end, alpha, beta);
            j_end += 1;
        }
        j_start += 1;
    }
    table
}

/// The falling piece `A = 1 - t` of a quarter: `alpha = 1`, `beta = -1`.
static FALLING: PieceTable = piece_table(1.0, -1.0);
/// The rising piece `A = t` of a quarter: `alpha = 0`, `beta = 1`.
static RISING: PieceTable = piece_table(0.0, 1.0);

/// Adds a piece's `sum A` and its `sum u A = (25 quarter sum A + sum j A) / 100` (with
/// `u_j = (25 quarter + j) / 100`) to the centroid's sums; `offset` is `25 quarter`.
#[inline(always)]
fn add_piece(sums: &mut (f64, f64), offset: f64, (sum_a, sum_ja): (f64, f64)) {
    sums.0 += sum_a;
    sums.1 += (offset * sum_a + sum_ja) / 100.0;
}

/// `(count, sum j)` of the grid points `0 <= j < j_end` ([`piece_sums`] with `alpha = 1`,
/// `beta = 0`: exact integers), for each `j_end`.
static FROM_START: [(f64, f64); INDICES] = counts_and_sums(true);
/// `(count, sum j)` of the grid points `j_start <= j < 25`, for each `j_start`.
static TO_END: [(f64, f64); INDICES] = counts_and_sums(false);

const fn counts_and_sums(from_start: bool) -> [(f64, f64); INDICES] {
    let mut table = [(0.0, 0.0); INDICES];
    let mut j = 0;
    while j < INDICES {
        table[j] = if from_start {
            piece_sums(0, j, 1.0, 0.0)
        } else {
            piece_sums(j, QUARTER_POINTS, 1.0, 0.0)
        };
        j += 1;
    }
    table
}

/// A constant piece `A = level` with `(count, sum j)` from [`FROM_START`] or [`TO_END`]:
/// [`piece_sums`] with `alpha = level`, `beta = 0`, i.e. `(level count, level sum j)` (the
/// `beta` terms are `+0` and `level count >= 0`, so adding them changes no bit).
#[inline(always)]
fn flat_piece(level: f64, (count, sum_j): (f64, f64)) -> (f64, f64) {
    (level * count, level * sum_j)
}

/// The larger of two numbers that are not NaN (both orders give the same bits: no operand is
/// `-0` here).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The smaller of two numbers that are not NaN.
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Fast exact scheduler (see the module documentation); agrees with
/// [`schedule_literal`] to rounding (about 1e-15). Inputs are saturated to
/// `[-1, 1]` first; a NaN input gives NaN outputs.
///
/// On quarter `k` (`t in [0, 1)`) the aggregate is `max(min(a, 1 - t), min(b, t))` with
/// `a = clip[k]`, `b = clip[k + 1]`: constant `a` up to `t_fall = 1 - a`, falling to the
/// crossing `t*`, rising to `t_rise = b`, constant `b` after. Three cases: both `a, b >= 1/2`
/// (`t* = 1/2`, all four pieces); `a <= b` otherwise (`a < 1/2`, `t* = t_fall = a`: no
/// falling piece); `a > b` otherwise (`b < 1/2`, `t* = t_rise = 1 - b`: no rising piece).
/// Each nonempty piece adds its sums in the order constant, falling, rising, constant, quarter
/// after quarter; the falling and rising pieces' sums come from tables computed with the same
/// arithmetic at compile time.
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
            clip[k] = larger(clip[k], smaller(mu_i, mu_j));
        }
    }
    let mut sums = (0.0, 0.0);
    for k in 0..4 {
        let offset = QUARTER_OFFSETS[k];
        let (a, b) = (clip[k], clip[k + 1]);
        if a == 0.0 && b == 0.0 {
            // At most three adjacent sets fire: this quarter is all zero.
            continue;
        }
        if a >= 0.5 && b >= 0.5 {
            let j_fall = ceil_small(QUARTER * (1.0 - a));
            let j_cross = ceil_small(QUARTER * 0.5);
            let j_rise = ceil_small(QUARTER * b);
            add_piece(&mut sums, offset, flat_piece(a, FROM_START[j_fall]));
            add_piece(&mut sums, offset, FALLING[j_fall][j_cross]);
            add_piece(&mut sums, offset, RISING[j_cross][j_rise]);
            add_piece(&mut sums, offset, flat_piece(b, TO_END[j_rise]));
        } else if a <= b {
            let j_cross = ceil_small(QUARTER * a);
            let j_rise = ceil_small(QUARTER * b);
            add_piece(&mut sums, offset, flat_piece(a, FROM_START[j_cross]));
            add_piece(&mut sums, offset, RISING[j_cross][j_rise]);
            add_piece(&mut sums, offset, flat_piece(b, TO_END[j_rise]));
        } else {
            let j_fall = ceil_small(QUARTER * (1.0 - a));
            let j_cross = ceil_small(QUARTER * (1.0 - b));
            add_piece(&mut sums, offset, flat_piece(a, FROM_START[j_fall]));
            add_piece(&mut sums, offset, FALLING[j_fall][j_cross]);
            add_piece(&mut sums, offset, flat_piece(b, TO_END[j_cross]));
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The previous form of [`schedule`]: every quarter through the crossing `t*` and four
    /// `add_piece` calls with the sums evaluated at run time. [`schedule`] must give its bits.
    fn schedule_by_pieces(x1: f64, x2: f64) -> Schedule {
        fn ceil_small(x: f64) -> i64 {
            let i = x as i64;
            if (i as f64) < x {
                i + 1
            } else {
                i
            }
        }
        fn add_piece(
            sums: &mut (f64, f64),
            quarter: f64,
            j_start: i64,
            j_end: i64,
            alpha: f64,
            beta: f64,
        ) {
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
        let (x1, x2) = (sat(x1), sat(x2));
        if x1.is_nan() || x2.is_nan() {
            return Schedule {
                p: f64::NAN,
                r: f64::NAN,
            };
        }
        let memberships = |x: f64| {
            let y = 2.0 * (x + 1.0);
            let lower = (y as usize).min(3);
            let frac = y - lower as f64;
            (lower, 1.0 - frac, frac)
        };
        let (i0, a0, a1) = memberships(x1);
        let (j0, b0, b1) = memberships(x2);
        let mut clip = [0.0f64; 5];
        for (i, mu_i) in [(i0, a0), (i0 + 1, a1)] {
            for (j, mu_j) in [(j0, b0), (j0 + 1, b1)] {
                let k = RULES[i][j];
                clip[k] = clip[k].max(mu_i.min(mu_j));
            }
        }
        let mut sums = (0.0, 0.0);
        for k in 0..4 {
            let (a, b) = (clip[k], clip[k + 1]);
            if a == 0.0 && b == 0.0 {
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
        sums.0 += clip[4];
        sums.1 += clip[4];
        let centroid = sums.1 / sums.0;
        Schedule {
            p: P_UNIVERSE.0 + (P_UNIVERSE.1 - P_UNIVERSE.0) * centroid,
            r: R_UNIVERSE.0 + (R_UNIVERSE.1 - R_UNIVERSE.0) * centroid,
        }
    }

    fn assert_same_bits(x1: f64, x2: f64) {
        let (new, old) = (schedule(x1, x2), schedule_by_pieces(x1, x2));
        assert_eq!(
            (new.p.to_bits(), new.r.to_bits()),
            (old.p.to_bits(), old.r.to_bits()),
            "({x1:e}, {x2:e}): ({}, {}) against ({}, {})",
            new.p,
            new.r,
            old.p,
            old.r
        );
    }

    /// Inputs whose memberships and clip levels fall on the grid points of the centroid sum
    /// (multiples of `1/100` and `1/200`) and on the case boundaries (`1/2`), and one unit in
    /// the last place either side of them.
    #[test]
    fn the_tables_give_the_bits_of_the_pieces_on_every_breakpoint() {
        let mut inputs = Vec::new();
        for m in -220..=220 {
            let x = m as f64 / 200.0;
            inputs.extend([
                x,
                f64::from_bits(x.to_bits() + 1),
                f64::from_bits(x.to_bits() - 1),
            ]);
        }
        inputs.extend([0.0, -0.0, 1.0, -1.0, 2.0, -2.0]);
        let mut distinct = std::collections::HashSet::new();
        for &x1 in &inputs {
            for &x2 in &inputs {
                assert_same_bits(x1, x2);
                distinct.insert(schedule(x1, x2).p.to_bits());
            }
        }
        // The inputs reach many different schedules, not a few saturated ones.
        assert!(distinct.len() > 10_000, "{} distinct p", distinct.len());
    }

    #[test]
    fn the_tables_give_the_bits_of_the_pieces_on_random_inputs() {
        // xorshift64*: 1 000 000 uniform pairs on [-1.1, 1.1]^2.
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut uniform = || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
            -1.1 + 2.2 * (bits as f64 / (1u64 << 53) as f64)
        };
        for _ in 0..1_000_000 {
            let (x1, x2) = (uniform(), uniform());
            assert_same_bits(x1, x2);
        }
    }

    #[test]
    fn the_falling_and_rising_tables_hold_the_sums_of_their_ranges() {
        // Spot values: A = 1 - j/25 over j = 3..5 sums to (22 + 21 + 20)/25, A = j/25 over
        // j = 0..25 to 300/25; sum j A for the latter is sum j^2 / 25 = 4900/25.
        assert_eq!(FALLING[3][6].0, 3.0 - 12.0 / 25.0);
        assert_eq!(RISING[0][25], (300.0 / 25.0, 4900.0 / 25.0));
        assert_eq!(RISING[7][7], (0.0, 0.0));
        assert_eq!(FALLING[9][2], (0.0, 0.0));
        assert_eq!(FROM_START[4], (4.0, 6.0));
        assert_eq!(TO_END[22], (3.0, 69.0));
        assert_eq!((FROM_START[0], TO_END[25]), ((0.0, 0.0), (0.0, 0.0)));
    }
}

//! The value reference -> variable-table position lookup that every Get and Set makes: a dense
//! array when the value references are small (as in both FMUs here), a sorted list searched by
//! bisection otherwise. No hashing and no allocation per call.
//!
//! Beside each position it keeps the variable's [`Access`]: what the fast path of Get and Set
//! checks, precomputed from the rules of [`crate::fsm`] so that the two cannot disagree.

use crate::definition::{
    BaseType, ModelBox, ValueReference, Variable, VariableAccess, VariableType,
};
use crate::fsm::{check_get, check_set, Call, FsmState};
use crate::table::RealPlan;

/// The call that sets `variable`: `fmi2SetReal` for a Real, which continuous-time mode allows
/// too, [`Call::SetValues`] otherwise.
pub const fn set_call(variable: &Variable) -> Call {
    match variable.kind {
        VariableType::Real { .. } => Call::SetReal,
        _ => Call::SetValues,
    }
}

/// Value references below this are looked up in a dense array.
const DENSE_LIMIT: ValueReference = 1 << 16;
const ABSENT: u32 = u32::MAX;

/// One variable as the fast path of Get and Set sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Access {
    /// The variable's base type: a Get or Set with the functions of another type is refused.
    pub base: BaseType,
    /// The states (bits of [`FsmState::bit`]) in which a Get of it passes every check.
    pub readable_in: u16,
    /// The states in which a Set of it passes every check but the value's.
    pub settable_in: u16,
    /// The range a value to be set must lie in (infinite where the table declares none).
    /// This is its lower end: the table's `min`, in the variable's unit (an Integer's as an
    /// exact f64), `-inf` where none is declared.
    pub min: f64,
    /// The upper end of the range: the table's `max`, in the variable's unit, `+inf` where none
    /// is declared.
    pub max: f64,
}

impl Access {
    /// What an undeclared value reference gets: no state allows anything.
    pub const NONE: Access = Access {
        base: BaseType::String,
        readable_in: 0,
        settable_in: 0,
        min: f64::NAN,
        max: f64::NAN,
    };

    /// Built from the same rules the slow path reports with: [`Call::is_allowed_in`] for the
    /// call, [`check_get`]/[`check_set`] for the variable in each state.
    pub fn of(variable: &Variable) -> Self {
        let states = |call: Call, rule: fn(FsmState, &Variable) -> Result<(), &'static str>| {
            FsmState::ALL
                .into_iter()
                .filter(|&s| call.is_allowed_in(s) && rule(s, variable).is_ok())
                .fold(0, |bits, s| bits | s.bit())
        };
        let (min, max) = match variable.kind {
            VariableType::Real { min, max, .. } => (min, max),
            VariableType::Integer { min, max, .. } => (min.map(f64::from), max.map(f64::from)),
            VariableType::Boolean { .. } => (None, None),
        };
        Access {
            base: variable.base_type(),
            readable_in: states(Call::GetValues, check_get),
            settable_in: states(set_call(variable), check_set),
            min: min.unwrap_or(f64::NEG_INFINITY),
            max: max.unwrap_or(f64::INFINITY),
        }
    }

    /// Whether `value` passes the value check of a Set (finite and within the range); the
    /// Integer and Boolean values of the FMI API are exact in an `f64`.
    #[inline]
    pub fn accepts(&self, value: f64) -> bool {
        value.is_finite() && value >= self.min && value <= self.max
    }
}

/// Bits per base type in the masks of [`Fast`]: one per state (nine with Model Exchange), so
/// that the five base types fit in 64 bits.
const STATE_BITS: u32 = 12;
const _: () = assert!(FsmState::ALL.len() <= STATE_BITS as usize && 5 * STATE_BITS <= 64);

/// The bit of a (base type, state) pair in the fast-path masks of [`VariableIndex`]: twelve
/// bits per base type, one per state.
#[inline]
pub const fn key(base: BaseType, state: FsmState) -> u64 {
    1 << (base as u32 * STATE_BITS + state as u32)
}

/// The spread of a state set (bits of [`FsmState::bit`]) over the bits of `base` in a mask.
const fn spread(base: BaseType, states: u16) -> u64 {
    (states as u64) << (base as u32 * STATE_BITS)
}

/// What the fast path of one Get or Set needs of one value reference, in one dense entry: a
/// Get passes every check iff `get & key(base, state) != 0`, a Set iff
/// `set & key(base, state) != 0` and the value is finite and within `[min, max]`. Built from
/// [`Access`], so the two cannot disagree.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fast {
    get: u64,
    set: u64,
    min: f64,
    max: f64,
}

const ABSENT_FAST: Fast = Fast {
    get: 0,
    set: 0,
    min: f64::NAN,
    max: f64::NAN,
};

impl Fast {
    fn of(access: &Access) -> Self {
        Fast {
            get: spread(access.base, access.readable_in),
            set: spread(access.base, access.settable_in),
            min: access.min,
            max: access.max,
        }
    }
}

/// The interval `[low, high]` a value of a Set must lie in: the declared range narrowed to the
/// finite numbers, so that one pair of comparisons tests both "finite" and "within `[min, max]`"
/// (a NaN fails both comparisons, an infinity one of them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The smallest value accepted, in the variable's unit: `max(min, -f64::MAX)`.
    pub low: f64,
    /// The largest value accepted, in the variable's unit: `min(max, f64::MAX)`.
    pub high: f64,
}

impl Bounds {
    /// The interval of a value without a declared range: the finite numbers.
    pub const FINITE: Bounds = Bounds {
        low: -f64::MAX,
        high: f64::MAX,
    };

    /// `[max(min, -f64::MAX), min(max, f64::MAX)]`; a NaN bound (an undeclared value
    /// reference) gives an interval no value lies in.
    fn of(min: f64, max: f64) -> Self {
        if min.is_nan() || max.is_nan() {
            return Bounds {
                low: f64::NAN,
                high: f64::NAN,
            };
        }
        Bounds {
            low: min.max(-f64::MAX),
            high: max.min(f64::MAX),
        }
    }

    /// Whether `value` is finite and within the declared range ([`Access::accepts`]).
    #[inline]
    pub fn accepts(&self, value: f64) -> bool {
        (value >= self.low) & (value <= self.high)
    }
}

/// What the fast path of a Set tests each value of a remembered array against
/// ([`Remembered::write_states`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ValueCheck<'a> {
    /// Every position's interval is `[-f64::MAX, f64::MAX]` (no declared range): a value passes
    /// iff it is finite.
    Finite,
    /// The interval of each position.
    Within(&'a [Bounds]),
}

/// The longest arrays whose comparison and finiteness check are written out for their length
/// (`with_length!`); longer ones go through a loop (and `memcmp`).
pub const UNROLLED: usize = 16;

/// `$body` with `$array` (a slice variable) rebound as `&[_; N]` for its length `N` when that
/// is at most [`UNROLLED`] (one jump on the length), else `$longer` with the slice.
macro_rules! with_length {
    ($array:ident, $body:expr, $longer:expr) => {
        with_length!(@arms $array, $body, $longer; 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
    };
    (@arms $array:ident, $body:expr, $longer:expr; $($n:literal)*) => {
        match $array.len() {
            $(
                $n => match <&[_; $n]>::try_from($array) {
                    Ok($array) => $body,
                    Err(_) => $longer,
                },
            )*
            _ => $longer,
        }
    };
}

/// Whether every one of the `N` values is finite: the `x - x` sum of [`ValueCheck::accepts`]
/// in two lanes (values `0, 2, 4, ...` and `1, 3, 5, ...`), which the compiler packs into one
/// register each pair; the lanes' sum is 0 exactly when every value is finite. The lanes
/// start with the first pair (not with zeros, which the compiler must add: `0 + x` is not `x`
/// for `x = -0`), and an odd last value is added to the lanes' sum.
#[inline(always)]
#[allow(clippy::eq_op)] // `x - x` is the finiteness test, not a zero
fn finite_in_lanes<T: Copy, const N: usize>(values: &[T; N], as_f64: impl Fn(T) -> f64) -> bool {
    let difference = |value: &T| {
        let x = as_f64(*value);
        x - x
    };
    let pairs = values.chunks_exact(2);
    let last = pairs.remainder();
    let mut pairs = pairs.map(|pair| [difference(&pair[0]), difference(&pair[1])]);
    let Some(mut lanes) = pairs.next() else {
        return last.iter().all(|value| difference(value) == 0.0);
    };
    for [even, odd] in pairs {
        lanes[0] += even;
        lanes[1] += odd;
    }
    last.iter()
        .fold(lanes[0] + lanes[1], |sum, value| sum + difference(value))
        == 0.0
}

/// Whether `remembered` holds the `N` value references of `asked`: the differences of the
/// positions up to the last multiple of four OR-ed together (no branch per position, and no
/// call; the compiler compares four at a time), and, when `N` is no multiple of four, the last
/// four positions compared as one 16-byte block (overlapping the ones before), so that an
/// array of 11 is three comparisons of four. Arrays of fewer than four are compared value by
/// value.
#[inline(always)]
fn equal_in_lanes<const N: usize>(
    asked: &[ValueReference; N],
    remembered: &[ValueReference],
) -> bool {
    let Ok(remembered) = <&[ValueReference; N]>::try_from(remembered) else {
        return false;
    };
    let fours = if N < 4 { N } else { N - N % 4 };
    let differ = remembered[..fours]
        .iter()
        .zip(&asked[..fours])
        .fold(0, |differ, (a, b)| differ | (a ^ b));
    differ == 0 && (fours == N || remembered[N - 4..] == asked[N - 4..])
}

impl ValueCheck<'_> {
    /// Whether every one of `values` passes its position's check ([`Bounds::accepts`]), each
    /// tested without a branch per value. For [`ValueCheck::Finite`], `x - x` is `+0` for every
    /// finite `x` and NaN for an infinity or a NaN, so the sum of them is 0 exactly when every
    /// value is finite (the answer of `Bounds::accepts` for `[-f64::MAX, f64::MAX]`); arrays of
    /// up to [`UNROLLED`] values are summed in two lanes with their length known at compile
    /// time (`with_length!`), so that the sum is straight-line code on pairs of values.
    #[inline]
    #[allow(clippy::eq_op)] // `x - x` is the finiteness test, not a zero
    pub fn accepts<T: Copy>(&self, values: &[T], as_f64: impl Fn(T) -> f64) -> bool {
        match self {
            ValueCheck::Finite => with_length!(values, finite_in_lanes(values, as_f64), {
                values.iter().fold(0.0, |sum, &value| {
                    let x = as_f64(value);
                    sum + (x - x)
                }) == 0.0
            }),
            ValueCheck::Within(bounds) => values
                .iter()
                .zip(bounds.iter())
                .fold(true, |all, (&value, b)| all & b.accepts(as_f64(value))),
        }
    }
}

/// Whether `remembered` and `asked` hold the same value references: compared value by value,
/// without a call, for arrays of up to [`UNROLLED`] (the comparison costs less than calling
/// `memcmp`), with `memcmp` beyond.
#[inline(always)]
fn same_contents(remembered: &[ValueReference], asked: &[ValueReference]) -> bool {
    if remembered.len() != asked.len() {
        return false;
    }
    with_length!(
        asked,
        equal_in_lanes(asked, remembered),
        remembered == asked
    )
}

/// A value-reference array that a `fmi2GetReal` or `fmi2SetReal` was made with, remembered
/// with what the fast path tests of it: the states in which a call with it passes every check
/// of the layer but the values' (its mask, [`VariableIndex::readable_mask`] or
/// [`VariableIndex::settable_mask`], folded with the states the call itself is allowed in)
/// and, for a Set, the [`Bounds`] of each position. A call whose array has the same contents
/// (compared on each call: the comparison stands in for the per-value lookups) tests the
/// current state against that set, one bit, and each value against its bounds.
///
/// With them it keeps the model's plan for the array ([`crate::VariableAccess::real_plan`],
/// from the position of each value's Real accessor), so that the values are read or written
/// without a switch over the value references, the `f64` fields in place.
#[derive(Clone, Debug)]
pub struct Remembered {
    vrs: Vec<ValueReference>,
    /// The states (bits of [`FsmState::bit`]) in which a call with `vrs` passes every check
    /// but the values'.
    passes_in: u16,
    bounds: Vec<Bounds>,
    /// Whether every one of `bounds` is `[-f64::MAX, f64::MAX]`.
    unbounded: bool,
    /// The model's plan, when every one of `vrs` has an accessor, else
    /// [`RealPlan::unplanned`].
    plan: RealPlan,
}

/// The states (bits of [`FsmState::bit`]) that `call` is allowed in and in which `mask` (of
/// [`VariableIndex::readable_mask`] or [`VariableIndex::settable_mask`]) has the bit of a
/// Real: where a call with the array passes every check but the values'. The call's own test
/// matters for an empty array, whose mask has every bit.
fn real_states(mask: u64, call: Call) -> u16 {
    FsmState::ALL
        .into_iter()
        .filter(|&state| call.is_allowed_in(state) && mask & key(BaseType::Real, state) != 0)
        .fold(0, |states, state| states | state.bit())
}

/// The states in which a `fmi2GetReal` whose array has the mask `mask` passes every check
/// ([`Remembered::read_states`]).
fn read_states_of(mask: u64) -> u16 {
    real_states(mask, Call::GetValues) & !FsmState::InitializationMode.bit()
}

impl Remembered {
    /// What a `fmi2GetReal` remembers before its first call: the empty array (whose mask has
    /// every bit), without a plan.
    pub fn reads() -> Self {
        Remembered {
            vrs: Vec::new(),
            passes_in: read_states_of(!0),
            bounds: Vec::new(),
            unbounded: true,
            plan: RealPlan::unplanned(),
        }
    }

    /// What a `fmi2SetReal` remembers before its first call, as [`Self::reads`].
    pub fn writes() -> Self {
        Remembered {
            passes_in: real_states(!0, Call::SetReal),
            ..Self::reads()
        }
    }

    /// The states in which a `fmi2GetReal` of `vrs` passes every check, from the remembered
    /// array when `vrs` has its contents, else computed and remembered: where the call is
    /// allowed and every one of `vrs` is a Real readable there. Initialization mode is left
    /// out: a Get there may first have to compute the initial values (after a Set), which the
    /// checks one by one see to.
    #[inline]
    pub fn read_states(
        &mut self,
        index: &VariableIndex,
        model: &dyn VariableAccess,
        vrs: &[ValueReference],
    ) -> u16 {
        if !same_contents(&self.vrs, vrs) {
            self.remember_read(index, model, vrs);
        }
        self.passes_in
    }

    #[cold]
    #[inline(never)]
    fn remember_read(
        &mut self,
        index: &VariableIndex,
        model: &dyn VariableAccess,
        vrs: &[ValueReference],
    ) {
        self.forget_and_take(index, model, vrs, false);
        self.passes_in = read_states_of(index.readable_mask(vrs));
    }

    /// The states in which a `fmi2SetReal` of `vrs` passes every check but the values', and
    /// the check of its values, remembered as for [`Self::read_states`].
    #[inline]
    pub fn write_states(
        &mut self,
        index: &VariableIndex,
        model: &dyn VariableAccess,
        vrs: &[ValueReference],
    ) -> (u16, ValueCheck<'_>) {
        if !same_contents(&self.vrs, vrs) {
            self.remember_write(index, model, vrs);
        }
        let check = if self.unbounded {
            ValueCheck::Finite
        } else {
            ValueCheck::Within(&self.bounds)
        };
        (self.passes_in, check)
    }

    #[cold]
    #[inline(never)]
    fn remember_write(
        &mut self,
        index: &VariableIndex,
        model: &dyn VariableAccess,
        vrs: &[ValueReference],
    ) {
        self.forget_and_take(index, model, vrs, true);
        self.passes_in = real_states(index.settable_mask(vrs, &mut self.bounds), Call::SetReal);
        self.unbounded = self.bounds.iter().all(|b| *b == Bounds::FINITE);
    }

    /// The passing path of a `fmi2GetReal` of `vrs` into `out` in `state`, all in one jump
    /// on the length: when `vrs` has the remembered contents (compared), a Get of them passes
    /// every check in `state` (the bit of [`Self::read_states`]) and the plan reads the whole
    /// array in place ([`RealPlan::read_array_in_place`]), the values are read and the answer
    /// is `true`. `false`, with nothing read and nothing remembered, in every other case: then
    /// [`Self::read_states`] and [`Self::plan`] decide, with their checks made again.
    #[inline(always)]
    pub fn read_in_place(
        &self,
        state: FsmState,
        vrs: &[ValueReference],
        model: &ModelBox,
        out: &mut [f64],
    ) -> bool {
        if self.passes_in & state.bit() == 0 || self.vrs.len() != vrs.len() {
            return false;
        }
        // An unplanned array's copies answer `false`.
        with_length!(vrs, self.read_array(&self.plan, vrs, model, out), false)
    }

    /// [`Self::read_in_place`] for an array of `N`.
    #[inline(always)]
    fn read_array<const N: usize>(
        &self,
        plan: &RealPlan,
        vrs: &[ValueReference; N],
        model: &ModelBox,
        out: &mut [f64],
    ) -> bool {
        let Ok(out) = <&mut [f64; N]>::try_from(out) else {
            return false;
        };
        equal_in_lanes(vrs, &self.vrs) && plan.read_array_in_place(model, out)
    }

    /// The passing path of a `fmi2SetReal` of `values` to `vrs` in `state`, as
    /// [`Self::read_in_place`]: when `vrs` has the remembered contents, a Set of them passes
    /// every check in `state` but the values' ([`Self::write_states`]), every value passes its
    /// check ([`ValueCheck::accepts`]) and the plan writes the whole array in place
    /// ([`RealPlan::write_array_in_place`]), the values are written and the answer is `true`;
    /// `false`, with nothing written, otherwise.
    #[inline(always)]
    pub fn write_in_place(
        &self,
        state: FsmState,
        vrs: &[ValueReference],
        model: &mut ModelBox,
        values: &[f64],
    ) -> bool {
        if self.passes_in & state.bit() == 0 || self.vrs.len() != vrs.len() {
            return false;
        }
        // An unplanned array's copies answer `false`.
        with_length!(vrs, self.write_array(&self.plan, vrs, model, values), false)
    }

    /// [`Self::write_in_place`] for an array of `N`.
    #[inline(always)]
    fn write_array<const N: usize>(
        &self,
        plan: &RealPlan,
        vrs: &[ValueReference; N],
        model: &mut ModelBox,
        values: &[f64],
    ) -> bool {
        let Ok(values) = <&[f64; N]>::try_from(values) else {
            return false;
        };
        if !equal_in_lanes(vrs, &self.vrs) {
            return false;
        }
        let accepted = if self.unbounded {
            finite_in_lanes(values, |x| x)
        } else {
            ValueCheck::Within(&self.bounds).accepts(values, |x| x)
        };
        accepted && plan.write_array_in_place(model, values)
    }

    /// The plan of the remembered array, if every one of its values has an accessor. Only
    /// meaningful right after [`Self::read_states`] or [`Self::write_states`] with the array
    /// of the call.
    #[inline]
    pub fn plan(&self) -> Option<&RealPlan> {
        (!self.plan.is_unplanned()).then_some(&self.plan)
    }

    fn forget_and_take(
        &mut self,
        index: &VariableIndex,
        model: &dyn VariableAccess,
        vrs: &[ValueReference],
        writes: bool,
    ) {
        self.vrs.clear();
        self.vrs.extend_from_slice(vrs);
        // An empty array needs no plan (and a model without accessors makes none).
        let positions: Option<Vec<u32>> = vrs
            .iter()
            .map(|&vr| {
                index
                    .get(vr)
                    .and_then(|position| model.real_accessor(vr, position))
            })
            .collect();
        self.plan = positions
            .filter(|positions| !positions.is_empty())
            .and_then(|positions| model.real_plan(&positions, writes))
            .unwrap_or_else(RealPlan::unplanned);
    }
}

/// A table position with the variable's [`Access`], side by side so that the fast path makes
/// one lookup.
#[derive(Clone, Copy, Debug)]
struct Entry {
    position: u32,
    access: Access,
}

const ABSENT_ENTRY: Entry = Entry {
    position: ABSENT,
    access: Access::NONE,
};

/// The variables of a table by value reference: the table position and [`Access`] of each,
/// in an array indexed by the value reference when all are below 2^16, in a list sorted by
/// value reference (binary search) otherwise.
#[derive(Clone, Debug)]
pub struct VariableIndex {
    dense: Vec<Entry>,
    /// Beside `dense`, what the fast path reads: one entry per value reference.
    fast: Vec<Fast>,
    sparse: Vec<(ValueReference, Entry)>,
}

impl VariableIndex {
    /// The index of `variables`; a value reference listed twice keeps its first position
    /// (`validate_definition` reports the duplicate).
    pub fn new(variables: &[Variable]) -> Self {
        let max = variables
            .iter()
            .map(|v| v.value_reference)
            .max()
            .unwrap_or(0);
        let entry = |position: usize, v: &Variable| Entry {
            position: position as u32,
            access: Access::of(v),
        };
        let mut index = VariableIndex {
            dense: Vec::new(),
            fast: Vec::new(),
            sparse: Vec::new(),
        };
        if max < DENSE_LIMIT {
            index.dense = vec![ABSENT_ENTRY; max as usize + 1];
            for (position, v) in variables.iter().enumerate().rev() {
                index.dense[v.value_reference as usize] = entry(position, v);
            }
            index.fast = index.dense.iter().map(|e| Fast::of(&e.access)).collect();
        } else {
            index.sparse = variables
                .iter()
                .enumerate()
                .map(|(position, v)| (v.value_reference, entry(position, v)))
                .collect();
            index
                .sparse
                .sort_by_key(|&(vr, entry)| (vr, entry.position));
            index.sparse.dedup_by_key(|&mut (vr, _)| vr);
        }
        index
    }

    #[inline]
    fn entry(&self, vr: ValueReference) -> &Entry {
        if self.sparse.is_empty() {
            self.dense.get(vr as usize).unwrap_or(&ABSENT_ENTRY)
        } else {
            match self.sparse.binary_search_by_key(&vr, |&(vr, _)| vr) {
                Ok(i) => &self.sparse[i].1,
                Err(_) => &ABSENT_ENTRY,
            }
        }
    }

    /// The table position of `vr`, if it is declared.
    #[inline]
    pub fn get(&self, vr: ValueReference) -> Option<usize> {
        let position = self.entry(vr).position;
        (position != ABSENT).then_some(position as usize)
    }

    /// Whether a Get of every one of `vrs` as `base` in `state` passes every check: one dense
    /// lookup and one mask test per value (the same answer as [`Access`] gives, by
    /// construction).
    #[inline]
    pub fn all_readable(&self, vrs: &[ValueReference], base: BaseType, state: FsmState) -> bool {
        let key = key(base, state);
        if self.sparse.is_empty() {
            vrs.iter().all(|&vr| {
                let fast = self.fast.get(vr as usize).unwrap_or(&ABSENT_FAST);
                fast.get & key != 0
            })
        } else {
            vrs.iter().all(|&vr| {
                let a = self.access(vr);
                a.base == base && a.readable_in & state.bit() != 0
            })
        }
    }

    /// Whether a Set of every one of `vrs` as `base` in `state` to the value beside it passes
    /// every check (the value's included: finite and within the declared range).
    #[inline]
    pub fn all_settable<T: Copy>(
        &self,
        vrs: &[ValueReference],
        values: &[T],
        base: BaseType,
        state: FsmState,
        as_f64: impl Fn(T) -> f64,
    ) -> bool {
        let key = key(base, state);
        if self.sparse.is_empty() {
            vrs.iter().zip(values).all(|(&vr, &value)| {
                let fast = self.fast.get(vr as usize).unwrap_or(&ABSENT_FAST);
                let x = as_f64(value);
                fast.set & key != 0 && x.is_finite() && x >= fast.min && x <= fast.max
            })
        } else {
            vrs.iter().zip(values).all(|(&vr, &value)| {
                let a = self.access(vr);
                a.base == base && a.settable_in & state.bit() != 0 && a.accepts(as_f64(value))
            })
        }
    }

    /// The mask a Get of the whole of `vrs` is tested with: the AND of each value's Get mask
    /// (0 for an undeclared one), so that `mask & key(base, state) != 0` iff every one of
    /// `vrs` is of type `base` and readable in `state` (the answer of [`Self::all_readable`]).
    pub fn readable_mask(&self, vrs: &[ValueReference]) -> u64 {
        vrs.iter().fold(!0, |mask, &vr| mask & self.fast_of(vr).get)
    }

    /// The Set counterpart of [`Self::readable_mask`], with the interval each value of a Set
    /// must lie in, per position (see [`Bounds`]).
    pub fn settable_mask(&self, vrs: &[ValueReference], bounds: &mut Vec<Bounds>) -> u64 {
        bounds.clear();
        vrs.iter().fold(!0, |mask, &vr| {
            let fast = self.fast_of(vr);
            bounds.push(Bounds::of(fast.min, fast.max));
            mask & fast.set
        })
    }

    /// The dense fast-path entry of `vr`, built from its [`Access`] when the index is sparse.
    #[inline]
    fn fast_of(&self, vr: ValueReference) -> Fast {
        if self.sparse.is_empty() {
            *self.fast.get(vr as usize).unwrap_or(&ABSENT_FAST)
        } else {
            Fast::of(self.access(vr))
        }
    }

    /// The [`Access`] of `vr`; [`Access::NONE`] if it is not declared.
    #[inline]
    pub fn access(&self, vr: ValueReference) -> &Access {
        &self.entry(vr).access
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::definition::{Causality, Initial, Variability};
    use crate::instance::{check_integer, check_real};

    /// Every combination of causality, variability and initial, as Real, Integer and Boolean,
    /// with and without a range.
    fn every_kind_of_variable() -> Vec<Variable> {
        use Causality::*;
        use Variability::*;
        let mut all = Vec::new();
        for causality in [
            Parameter,
            CalculatedParameter,
            Input,
            Output,
            Local,
            Independent,
        ] {
            for variability in [Constant, Fixed, Tunable, Discrete, Continuous] {
                for initial in [
                    None,
                    Some(Initial::Exact),
                    Some(Initial::Approx),
                    Some(Initial::Calculated),
                ] {
                    for mut v in [
                        Variable::real_parameter(1, "r", 0.0, None, "").with_range(-1.5, 2.0),
                        Variable::real_parameter(1, "r", 0.0, None, ""),
                        Variable::integer_parameter(2, "i", 0, ""),
                        Variable::boolean_parameter(3, "b", false, ""),
                    ] {
                        v.causality = causality;
                        v.variability = variability;
                        v.initial = initial;
                        all.push(v);
                    }
                }
            }
        }
        let mut ranged = Variable::integer_parameter(2, "i", 0, "");
        ranged.kind = VariableType::Integer {
            start: Some(0),
            min: Some(-3),
            max: Some(7),
        };
        all.push(ranged);
        all
    }

    /// A model without accessors: the remembered arrays have no plan.
    struct NoAccessors;

    impl VariableAccess for NoAccessors {
        fn get_real(&self, _: ValueReference) -> Option<f64> {
            None
        }
        fn set_real(&mut self, _: ValueReference, _: f64) -> bool {
            false
        }
        fn get_integer(&self, _: ValueReference) -> Option<i32> {
            None
        }
        fn set_integer(&mut self, _: ValueReference, _: i32) -> bool {
            false
        }
        fn get_boolean(&self, _: ValueReference) -> Option<bool> {
            None
        }
        fn set_boolean(&mut self, _: ValueReference, _: bool) -> bool {
            false
        }
    }

    #[test]
    fn the_fast_path_passes_exactly_what_the_checks_pass() {
        let reals = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.5000001,
            -1.5,
            0.0,
            2.0,
            2.0000001,
            1e300,
        ];
        let integers = [i32::MIN, -4, -3, 0, 7, 8, i32::MAX];
        let bases = [
            BaseType::Real,
            BaseType::Integer,
            BaseType::Boolean,
            BaseType::String,
            BaseType::Enumeration,
        ];
        for v in every_kind_of_variable() {
            let access = Access::of(&v);
            assert_eq!(access.base, v.base_type());
            let index = VariableIndex::new(std::slice::from_ref(&v));
            let vr = v.value_reference;
            let (mut reads, mut writes) = (Remembered::reads(), Remembered::writes());
            for state in FsmState::ALL {
                // The dense masks answer as `Access` does, for every base type asked.
                for base in bases {
                    let matches = base == v.base_type();
                    let readable = matches && access.readable_in & state.bit() != 0;
                    let settable = matches && access.settable_in & state.bit() != 0;
                    assert_eq!(
                        index.all_readable(&[vr], base, state),
                        readable,
                        "{v:?} {base:?} {state:?}"
                    );
                    assert!(
                        !index.all_readable(&[vr, vr + 100], base, state),
                        "undeclared"
                    );
                    for x in reals {
                        assert_eq!(
                            index.all_settable(&[vr], &[x], base, state, |x| x),
                            settable && access.accepts(x),
                            "{x} for {v:?} as {base:?} in {state:?}"
                        );
                    }
                }
                // The remembered states and bounds of a Real array answer as the call and the
                // dense masks do, remembered fresh or from an earlier call with the same array;
                // a Get in initialization mode is left to the checks one by one.
                let real_readable = Call::GetValues.is_allowed_in(state)
                    && state != FsmState::InitializationMode
                    && index.all_readable(&[vr], BaseType::Real, state);
                for remembered in [&mut Remembered::reads(), &mut reads] {
                    assert_eq!(
                        remembered.read_states(&index, &NoAccessors, &[vr]) & state.bit() != 0,
                        real_readable,
                        "remembered: {v:?} in {state:?}"
                    );
                }
                for x in reals {
                    let real_settable = Call::SetReal.is_allowed_in(state)
                        && index.all_settable(&[vr], &[x], BaseType::Real, state, |x| x);
                    for remembered in [&mut Remembered::writes(), &mut writes] {
                        let (states, check) = remembered.write_states(&index, &NoAccessors, &[vr]);
                        assert_eq!(
                            states & state.bit() != 0 && check.accepts(&[x], |x| x),
                            real_settable,
                            "remembered: {x} for {v:?} in {state:?}"
                        );
                    }
                }
                let undeclared =
                    Remembered::reads().read_states(&index, &NoAccessors, &[vr, vr + 100]);
                assert_eq!(undeclared, 0, "undeclared");
                let (states, _) =
                    Remembered::writes().write_states(&index, &NoAccessors, &[vr + 100, vr]);
                assert_eq!(states, 0, "undeclared");
                assert_eq!(Access::NONE.readable_in | Access::NONE.settable_in, 0);
                let readable = Call::GetValues.is_allowed_in(state) && check_get(state, &v).is_ok();
                let settable = set_call(&v).is_allowed_in(state) && check_set(state, &v).is_ok();
                assert_eq!(
                    access.readable_in & state.bit() != 0,
                    readable,
                    "{v:?} in {state:?}"
                );
                assert_eq!(
                    access.settable_in & state.bit() != 0,
                    settable,
                    "{v:?} in {state:?}"
                );
            }
            match v.kind {
                VariableType::Real { .. } => {
                    for x in reals {
                        assert_eq!(
                            access.accepts(x),
                            check_real(&v, x).is_ok(),
                            "{x} for {v:?}"
                        );
                    }
                }
                VariableType::Integer { .. } => {
                    for i in integers {
                        let fast = access.accepts(f64::from(i));
                        assert_eq!(fast, check_integer(&v, i).is_ok(), "{i} for {v:?}");
                    }
                }
                VariableType::Boolean { .. } => assert!(access.accepts(0.0)),
            }
        }
    }

    #[test]
    fn a_check_of_many_values_passes_exactly_when_each_value_passes_its_own() {
        let specials = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
            -0.0,
            5e-324,
            -1.0,
            3.0,
        ];
        let ranged = Bounds::of(-1.0, 2.0);
        for (i, &a) in specials.iter().enumerate() {
            for &b in &specials[i..] {
                let values = [0.5, a, 1.0, b, -0.25];
                let finite = values.iter().all(|x| Bounds::FINITE.accepts(*x));
                assert_eq!(
                    ValueCheck::Finite.accepts(&values, |x| x),
                    finite,
                    "{values:?}"
                );
                assert_eq!(finite, values.iter().all(|x| x.is_finite()), "{values:?}");
                let bounds = [Bounds::FINITE, ranged, Bounds::FINITE, ranged, ranged];
                let within = values.iter().zip(&bounds).all(|(x, b)| b.accepts(*x));
                assert_eq!(
                    ValueCheck::Within(&bounds).accepts(&values, |x| x),
                    within,
                    "{values:?}"
                );
            }
        }
        assert!(ValueCheck::Finite.accepts::<f64>(&[], |x| x));
    }

    #[test]
    fn a_finiteness_check_of_any_length_refuses_a_non_finite_value_at_any_position() {
        for n in 0..18 {
            let finite: Vec<f64> = (0..n)
                .map(|k| if k % 2 == 0 { f64::MAX } else { -f64::MAX })
                .collect();
            assert!(ValueCheck::Finite.accepts(&finite, |x| x), "{finite:?}");
            for k in 0..n {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut values = finite.clone();
                    values[k] = bad;
                    assert!(!ValueCheck::Finite.accepts(&values, |x| x), "{values:?}");
                }
            }
        }
    }

    #[test]
    fn arrays_are_the_same_exactly_when_every_value_reference_is() {
        for n in 0..18u32 {
            let array: Vec<ValueReference> = (0..n).map(|k| 100 + k).collect();
            assert!(same_contents(&array, &array.clone()), "{array:?}");
            assert!(!same_contents(&array, &array[..array.len().saturating_sub(1)]) || n == 0);
            let mut longer = array.clone();
            longer.push(7);
            assert!(!same_contents(&array, &longer), "{array:?}");
            for k in 0..array.len() {
                let mut other = array.clone();
                other[k] += 1;
                assert!(!same_contents(&array, &other), "{array:?} {other:?}");
                other[k] = array[k] ^ (1 << 31);
                assert!(!same_contents(&array, &other), "{array:?} {other:?}");
            }
        }
    }

    #[test]
    fn an_empty_array_passes_where_the_call_is_allowed() {
        let index = VariableIndex::new(&table(&[3]));
        let (mut reads, mut writes) = (Remembered::reads(), Remembered::writes());
        // Before any call, after one with another array, and again.
        for vrs in [&[][..], &[3][..], &[][..]] {
            reads.read_states(&index, &NoAccessors, vrs);
            writes.write_states(&index, &NoAccessors, vrs);
            let read = reads.read_states(&index, &NoAccessors, &[]);
            let (write, check) = writes.write_states(&index, &NoAccessors, &[]);
            assert!(check.accepts::<f64>(&[], |x| x));
            for state in FsmState::ALL {
                assert_eq!(
                    read & state.bit() != 0,
                    Call::GetValues.is_allowed_in(state) && state != FsmState::InitializationMode,
                    "{state:?}"
                );
                assert_eq!(
                    write & state.bit() != 0,
                    Call::SetReal.is_allowed_in(state),
                    "{state:?}"
                );
            }
            assert_ne!(read, u16::MAX, "some state refuses a Get");
        }
    }

    #[test]
    fn no_plan_for_an_empty_array_or_a_model_without_accessors() {
        let variables = table(&[3, 4]);
        let index = VariableIndex::new(&variables);
        for vrs in [&[][..], &[3, 4][..]] {
            let mut reads = Remembered::reads();
            reads.read_states(&index, &NoAccessors, vrs);
            assert_eq!(reads.plan(), None, "{vrs:?}");
            let mut writes = Remembered::writes();
            writes.write_states(&index, &NoAccessors, vrs);
            assert_eq!(writes.plan(), None, "{vrs:?}");
        }
    }

    fn table(vrs: &[ValueReference]) -> Vec<Variable> {
        vrs.iter()
            .map(|&vr| Variable::real_output(vr, "x", None, ""))
            .collect()
    }

    #[test]
    fn finds_declared_and_refuses_undeclared_value_references() {
        for vrs in [vec![5, 0, 200, 7], vec![70_000, 3, 1 << 30]] {
            let variables = table(&vrs);
            let index = VariableIndex::new(&variables);
            for (position, &vr) in vrs.iter().enumerate() {
                assert_eq!(index.get(vr), Some(position), "vr {vr} in {vrs:?}");
            }
            for vr in [1, 4, 6, 199, 201, 69_999, u32::MAX] {
                assert_eq!(index.get(vr), None, "vr {vr} in {vrs:?}");
            }
        }
    }

    #[test]
    fn a_duplicate_keeps_its_first_position() {
        let variables = table(&[9, 9]);
        assert_eq!(VariableIndex::new(&variables).get(9), Some(0));
        let variables = table(&[1 << 20, 1 << 20]);
        assert_eq!(VariableIndex::new(&variables).get(1 << 20), Some(0));
    }
}

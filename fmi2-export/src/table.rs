//! One declaration per FMU variable: [`fmu_variables!`](crate::fmu_variables) turns a list of
//! declarations into everything an FMU crate needs per variable, and
//! [`export_fmi2_instantiate!`](crate::export_fmi2_instantiate) into the one exported function
//! that has to know the model.
//!
//! # The declaration
//!
//! ```text
//! /// doc comment of the value-reference constant
//! NAME = value_reference: constructor("name", args...) .builder(args...)... => access(...);
//! ```
//!
//! - `NAME = value_reference` gives the constant `vr::NAME`.
//! - `constructor("name", args...)` is one of the `const` constructors of
//!   [`Variable`](crate::Variable) (`real_parameter`, `integer_parameter`, `boolean_parameter`,
//!   `real_input`, `real_output`, `integer_output`, and for Model Exchange `state_derivative`,
//!   whose arguments name the state it is the derivative of and its `<Derivatives>`
//!   dependencies) without its first argument, which the macro fills in with `vr::NAME`; the
//!   start value among its arguments is the only default of the variable (the layer applies it
//!   at instantiation and reset). Any chain of `const` builder methods of
//!   [`Variable`](crate::Variable) may follow (`.with_range(..)`, `.tunable()`,
//!   `.initially_depends_on(..)`, and the Model Exchange information of a continuous state or
//!   an output: `.with_nominal(..)`, `.output_depends_on(..)`); information a later interface
//!   needs is added as another builder method, without touching the declarations that do not
//!   use it. A table with `state_derivative` rows offers Model Exchange: the rows, in
//!   declaration order, define the continuous state vector.
//! - `access` says where the value lives in the model, as a field path relative to the model
//!   (`parameters.nominal.length`, `state.q[0]`; an index is into a fixed-size array, and a
//!   Get or Set with a plan reads and writes such `f64` fields in place, by their
//!   `offset_of!`):
//!   - `stored(path)`: read and written by Get and Set, and part of the serialized FMU state;
//!   - `read(path)`: read by Get only (an output the model keeps in a field);
//!   - `computed(|model| expression)`: read by Get only, the expression evaluated on each read.
//!
//! The field's type decides the base type it is read and written with ([`Slot`]): `f64` for
//! Real, `i32` for Integer, `bool` for Boolean.
//!
//! # What it generates
//!
//! At the place of the invocation (an FMU crate's `variables.rs`):
//! - `pub mod vr` with one `ValueReference` constant per declaration;
//! - `pub const KNOWNS: &[ValueReference]`, the parameters and inputs in declaration order (the
//!   knowns of initialization mode, for `.initially_depends_on(KNOWNS)`);
//! - `pub static VARIABLES: &[Variable]`, the table, in declaration order (the model
//!   description is generated from it);
//! - `impl VariableAccess for Model`: one `match` per base type over the value references, each
//!   arm reading or writing the declared field;
//! - `Model::write_variables` / `Model::read_variables`: the stored variables in declaration
//!   order, each with its base type's encoding (the variable part of the model's serialized
//!   FMU state);
//! - `Model::variable_of_field(path)`: the FMU name of the stored variable at a field path
//!   (`"parameters.e1"` gives `"E1"`), so that a library's error naming a field is reported
//!   with the FMU's name, with no alias list beside the table.

use std::any::TypeId;

use crate::definition::{Causality, Model, ModelBox, ModelError, ValueReference};
use crate::state::{StateReader, StateWriter};

/// A model field that holds one FMU variable: how the generated glue reads, writes and
/// serializes it. A getter or setter of another base type answers `None`/`false` (the layer
/// never asks, as it checks the base type against the table first).
pub trait Slot: Copy {
    /// Whether the slot is an `f64`, which a plan reads and writes in place
    /// ([`real_field`]).
    const IS_F64: bool = false;
    /// The value as an `fmi2Real`.
    fn real(self) -> Option<f64> {
        None
    }
    /// The value as an `fmi2Integer`.
    fn integer(self) -> Option<i32> {
        None
    }
    /// The value as an `fmi2Boolean`.
    fn boolean(self) -> Option<bool> {
        None
    }
    /// Writes an `fmi2Real`; `false` if the slot is of another base type.
    fn set_real(&mut self, _value: f64) -> bool {
        false
    }
    /// Writes an `fmi2Integer`; `false` if the slot is of another base type.
    fn set_integer(&mut self, _value: i32) -> bool {
        false
    }
    /// Writes an `fmi2Boolean`; `false` if the slot is of another base type.
    fn set_boolean(&mut self, _value: bool) -> bool {
        false
    }
    /// Appends the value to a serialized FMU state.
    fn write(self, out: &mut StateWriter);
    /// Reads back what [`Slot::write`] appended.
    fn read(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError>;
}

impl Slot for f64 {
    const IS_F64: bool = true;
    #[inline]
    fn real(self) -> Option<f64> {
        Some(self)
    }
    #[inline]
    fn set_real(&mut self, value: f64) -> bool {
        *self = value;
        true
    }
    fn write(self, out: &mut StateWriter) {
        out.f64(self);
    }
    fn read(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        *self = input.f64()?;
        Ok(())
    }
}

impl Slot for i32 {
    #[inline]
    fn integer(self) -> Option<i32> {
        Some(self)
    }
    #[inline]
    fn set_integer(&mut self, value: i32) -> bool {
        *self = value;
        true
    }
    fn write(self, out: &mut StateWriter) {
        out.i32(self);
    }
    fn read(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        *self = input.i32()?;
        Ok(())
    }
}

impl Slot for bool {
    #[inline]
    fn boolean(self) -> Option<bool> {
        Some(self)
    }
    #[inline]
    fn set_boolean(&mut self, value: bool) -> bool {
        *self = value;
        true
    }
    fn write(self, out: &mut StateWriter) {
        out.bool(self);
    }
    fn read(&mut self, input: &mut StateReader<'_>) -> Result<(), ModelError> {
        *self = input.bool()?;
        Ok(())
    }
}

/// Whether a variable of causality `causality` is a known of initialization mode: a
/// parameter or an input.
pub const fn is_known(causality: Causality) -> bool {
    matches!(causality, Causality::Parameter | Causality::Input)
}

/// How many of `declared` (value reference, causality) are knowns ([`is_known`]).
pub const fn count_knowns(declared: &[(ValueReference, Causality)]) -> usize {
    let mut count = 0;
    let mut i = 0;
    while i < declared.len() {
        if is_known(declared[i].1) {
            count += 1;
        }
        i += 1;
    }
    count
}

/// The value references of the knowns among `declared`, in order; `N` is
/// [`count_knowns`]`(declared)` (a different `N` fails the constant evaluation).
pub const fn knowns<const N: usize>(
    declared: &[(ValueReference, Causality)],
) -> [ValueReference; N] {
    let mut out = [0; N];
    let mut filled = 0;
    let mut i = 0;
    while i < declared.len() {
        if is_known(declared[i].1) {
            out[filled] = declared[i].0;
            filled += 1;
        }
        i += 1;
    }
    assert!(filled == N, "N must be the number of knowns");
    out
}

/// One variable's Real reader in the list [`fmu_variables!`](crate::fmu_variables) generates:
/// its value reference and the function reading it (`None` for another base type).
pub type RealReader<M> = (ValueReference, fn(&M) -> Option<f64>);

/// One variable's Real writer: its value reference and the function writing it (`false` when
/// it is not stored or of another base type).
pub type RealWriter<M> = (ValueReference, fn(&mut M, f64) -> bool);

/// The position of `vr` in `accessors`: `hint` when it is there (the table position, where
/// the generated list has it), else the first match.
pub fn accessor_position<F>(
    accessors: &[(ValueReference, F)],
    vr: ValueReference,
    hint: usize,
) -> Option<u32> {
    let position = match accessors.get(hint) {
        Some((at, _)) if *at == vr => Some(hint),
        _ => accessors.iter().position(|(at, _)| *at == vr),
    };
    position.and_then(|p| u32::try_from(p).ok())
}

/// The entry of an offset table ([`real_field`]) for a variable that is not an `f64` field
/// (computed, or of another base type): it is read or written through its accessor.
pub const NO_OFFSET: u32 = u32::MAX;

const fn real_at(is_f64: bool, offset: usize) -> u32 {
    if is_f64 && offset < NO_OFFSET as usize {
        offset as u32
    } else {
        NO_OFFSET
    }
}

/// The entry of an offset table for the field of `M` at byte `offset` (from `offset_of!`) that
/// `field` names: `offset` if the field is an `f64`, else [`NO_OFFSET`]. Evaluated at compile
/// time by [`fmu_variables!`](crate::fmu_variables); `field` only carries the field's type.
pub const fn real_field<M, T: Slot>(offset: usize, _field: fn(&M) -> &T) -> u32 {
    real_at(T::IS_F64, offset)
}

/// The entry for element `index` of the fixed-size array field of `M` at byte `offset`: its
/// offset if the elements are `f64` and `index` is within the array, else [`NO_OFFSET`].
pub const fn real_element<M, T: Slot, const N: usize>(
    offset: usize,
    index: usize,
    _field: fn(&M) -> &[T; N],
) -> u32 {
    if index < N {
        real_at(T::IS_F64, offset + index * size_of::<T>())
    } else {
        NO_OFFSET
    }
}

/// Runs of at least this many `f64` fields side by side are copied as one block (`memcpy`);
/// shorter ones value by value, which costs less than the call.
const BLOCK_MIN: u32 = 4;

/// Values `at..at + len` of the array are the `len` consecutive `f64` fields from byte
/// `offset` of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Block {
    offset: u32,
    at: u32,
    len: u32,
}

/// The type that only [`RealPlan::unplanned`] is made for: no model is one.
struct Unplanned;

/// How a Get or Set of one value-reference array reaches the model, made once for an array a
/// master calls with again and again (from the positions of
/// [`VariableAccess::real_accessor`](crate::VariableAccess::real_accessor)): the `f64` fields
/// in place (each run of at least four fields that lie side by side in the model in the order
/// of the array as one block, the others one by one), and the other values through their
/// accessors. Only the model type whose offsets it was made from can use it (checked on each
/// use), and a plan made for reading does not write.
#[derive(Clone, Debug, PartialEq)]
pub struct RealPlan {
    model: TypeId,
    writes: bool,
    blocks: Vec<Block>,
    /// `(at, offset)`: value `at` is the `f64` field at byte `offset`.
    fields: Vec<(u32, u32)>,
    /// `(at, position)`: value `at` goes through the accessor at `position` (a computed
    /// output, or a variable that is no `f64` field).
    accessors: Vec<(u32, u32)>,
    /// Whether `fields` are the whole array, value `k` at entry `k` (no blocks, no accessors):
    /// then each value is one load and one store, without a look at its index.
    only_fields: bool,
    /// The one block that is the whole array, if the plan is that (no single fields, no
    /// accessors): then a Get or Set is one copy, without the loop over the blocks.
    whole: WholeBlock,
}

/// The block of a [`RealPlan`] that is its whole array: `len` fields from byte `offset`, or
/// `len` 0 when the plan is not one block (a block has at least four fields). Tested with one
/// comparison of `len` against the length of the array.
#[derive(Clone, Copy, Debug, PartialEq)]
struct WholeBlock {
    len: u32,
    offset: u32,
}

impl RealPlan {
    /// The plan for the accessor positions `positions` (one per value of the array) of model
    /// type `M`, whose offset table ([`real_field`], [`real_element`]) is `offsets`: a
    /// position whose entry is not [`NO_OFFSET`] is read (or, with `writes`, written) in place.
    /// `None` for a plan for writing that names a position twice: such an array is written
    /// value by value, in its order, so that the last of the values wins.
    ///
    /// # Safety
    /// Every entry of `offsets` other than [`NO_OFFSET`] must be the byte offset of an `f64`
    /// field of `M`; with `writes`, of a field that a Set may write.
    pub unsafe fn new<M: 'static>(
        offsets: &[u32],
        positions: &[u32],
        writes: bool,
    ) -> Option<Self> {
        if writes {
            let mut sorted = positions.to_vec();
            sorted.sort_unstable();
            if sorted.windows(2).any(|pair| pair[0] == pair[1]) {
                return None;
            }
        }
        let mut runs: Vec<Block> = Vec::new();
        let mut accessors = Vec::new();
        for (at, &position) in (0u32..).zip(positions) {
            let field = offsets
                .get(position as usize)
                .copied()
                .filter(|&offset| offset != NO_OFFSET);
            let Some(offset) = field else {
                accessors.push((at, position));
                continue;
            };
            match runs.last_mut() {
                Some(run)
                    if u64::from(run.offset) + 8 * u64::from(run.len) == u64::from(offset)
                        && run.at + run.len == at =>
                {
                    run.len += 1;
                }
                _ => runs.push(Block { offset, at, len: 1 }),
            }
        }
        let (blocks, short): (Vec<Block>, Vec<Block>) =
            runs.into_iter().partition(|run| run.len >= BLOCK_MIN);
        let fields: Vec<(u32, u32)> = short
            .iter()
            .flat_map(|run| (0..run.len).map(move |i| (run.at + i, run.offset + 8 * i)))
            .collect();
        let only_fields =
            (0u32..).zip(&fields).all(|(k, &(at, _))| at == k) && fields.len() == positions.len();
        let whole = match blocks[..] {
            [Block { offset, at: 0, len }] if len as usize == positions.len() => {
                WholeBlock { len, offset }
            }
            _ => WholeBlock { len: 0, offset: 0 },
        };
        Some(RealPlan {
            model: TypeId::of::<M>(),
            writes,
            blocks,
            fields,
            accessors,
            only_fields,
            whole,
        })
    }

    /// The plan of an array that has none (an empty one, or one with a value that has no
    /// accessor): made for no model type (a private one), so that each in-place read and write
    /// by it answers `false` or `None` and each read or write through a model an error, without
    /// a test of its own on the passing path.
    pub fn unplanned() -> Self {
        RealPlan {
            model: TypeId::of::<Unplanned>(),
            writes: false,
            blocks: Vec::new(),
            fields: Vec::new(),
            accessors: Vec::new(),
            only_fields: false,
            whole: WholeBlock { len: 0, offset: 0 },
        }
    }

    /// Whether the plan is [`Self::unplanned`].
    pub fn is_unplanned(&self) -> bool {
        self.model == TypeId::of::<Unplanned>()
    }

    /// How many blocks, single fields and accessor calls the plan makes.
    pub fn pieces(&self) -> (usize, usize, usize) {
        (self.blocks.len(), self.fields.len(), self.accessors.len())
    }

    /// Reads the values of the plan from `model` into `out`: `out[k]` is the value at the
    /// plan's position `k`, in place or through `readers` (the model's list, of which the
    /// positions are indices). The error is an index not served: the first value whose reader
    /// answers `None`, or one beyond `out`, or 0 for a plan of another model type.
    #[inline(always)]
    pub fn read<M: 'static>(
        &self,
        model: &M,
        readers: &[RealReader<M>],
        out: &mut [f64],
    ) -> Result<(), usize> {
        if self.model != TypeId::of::<M>() {
            return Err(0);
        }
        // SAFETY: `model` is an `M`, the type the plan was made for (checked above).
        unsafe { self.read_fields(std::ptr::from_ref(model).cast(), out)? };
        for &(at, position) in &self.accessors {
            let at = at as usize;
            let slot = out.get_mut(at).ok_or(at)?;
            *slot = readers
                .get(position as usize)
                .and_then(|(_, read)| read(model))
                .ok_or(at)?;
        }
        Ok(())
    }

    /// Reads the values of the plan in place from the model behind `model`, without a call
    /// into it, when every value is a field and the plan was made for the model's type (its
    /// `Any::type_id`, which no model can answer falsely, kept with it by [`ModelBox`]); `None`
    /// otherwise, for [`VariableAccess::read_reals`](crate::VariableAccess::read_reals). The
    /// error is as for [`Self::read`].
    #[inline(always)]
    pub fn read_in_place(&self, model: &ModelBox, out: &mut [f64]) -> Option<Result<(), usize>> {
        if !self.accessors.is_empty() || model.type_id() != self.model {
            return None;
        }
        let base = std::ptr::from_ref::<dyn Model>(&**model).cast::<u8>();
        // SAFETY: the model is of the type the plan was made for (checked above).
        Some(unsafe { self.read_fields(base, out) })
    }

    /// Reads the `N` values of a plan for an array of `N` in place from the model behind
    /// `model` into `out`, when the plan was made for the model's type and its layout is one
    /// block of `N` fields or `N` single fields: a copy of a length known at compile time,
    /// moves without a call (to `memcpy`) and without a loop. `false`, with nothing read, for
    /// any other plan (then [`Self::read_in_place`] or the model reads it).
    #[inline(always)]
    pub fn read_array_in_place<const N: usize>(
        &self,
        model: &ModelBox,
        out: &mut [f64; N],
    ) -> bool {
        if model.type_id() != self.model {
            return false;
        }
        let base = std::ptr::from_ref::<dyn Model>(&**model).cast::<u8>();
        if self.whole.len as usize == N {
            // SAFETY: by the contract of `new` for the model's type (checked above), the
            // whole block is `len = N` consecutive f64 fields of the model at `base`.
            *out = unsafe {
                base.add(self.whole.offset as usize)
                    .cast::<[f64; N]>()
                    .read()
            };
            return true;
        }
        match <&[(u32, u32); N]>::try_from(&self.fields[..]) {
            Ok(fields) if self.only_fields => {
                for (slot, &(_, offset)) in out.iter_mut().zip(fields) {
                    // SAFETY: by the contract of `new` for the model's type, an f64 field of
                    // the model at `base`.
                    *slot = unsafe { base.add(offset as usize).cast::<f64>().read() };
                }
                true
            }
            _ => false,
        }
    }

    /// Writes the `N` values of `values` in place into the model behind `model` by a plan made
    /// for writing an array of `N`, as [`Self::read_array_in_place`] reads; `false`, with
    /// nothing written, for any other plan (then [`Self::write_in_place`] or the model writes
    /// them).
    #[inline(always)]
    pub fn write_array_in_place<const N: usize>(
        &self,
        model: &mut ModelBox,
        values: &[f64; N],
    ) -> bool {
        if !self.writes || model.type_id() != self.model {
            return false;
        }
        let base = std::ptr::from_mut::<dyn Model>(&mut **model).cast::<u8>();
        if self.whole.len as usize == N {
            // SAFETY: by the contract of `new` for the model's type with `writes` (both
            // checked above), the whole block is `len = N` consecutive writable f64 fields of
            // the model at `base`, which comes from the unique reference.
            unsafe {
                base.add(self.whole.offset as usize)
                    .cast::<[f64; N]>()
                    .write(*values)
            };
            return true;
        }
        match <&[(u32, u32); N]>::try_from(&self.fields[..]) {
            Ok(fields) if self.only_fields => {
                for (&value, &(_, offset)) in values.iter().zip(fields) {
                    // SAFETY: by the contract of `new` for the model's type with `writes`, a
                    // writable f64 field of the model at `base`.
                    unsafe { base.add(offset as usize).cast::<f64>().write(value) };
                }
                true
            }
            _ => false,
        }
    }

    /// The fields and blocks of [`Self::read`].
    ///
    /// # Safety
    /// `base` must point to a live model of the type the plan was made for.
    #[inline(always)]
    unsafe fn read_fields(&self, base: *const u8, out: &mut [f64]) -> Result<(), usize> {
        if self.only_fields {
            if out.len() < self.fields.len() {
                return Err(out.len());
            }
            for (slot, &(_, offset)) in out.iter_mut().zip(&self.fields) {
                // SAFETY: by the contract of `new` for the model's type, an f64 field of the
                // model at `base`.
                *slot = unsafe { base.add(offset as usize).cast::<f64>().read() };
            }
            return Ok(());
        }
        if self.whole.len != 0 {
            let WholeBlock { len, offset } = self.whole;
            let slots = out.get_mut(..len as usize).ok_or(0usize)?;
            // SAFETY: as for the blocks below, the whole array.
            let fields = unsafe {
                std::slice::from_raw_parts(base.add(offset as usize).cast::<f64>(), slots.len())
            };
            slots.copy_from_slice(fields);
            return Ok(());
        }
        for &Block { offset, at, len } in &self.blocks {
            let (at, len) = (at as usize, len as usize);
            let slots = out.get_mut(at..at + len).ok_or(at)?;
            // SAFETY: by the contract of `new` for the model's type, `len` consecutive f64
            // fields of the model at `base`.
            let fields =
                unsafe { std::slice::from_raw_parts(base.add(offset as usize).cast::<f64>(), len) };
            slots.copy_from_slice(fields);
        }
        for &(at, offset) in &self.fields {
            let slot = out.get_mut(at as usize).ok_or(at as usize)?;
            // SAFETY: as for the blocks, one f64 field.
            *slot = unsafe { base.add(offset as usize).cast::<f64>().read() };
        }
        Ok(())
    }

    /// Writes `values[k]` to the plan's position `k`: in place or through `writers` (the
    /// blocks, then the single fields, then the accessors; the plan names no position twice).
    /// The error is an index not accepted: the first value whose writer answers `false` (the
    /// fields have been written then), or one beyond `values`, or 0 for a plan made for
    /// reading or of another model type.
    #[inline(always)]
    pub fn write<M: 'static>(
        &self,
        model: &mut M,
        writers: &[RealWriter<M>],
        values: &[f64],
    ) -> Result<(), usize> {
        if !self.writes || self.model != TypeId::of::<M>() {
            return Err(0);
        }
        // SAFETY: `model` is an `M`, the type the plan was made for, and the plan was made
        // for writing (both checked above); the pointer is derived from the unique reference
        // and not used after the writers' calls below begin.
        unsafe { self.write_fields(std::ptr::from_mut(model).cast(), values)? };
        for &(at, position) in &self.accessors {
            let at = at as usize;
            let value = *values.get(at).ok_or(at)?;
            match writers.get(position as usize) {
                Some((_, write)) if write(model, value) => {}
                _ => return Err(at),
            }
        }
        Ok(())
    }

    /// Writes the values of a plan made for writing in place into the model behind `model`,
    /// as [`Self::read_in_place`] reads; `None` for a plan with an accessor, of another model
    /// type or made for reading, for
    /// [`VariableAccess::write_reals`](crate::VariableAccess::write_reals).
    #[inline(always)]
    pub fn write_in_place(
        &self,
        model: &mut ModelBox,
        values: &[f64],
    ) -> Option<Result<(), usize>> {
        if !self.writes || !self.accessors.is_empty() || model.type_id() != self.model {
            return None;
        }
        let base = std::ptr::from_mut::<dyn Model>(&mut **model).cast::<u8>();
        // SAFETY: the model is of the type the plan was made for, and the plan was made for
        // writing (checked above); `base` comes from the unique reference.
        Some(unsafe { self.write_fields(base, values) })
    }

    /// The fields and blocks of [`Self::write`].
    ///
    /// # Safety
    /// `base` must point to a live model of the type the plan was made for, to which nothing
    /// else refers during the call, and the plan must have been made for writing.
    #[inline(always)]
    unsafe fn write_fields(&self, base: *mut u8, values: &[f64]) -> Result<(), usize> {
        if self.only_fields {
            if values.len() < self.fields.len() {
                return Err(values.len());
            }
            for (&value, &(_, offset)) in values.iter().zip(&self.fields) {
                // SAFETY: by the contract of `new` for the model's type with `writes`, a
                // writable f64 field of the model at `base`.
                unsafe { base.add(offset as usize).cast::<f64>().write(value) };
            }
            return Ok(());
        }
        if self.whole.len != 0 {
            let WholeBlock { len, offset } = self.whole;
            let given = values.get(..len as usize).ok_or(0usize)?;
            // SAFETY: as for the blocks below, the whole array.
            let fields = unsafe {
                std::slice::from_raw_parts_mut(base.add(offset as usize).cast::<f64>(), given.len())
            };
            fields.copy_from_slice(given);
            return Ok(());
        }
        for &Block { offset, at, len } in &self.blocks {
            let (at, len) = (at as usize, len as usize);
            let given = values.get(at..at + len).ok_or(at)?;
            // SAFETY: by the contract of `new` for the model's type with `writes`, `len`
            // consecutive writable f64 fields of the model at `base`.
            let fields = unsafe {
                std::slice::from_raw_parts_mut(base.add(offset as usize).cast::<f64>(), len)
            };
            fields.copy_from_slice(given);
        }
        for &(at, offset) in &self.fields {
            let value = *values.get(at as usize).ok_or(at as usize)?;
            // SAFETY: as for the blocks, one f64 field.
            unsafe { base.add(offset as usize).cast::<f64>().write(value) };
        }
        Ok(())
    }
}

/// Whether two field paths are the same once the spaces `stringify!` may put between tokens
/// are ignored (`"parameters . e1"` and `"parameters.e1"`).
pub fn same_path(declared: &str, asked: &str) -> bool {
    declared
        .chars()
        .filter(|c| !c.is_whitespace())
        .eq(asked.chars().filter(|c| !c.is_whitespace()))
}

/// Generates the per-variable glue of an FMU from one declaration per variable; see the
/// [module documentation](crate::table) for the grammar and what is generated.
///
/// ```
/// use fmi2_export::state::{StateReader, StateWriter};
/// use fmi2_export::{Slot, ValueReference, VariableAccess};
///
/// #[derive(Default)]
/// struct Spring {
///     stiffness: f64,
///     modes: i32,
///     position: [f64; 2],
/// }
///
/// fmi2_export::fmu_variables! {
///     model: Spring;
///     /// The stiffness.
///     STIFFNESS = 0: real_parameter("k", 2.0, Some("N/m"), "Stiffness") => stored(stiffness);
///     MODES = 1: integer_parameter("modes", 1, "Modes").with_range(1.0, 2.0) => stored(modes);
///     X_1 = 2: real_output("x[1]", Some("m"), "Position 1") => read(position[0]);
///     X_SUM = 3: real_output("x_sum", Some("m"), "Sum") => computed(|m| m.position.iter().sum::<f64>());
///     /// `der(x[1])` (m/s): the state derivative of `x[1]`, which depends on no known.
///     DER_X_1 = 4: state_derivative("der(x[1])", vr::X_1, &[], Some("m/s"), "Velocity 1")
///         => computed(|_m| 0.0);
///     X_2 = 5: real_output("x[2]", Some("m"), "Position 2") => read(position[1]);
/// }
///
/// assert_eq!(VARIABLES[1].name, "modes");
/// assert_eq!(vr::X_SUM, 3);
/// let mut spring = Spring { position: [1.0, 2.0], ..Spring::default() };
/// assert!(spring.set_real(vr::STIFFNESS, 5.0));
/// assert!(!spring.set_real(vr::X_1, 1.0), "an output is not written");
/// assert_eq!(spring.get_real(vr::X_SUM), Some(3.0));
/// assert_eq!(spring.get_integer(vr::STIFFNESS), None, "k is a Real");
/// assert_eq!(Spring::variable_of_field("stiffness"), Some("k"));
/// assert_eq!(VARIABLES[4].derivative_of, Some(vr::X_1));
/// assert_eq!(spring.get_real(vr::DER_X_1), Some(0.0));
///
/// // A plan: the positions of the accessors of an array, found once (the hint is the table
/// // position; a wrong one costs a search), then used without a switch.
/// fn positions(spring: &Spring, vrs: &[(ValueReference, usize)]) -> Vec<u32> {
///     vrs.iter().map(|&(v, hint)| spring.real_accessor(v, hint).unwrap()).collect()
/// }
/// assert_eq!(spring.real_accessor(99, 0), None, "undeclared");
/// let both = positions(&spring, &[(vr::X_SUM, 3), (vr::STIFFNESS, 7)]);
/// let read = spring.real_plan(&both, false).unwrap();
/// let write = spring.real_plan(&both, true).unwrap();
/// let mut values = [0.0; 3];
/// spring.read_reals(&read, &mut values[..2]).unwrap();
/// assert_eq!(values[..2], [3.0, 5.0]);
/// assert_eq!(spring.write_reals(&write, &[1.0, 2.0]), Err(0), "x_sum is not written");
/// assert_eq!(spring.write_reals(&read, &[1.0, 2.0]), Err(0), "a plan for reading");
/// let stiffness = spring.real_plan(&both[1..], true).unwrap();
/// assert_eq!(spring.write_reals(&stiffness, &[7.0]), Ok(()));
/// assert_eq!(spring.stiffness, 7.0);
/// assert_eq!(spring.write_reals(&stiffness, &[]), Err(0), "no value for the plan");
///
/// // f64 fields are read and written in place.
/// let x = positions(&spring, &[(vr::X_1, 2), (vr::X_2, 5)]);
/// let x_plan = spring.real_plan(&x, false).unwrap();
/// assert_eq!(x_plan.pieces(), (0, 2, 0), "shorter than a block");
/// spring.read_reals(&x_plan, &mut values[..2]).unwrap();
/// assert_eq!(values[..2], [1.0, 2.0], "array elements, read in place");
/// assert_eq!(spring.read_reals(&x_plan, &mut values[..1]), Err(1), "out is too short");
/// let apart = positions(&spring, &[(vr::X_2, 5), (vr::X_1, 2), (vr::X_SUM, 3), (vr::STIFFNESS, 0)]);
/// let apart_plan = spring.real_plan(&apart, false).unwrap();
/// assert_eq!(apart_plan.pieces(), (0, 3, 1));
/// let mut four = [0.0; 4];
/// spring.read_reals(&apart_plan, &mut four).unwrap();
/// assert_eq!(four, [2.0, 1.0, 3.0, 7.0]);
/// let outputs = spring.real_plan(&x, true).unwrap();
/// assert_eq!(spring.write_reals(&outputs, &[4.0, 4.0]), Err(0), "an output is not written");
/// assert_eq!(spring.position, [1.0, 2.0]);
/// let modes = spring.real_plan(&positions(&spring, &[(vr::MODES, 1)]), false).unwrap();
/// assert_eq!(spring.read_reals(&modes, &mut values[..1]), Err(0), "modes is no Real");
/// spring.set_real(vr::STIFFNESS, 5.0);
///
/// let mut out = StateWriter::new();
/// spring.write_variables(&mut out);
/// let bytes = out.into_bytes();
/// let mut restored = Spring::default();
/// restored.read_variables(&mut StateReader::new(&bytes)).unwrap();
/// assert_eq!((restored.stiffness, restored.modes), (5.0, 0));
/// ```
#[macro_export]
macro_rules! fmu_variables {
    (
        model: $model:ty;
        $(
            $(#[$attribute:meta])*
            $name:ident = $value_reference:literal :
                $constructor:ident ( $variable_name:literal $(, $argument:expr)* $(,)? )
                $( . $builder:ident ( $($builder_argument:expr),* $(,)? ) )*
                => $access:ident ( $($place:tt)* );
        )*
    ) => {
        /// Value references, one constant per variable (all base types share one numbering).
        pub mod vr {
            $(
                #[doc = concat!("The value reference of `", $variable_name, "`.")]
                $(#[$attribute])*
                pub const $name: $crate::ValueReference = $value_reference;
            )*
        }

        /// The value references of the parameters and inputs, in declaration order: the knowns
        /// of initialization mode, for `.initially_depends_on(KNOWNS)`.
        #[allow(dead_code)]
        pub const KNOWNS: &[$crate::ValueReference] = {
            const DECLARED: &[($crate::ValueReference, $crate::Causality)] = &[
                $(
                    (
                        vr::$name,
                        $crate::Variable::$constructor(vr::$name, $variable_name $(, $argument)*)
                            .causality,
                    ),
                )*
            ];
            const COUNT: usize = $crate::table::count_knowns(DECLARED);
            const ARRAY: [$crate::ValueReference; COUNT] = $crate::table::knowns(DECLARED);
            &ARRAY
        };

        /// Every variable of the FMU, in declaration order: the source of the model
        /// description and of every check the layer makes.
        pub static VARIABLES: &[$crate::Variable] = &[
            $(
                $crate::Variable::$constructor(vr::$name, $variable_name $(, $argument)*)
                    $( .$builder($($builder_argument),*) )*,
            )*
        ];

        impl $model {
            /// The Real reader of each variable, in declaration order (`None` for one of
            /// another base type): what a Get with a plan calls, one indirect call per value.
            #[allow(unused_variables)]
            const REAL_READERS: &'static [$crate::table::RealReader<$model>] = &[
                $(
                    (vr::$name, |model: &$model| {
                        $crate::fmu_variables!(@get model, real, $access($($place)*))
                    }),
                )*
            ];

            /// Where each variable is when it is an `f64` field, in declaration order
            /// (`fmi2_export::table::NO_OFFSET` for a computed one or another base
            /// type): what a Get with a plan reads in place. Evaluated at compile time.
            const REAL_OFFSETS: &'static [u32] = &[
                $( $crate::fmu_variables!(@offset $model, $access($($place)*)), )*
            ];

            /// The same for a Set: the `stored` `f64` fields only.
            const REAL_WRITE_OFFSETS: &'static [u32] = &[
                $( $crate::fmu_variables!(@write_offset $model, $access($($place)*)), )*
            ];

            /// The Real writer of each variable, in declaration order (`false` for one that is
            /// not stored or of another base type).
            #[allow(unused_variables)]
            const REAL_WRITERS: &'static [$crate::table::RealWriter<$model>] = &[
                $(
                    (vr::$name, |model: &mut $model, value: f64| {
                        $crate::fmu_variables!(@set model, set_real, value, $access($($place)*))
                    }),
                )*
            ];
        }

        impl $crate::VariableAccess for $model {
            fn real_accessor(&self, value_reference: $crate::ValueReference, hint: usize) -> Option<u32> {
                $crate::table::accessor_position(Self::REAL_READERS, value_reference, hint)
            }
            fn real_plan(&self, positions: &[u32], writes: bool) -> Option<$crate::table::RealPlan> {
                let offsets = if writes { Self::REAL_WRITE_OFFSETS } else { Self::REAL_OFFSETS };
                // SAFETY: the offsets are those of f64 fields of this type, from `offset_of!`;
                // the write offsets those of its `stored` ones.
                unsafe { $crate::table::RealPlan::new::<$model>(offsets, positions, writes) }
            }
            fn read_reals(&self, plan: &$crate::table::RealPlan, out: &mut [f64]) -> Result<(), usize> {
                plan.read(self, Self::REAL_READERS, out)
            }
            fn write_reals(&mut self, plan: &$crate::table::RealPlan, values: &[f64]) -> Result<(), usize> {
                plan.write(self, Self::REAL_WRITERS, values)
            }
            // Inlined into `get_reals`/`set_reals`, the one loop per Get/Set call.
            #[inline(always)]
            fn get_real(&self, value_reference: $crate::ValueReference) -> Option<f64> {
                match value_reference {
                    $( vr::$name => $crate::fmu_variables!(@get self, real, $access($($place)*)), )*
                    _ => None,
                }
            }
            #[inline(always)]
            fn set_real(&mut self, value_reference: $crate::ValueReference, value: f64) -> bool {
                match value_reference {
                    $( vr::$name => $crate::fmu_variables!(@set self, set_real, value, $access($($place)*)), )*
                    _ => false,
                }
            }
            fn get_integer(&self, value_reference: $crate::ValueReference) -> Option<i32> {
                match value_reference {
                    $( vr::$name => $crate::fmu_variables!(@get self, integer, $access($($place)*)), )*
                    _ => None,
                }
            }
            fn set_integer(&mut self, value_reference: $crate::ValueReference, value: i32) -> bool {
                match value_reference {
                    $( vr::$name => $crate::fmu_variables!(@set self, set_integer, value, $access($($place)*)), )*
                    _ => false,
                }
            }
            fn get_boolean(&self, value_reference: $crate::ValueReference) -> Option<bool> {
                match value_reference {
                    $( vr::$name => $crate::fmu_variables!(@get self, boolean, $access($($place)*)), )*
                    _ => None,
                }
            }
            fn set_boolean(&mut self, value_reference: $crate::ValueReference, value: bool) -> bool {
                match value_reference {
                    $( vr::$name => $crate::fmu_variables!(@set self, set_boolean, value, $access($($place)*)), )*
                    _ => false,
                }
            }
        }

        impl $model {
            /// Appends every stored variable, in declaration order, to a serialized FMU state.
            pub fn write_variables(&self, out: &mut $crate::state::StateWriter) {
                $( $crate::fmu_variables!(@write self, out, $access($($place)*)); )*
            }

            /// Reads back what `write_variables` appended.
            pub fn read_variables(
                &mut self,
                input: &mut $crate::state::StateReader<'_>,
            ) -> Result<(), $crate::ModelError> {
                $( $crate::fmu_variables!(@read self, input, $access($($place)*)); )*
                Ok(())
            }

            /// The FMU name of the stored variable at the field path `path` (relative to the
            /// model, as declared), if one is declared there.
            pub fn variable_of_field(path: &str) -> Option<&'static str> {
                $(
                    if $crate::fmu_variables!(@declared_at path, $access($($place)*)) {
                        return Some($variable_name);
                    }
                )*
                None
            }
        }
    };

    (@get $this:ident, $as:ident, stored($($place:tt)+)) => {
        $crate::Slot::$as($this.$($place)+)
    };
    (@get $this:ident, $as:ident, read($($place:tt)+)) => {
        $crate::Slot::$as($this.$($place)+)
    };
    (@get $this:ident, $as:ident, computed(|$model:ident| $value:expr)) => {
        $crate::Slot::$as({
            let $model = $this;
            $value
        })
    };
    (@set $this:ident, $set:ident, $value:ident, stored($($place:tt)+)) => {
        $crate::Slot::$set(&mut $this.$($place)+, $value)
    };
    (@set $this:ident, $set:ident, $value:ident, read($($place:tt)+)) => {
        false
    };
    (@set $this:ident, $set:ident, $value:ident, computed($($place:tt)+)) => {
        false
    };
    (@offset $model:ty, computed($($place:tt)*)) => {
        $crate::table::NO_OFFSET
    };
    (@offset $model:ty, $kind:ident($head:ident $(. $field:ident)* [$index:literal])) => {
        $crate::table::real_element(
            ::core::mem::offset_of!($model, $head $(. $field)*),
            $index,
            |model: &$model| &model.$head $(. $field)*,
        )
    };
    (@offset $model:ty, $kind:ident($head:ident $(. $field:ident)*)) => {
        $crate::table::real_field(
            ::core::mem::offset_of!($model, $head $(. $field)*),
            |model: &$model| &model.$head $(. $field)*,
        )
    };
    // Any other path is read through its accessor.
    (@offset $model:ty, $kind:ident($($place:tt)*)) => {
        $crate::table::NO_OFFSET
    };
    (@write_offset $model:ty, stored($($place:tt)*)) => {
        $crate::fmu_variables!(@offset $model, stored($($place)*))
    };
    (@write_offset $model:ty, $kind:ident($($place:tt)*)) => {
        $crate::table::NO_OFFSET
    };
    (@write $this:ident, $out:ident, stored($($place:tt)+)) => {
        $crate::Slot::write($this.$($place)+, $out)
    };
    (@write $this:ident, $out:ident, $other:ident($($place:tt)+)) => {};
    (@read $this:ident, $input:ident, stored($($place:tt)+)) => {
        $crate::Slot::read(&mut $this.$($place)+, $input)?
    };
    (@read $this:ident, $input:ident, $other:ident($($place:tt)+)) => {};
    (@declared_at $path:ident, stored($($place:tt)+)) => {
        $crate::table::same_path(stringify!($($place)+), $path)
    };
    (@declared_at $path:ident, $other:ident($($place:tt)+)) => {
        false
    };
}

/// Defines the exported `fmi2Instantiate` of an FMU crate for its
/// [`FmuDefinition`](crate::FmuDefinition) (a `static`), forwarding to
/// [`instantiate`](crate::instantiate); every other function of the standard is exported by
/// [`crate::exports`].
///
/// ```ignore
/// fmi2_export::export_fmi2_instantiate!(DEFINITION);
/// ```
#[macro_export]
macro_rules! export_fmi2_instantiate {
    ($definition:path) => {
        /// `fmi2Instantiate` for this crate's model; everything else is exported by
        /// `fmi2-export`.
        ///
        /// # Safety
        /// The arguments must be what the FMI 2.0 standard promises (see
        /// `fmi2_export::instantiate`).
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: $crate::sys::fmi2String,
            fmu_type: $crate::sys::fmi2Type,
            fmu_guid: $crate::sys::fmi2String,
            fmu_resource_location: $crate::sys::fmi2String,
            functions: *const $crate::sys::fmi2CallbackFunctions,
            visible: $crate::sys::fmi2Boolean,
            logging_on: $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Component {
            // SAFETY: forwarded unchanged; the caller upholds fmi2Instantiate's contract.
            unsafe {
                $crate::instantiate(
                    &$definition,
                    instance_name,
                    fmu_type,
                    fmu_guid,
                    fmu_resource_location,
                    functions,
                    visible,
                    logging_on,
                )
            }
        }
    };
}

#[cfg(test)]
// The tests use the plans of the generated glue, not its table or its FMU-state functions.
#[allow(dead_code)]
mod tests {
    use std::any::TypeId;

    use crate::definition::{ModelBox, ValueReference, VariableAccess};

    #[derive(Clone, Default)]
    struct Chain {
        gain: f64,
        x: [f64; 6],
    }

    impl crate::definition::Model for Chain {
        fn initialize(&mut self, _: f64) -> Result<(), crate::ModelError> {
            Ok(())
        }
        fn do_step(&mut self, _: f64, _: f64) -> crate::StepResult {
            Ok(())
        }
        fn clone_box(&self) -> Box<dyn crate::definition::Model> {
            Box::new(self.clone())
        }
        fn serialize_state(&self, out: &mut crate::StateWriter) {
            self.write_variables(out);
        }
        fn deserialize_state(
            &mut self,
            input: &mut crate::StateReader<'_>,
        ) -> Result<(), crate::ModelError> {
            self.read_variables(input)
        }
    }

    #[derive(Default)]
    struct Other {
        gain: f64,
        x: [f64; 6],
    }

    crate::fmu_variables! {
        model: Chain;
        GAIN = 0: real_parameter("gain", 1.0, None, "Gain") => stored(gain);
        X_1 = 1: real_input("x[1]", 0.0, None, "x 1") => stored(x[0]);
        X_2 = 2: real_input("x[2]", 0.0, None, "x 2").with_range(-10.0, 10.0) => stored(x[1]);
        X_3 = 3: real_input("x[3]", 0.0, None, "x 3") => stored(x[2]);
        X_4 = 4: real_input("x[4]", 0.0, None, "x 4") => stored(x[3]);
        X_5 = 5: real_input("x[5]", 0.0, None, "x 5") => stored(x[4]);
        X_6 = 6: real_input("x[6]", 0.0, None, "x 6") => stored(x[5]);
        SUM = 7: real_output("sum", None, "Sum") => computed(|m| m.x.iter().sum::<f64>());
    }

    mod other {
        use super::Other;
        crate::fmu_variables! {
            model: Other;
            GAIN = 0: real_parameter("gain", 1.0, None, "Gain") => stored(gain);
            X_1 = 1: real_input("x[1]", 0.0, None, "x 1") => stored(x[0]);
        }
    }

    fn positions(chain: &Chain, vrs: &[ValueReference]) -> Vec<u32> {
        vrs.iter()
            .map(|&v| chain.real_accessor(v, v as usize).expect("declared"))
            .collect()
    }

    #[test]
    fn a_run_of_fields_side_by_side_is_one_block_read_and_written_in_order() {
        let mut chain = Chain::default();
        let all = positions(&chain, &[1, 2, 3, 4, 5, 6, 7, 0]);
        let write = chain.real_plan(&all[..6], true).expect("a plan");
        assert_eq!(write.pieces(), (1, 0, 0));
        let values = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(chain.write_reals(&write, &values), Ok(()));
        assert_eq!(chain.x, values);
        let read = chain.real_plan(&all, false).expect("a plan");
        assert_eq!(read.pieces(), (1, 1, 1), "the block, the gain, the sum");
        let mut out = [0.0; 8];
        assert_eq!(chain.read_reals(&read, &mut out), Ok(()));
        assert_eq!(out, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 21.0, 0.0]);
        assert_eq!(
            chain.read_reals(&read, &mut out[..5]),
            Err(0),
            "a block beyond out"
        );
        // Three side by side are read one by one; the order of the array decides.
        let short = chain
            .real_plan(&positions(&chain, &[3, 4, 5, 1, 2]), false)
            .expect("a plan");
        assert_eq!(short.pieces(), (0, 5, 0));
        let mut five = [0.0; 5];
        assert_eq!(chain.read_reals(&short, &mut five), Ok(()));
        assert_eq!(five, [3.0, 4.0, 5.0, 1.0, 2.0]);
        assert_eq!(
            chain.write_reals(&short, &five),
            Err(0),
            "a plan for reading"
        );
    }

    #[test]
    fn a_plan_that_is_one_block_reads_and_writes_the_whole_array_or_nothing() {
        let mut model = ModelBox::new(Box::new(Chain::default()));
        let x = positions(&Chain::default(), &[1, 2, 3, 4, 5, 6]);
        let write = model.real_plan(&x, true).expect("a plan");
        let read = model.real_plan(&x, false).expect("a plan");
        assert_eq!((write.pieces(), read.pieces()), ((1, 0, 0), (1, 0, 0)));
        let values = [1.5, -2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(
            write.write_in_place(&mut model, &values[..5]),
            Some(Err(0)),
            "values short of the block"
        );
        let mut out = [9.0; 7];
        assert_eq!(read.read_in_place(&model, &mut out), Some(Ok(())));
        assert_eq!(out, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 9.0], "nothing written");
        assert_eq!(write.write_in_place(&mut model, &values), Some(Ok(())));
        assert_eq!(
            read.read_in_place(&model, &mut out[..5]),
            Some(Err(0)),
            "out short of the block"
        );
        assert_eq!(read.read_in_place(&model, &mut out), Some(Ok(())));
        assert_eq!(out[..6], values);
        assert_eq!(out[6], 9.0, "only the array's values");
        // The block in the middle of the array is not the whole array.
        let inner = model
            .real_plan(&positions(&Chain::default(), &[0, 1, 2, 3, 4]), false)
            .expect("a plan");
        assert_eq!(inner.pieces(), (1, 1, 0));
        let mut five = [0.0; 5];
        assert_eq!(inner.read_in_place(&model, &mut five), Some(Ok(())));
        assert_eq!(five, [0.0, 1.5, -2.0, 3.0, 4.0]);
    }

    #[test]
    fn the_layer_reads_and_writes_a_plan_of_fields_in_place_for_its_model_type_only() {
        let mut model = ModelBox::new(Box::new(Chain::default()));
        assert_eq!(
            model.type_id(),
            TypeId::of::<Chain>(),
            "the model's type, not the box's"
        );
        let chain_positions = positions(&Chain::default(), &[6, 1, 0, 2, 3, 4, 5]);
        let write = model.real_plan(&chain_positions, true).expect("a plan");
        let values = [6.0, 1.0, 0.5, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(write.write_in_place(&mut model, &values), Some(Ok(())));
        assert_eq!(
            write.write_in_place(&mut model, &values[..3]),
            Some(Err(3)),
            "values beyond the array"
        );
        let read = model.real_plan(&chain_positions, false).expect("a plan");
        assert_eq!(
            read.write_in_place(&mut model, &values),
            None,
            "made for reading"
        );
        let mut out = [0.0; 7];
        assert_eq!(read.read_in_place(&model, &mut out), Some(Ok(())));
        assert_eq!(out, values);
        let mut through_model = [0.0; 7];
        assert_eq!(model.read_reals(&read, &mut through_model), Ok(()));
        assert_eq!(through_model, values, "the model reads the same");
        // A plan with an accessor goes through the model.
        let sum = model
            .real_plan(&positions(&Chain::default(), &[7, 1]), false)
            .expect("a plan");
        assert_eq!(sum.read_in_place(&model, &mut out[..2]), None);
        assert_eq!(model.read_reals(&sum, &mut out[..2]), Ok(()));
        assert_eq!(out[..2], [21.0, 1.0]);
        // A plan of another model type is not used on this one.
        let other_plan = Other::default().real_plan(&[0, 1], true).expect("a plan");
        assert_eq!(other_plan.write_in_place(&mut model, &[9.0, 9.0]), None);
        assert_eq!(other_plan.read_in_place(&model, &mut out[..2]), None);
        let mut state = crate::StateWriter::new();
        model.serialize_state(&mut state);
        let mut restored = Chain::default();
        let bytes = state.into_bytes();
        restored
            .read_variables(&mut crate::StateReader::new(&bytes))
            .expect("restored");
        assert_eq!(
            (restored.gain, restored.x),
            (0.5, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
        );
    }

    #[test]
    fn a_copy_of_known_length_reads_and_writes_a_whole_block_or_single_fields_only() {
        let mut model = ModelBox::new(Box::new(Chain::default()));
        let chain = Chain::default();
        let block = positions(&chain, &[1, 2, 3, 4, 5, 6]);
        let (write, read) = (
            model.real_plan(&block, true).expect("a plan"),
            model.real_plan(&block, false).expect("a plan"),
        );
        let values = [1.5, -2.0, 3.0, 4.0, 5.0, 6.0];
        assert!(
            !write.write_array_in_place(&mut model, &[7.0; 5]),
            "5 of a 6-block"
        );
        assert!(
            !read.write_array_in_place(&mut model, &values),
            "made for reading"
        );
        let mut out = [9.0; 6];
        assert!(read.read_array_in_place(&model, &mut out));
        assert_eq!(out, [0.0; 6], "nothing written");
        assert!(write.write_array_in_place(&mut model, &values));
        assert!(
            !read.read_array_in_place(&model, &mut [0.0; 7]),
            "7 of a 6-block"
        );
        assert!(read.read_array_in_place(&model, &mut out));
        assert_eq!(out, values);
        // Single fields, in the order of the array.
        let fields = positions(&chain, &[0, 3, 1]);
        let write = model.real_plan(&fields, true).expect("a plan");
        assert_eq!(write.pieces(), (0, 3, 0));
        assert!(
            !write.write_array_in_place(&mut model, &[0.25, 8.0]),
            "2 of 3"
        );
        assert!(write.write_array_in_place(&mut model, &[0.25, 8.0, -1.0]));
        let mut three = [0.0; 3];
        let read = model.real_plan(&fields, false).expect("a plan");
        assert!(read.read_array_in_place(&model, &mut three));
        assert_eq!(three, [0.25, 8.0, -1.0]);
        let mut all = [0.0; 6];
        assert!(model
            .real_plan(&block, false)
            .expect("a plan")
            .read_array_in_place(&model, &mut all));
        assert_eq!(all, [-1.0, -2.0, 8.0, 4.0, 5.0, 6.0]);
        // Blocks and fields together, an accessor, another model type: not copied.
        let mixed = model
            .real_plan(&positions(&chain, &[0, 1, 2, 3, 4]), false)
            .expect("a plan");
        assert_eq!(mixed.pieces(), (1, 1, 0));
        assert!(!mixed.read_array_in_place(&model, &mut [0.0; 5]));
        let sum = model
            .real_plan(&positions(&chain, &[7, 1]), false)
            .expect("a plan");
        assert!(!sum.read_array_in_place(&model, &mut [0.0; 2]));
        let other_plan = Other::default().real_plan(&[0, 1], true).expect("a plan");
        assert!(!other_plan.write_array_in_place(&mut model, &[9.0, 9.0]));
        assert!(!other_plan.read_array_in_place(&model, &mut [0.0; 2]));
        assert_eq!(model.get_real(vr::GAIN), Some(0.25), "not written");
        // The plan of an array without one serves no model.
        let unplanned = super::RealPlan::unplanned();
        assert!(unplanned.is_unplanned() && !write.is_unplanned());
        assert!(!unplanned.write_array_in_place(&mut model, &[9.0]));
        assert!(!unplanned.read_array_in_place(&model, &mut [0.0]));
        assert_eq!(unplanned.write_in_place(&mut model, &[9.0]), None);
        assert_eq!(unplanned.read_in_place(&model, &mut [0.0]), None);
        assert_eq!(model.write_reals(&unplanned, &[9.0]), Err(0));
        assert_eq!(model.read_reals(&unplanned, &mut [0.0]), Err(0));
        assert_eq!(model.get_real(vr::GAIN), Some(0.25), "not written");
    }

    #[test]
    fn the_passing_path_of_a_remembered_array_passes_and_copies_exactly_what_the_checks_do() {
        use crate::fsm::FsmState;
        use crate::vr_index::{Remembered, VariableIndex};
        let index = VariableIndex::new(VARIABLES);
        let mut model = ModelBox::new(Box::new(Chain::default()));
        let specials = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 10.5, -10.0, 0.5];
        // A whole block, single fields, a block and a field, a computed output.
        let arrays: [&[ValueReference]; 4] = [&[1, 2, 3, 4, 5, 6], &[0, 3], &[0, 1, 2, 3, 4], &[7]];
        for vrs in arrays {
            let copied = vrs.len() != 5 && vrs != [7];
            let (mut reads, mut writes) = (Remembered::reads(), Remembered::writes());
            for state in FsmState::ALL {
                for (k, &special) in specials.iter().enumerate() {
                    let mut values: Vec<f64> = (0..vrs.len()).map(|i| i as f64 + 0.5).collect();
                    let at = k % vrs.len();
                    values[at] = special;
                    let (states, check) = writes.write_states(&index, &*model, vrs);
                    let passes = states & state.bit() != 0 && check.accepts(&values, |x| x);
                    let before: Vec<f64> = vrs.iter().filter_map(|&v| model.get_real(v)).collect();
                    let written = writes.write_in_place(state, vrs, &mut model, &values);
                    assert_eq!(written, passes && copied, "{vrs:?} {values:?} in {state:?}");
                    let after: Vec<f64> = vrs.iter().filter_map(|&v| model.get_real(v)).collect();
                    if written {
                        assert_eq!(after, values, "{vrs:?}");
                    } else {
                        assert_eq!(after, before, "nothing written: {vrs:?}");
                    }
                    // Another array of the same length, and values of another length.
                    let mut other = vrs.to_vec();
                    other[at] = 100;
                    assert!(!writes.write_in_place(state, &other, &mut model, &values));
                    assert!(!writes.write_in_place(state, vrs, &mut model, &values[1..]));
                }
                let readable = reads.read_states(&index, &*model, vrs) & state.bit() != 0;
                let mut expected = vec![0.0; vrs.len()];
                assert_eq!(model.get_reals(vrs, &mut expected), Ok(()));
                let mut out = vec![-7.0; vrs.len()];
                let read = reads.read_in_place(state, vrs, &model, &mut out);
                assert_eq!(read, readable && copied, "{vrs:?} in {state:?}");
                if read {
                    assert_eq!(out, expected, "{vrs:?}");
                } else {
                    assert!(out.iter().all(|&x| x == -7.0), "nothing read: {vrs:?}");
                }
                let mut other = vrs.to_vec();
                other[0] = 100;
                assert!(!reads.read_in_place(state, &other, &model, &mut out));
            }
        }
    }

    #[test]
    fn a_set_naming_a_variable_twice_has_no_plan_and_a_plan_serves_its_model_type_only() {
        let chain = Chain::default();
        let twice = positions(&chain, &[1, 2, 1]);
        assert!(chain.real_plan(&twice, true).is_none());
        assert!(chain.real_plan(&twice, false).is_some(), "reads may repeat");
        let mut other = Other::default();
        let plan = chain
            .real_plan(&positions(&chain, &[0, 1]), true)
            .expect("a plan");
        assert_eq!(other.write_reals(&plan, &[5.0, 6.0]), Err(0));
        assert_eq!(other.read_reals(&plan, &mut [0.0; 2]), Err(0));
        assert_eq!((other.gain, other.x[0]), (0.0, 0.0));
        assert_eq!(other::vr::X_1, 1);
    }
}

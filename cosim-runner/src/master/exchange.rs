//! The exchange between the two FMUs at a communication point: what is read from each (the
//! observed signals and the exchanged outputs, in one Get where the model description allows
//! it, and where a row is due the recorded variables that are neither, in one more), what is
//! set into the other, and the observation and row built from the values read.

use std::ops::Range;

use crate::import::Fmu;
use crate::scenario::Coupling;
use crate::verify::Observation;

use super::error::MasterError;
use super::member::Member;
use super::observe::{signal_blocks, PlantConstants, SignalPositions, PLANT_VALUES};
use super::wiring::{Side, Wiring};

/// Where the exchange finds the outputs it passes on, decided once when the reads are laid
/// out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum OutputsRead {
    /// One Get reads all of `vrs`, and the outputs lie side by side in `values` in connection
    /// order at `from..to`: the other FMU is set from there, no copy.
    Block { from: usize, to: usize },
    /// One Get reads all of `vrs`; the outputs are gathered from their positions into
    /// `exchanged`.
    Gathered,
    /// The Get reads only the outputs, into `exchanged` (something is set into this FMU
    /// between the exchange and the sample, so the sample reads again).
    Alone,
}

/// What the master reads from one FMU at every communication point: the variables the
/// verifier observes, then the outputs exchanged with the other FMU that are not among them.
/// Allocated once. The values of `vrs` are read into a buffer of [`Sampled`].
pub(super) struct Reads {
    pub(super) vrs: Vec<u32>,
    /// The exchanged outputs, in connection order.
    pub(super) outputs: Vec<u32>,
    /// The position of each of `outputs` in `vrs`.
    outputs_at: Vec<usize>,
    /// The values of `outputs` when they are not a block of `values`.
    exchanged: Vec<f64>,
    read: OutputsRead,
    /// The finiteness test of the exchanged outputs, for their number.
    finite: FiniteTest,
    /// The values of `vrs` were read by the exchange after the latest step and not used yet.
    pub(super) fresh: bool,
}

impl Reads {
    /// The reads of `vrs` with the exchanged `outputs` (added to `vrs` where missing). With
    /// `shared`, the exchange reads all of `vrs` in one Get and the sample reuses the values:
    /// possible when nothing is set into this FMU between the two, or when every one of `vrs`
    /// is an output that depends on no input.
    pub(super) fn new(mut vrs: Vec<u32>, outputs: Vec<u32>, shared: bool) -> Self {
        let outputs_at: Vec<usize> = outputs.iter().map(|&vr| index_of(&mut vrs, vr)).collect();
        let side_by_side = outputs_at.first().copied().filter(|&first| {
            (first..)
                .zip(&outputs_at)
                .all(|(expected, &at)| at == expected)
        });
        let read = match (shared, side_by_side) {
            (true, Some(from)) => OutputsRead::Block {
                from,
                to: from + outputs.len(),
            },
            (true, None) => OutputsRead::Gathered,
            (false, _) => OutputsRead::Alone,
        };
        Self {
            exchanged: vec![0.0; outputs.len()],
            finite: FiniteTest::of_len(outputs.len()),
            vrs,
            outputs,
            outputs_at,
            read,
            fresh: false,
        }
    }

    /// Reads the exchanged outputs, and the whole of `vrs` into `values` with them when
    /// shared; returns the outputs' values in connection order. An output that is not a finite
    /// number is the loop diverging: it is not passed on.
    #[inline(always)]
    pub(super) fn exchange<'a>(
        &'a mut self,
        member: &mut Member,
        values: &'a mut [f64],
        time: f64,
    ) -> Result<&'a [f64], Box<MasterError>> {
        let out: &[f64] = match self.read {
            OutputsRead::Block { from, to } => {
                member.get(&self.vrs, values)?;
                self.fresh = true;
                &values[from..to]
            }
            OutputsRead::Gathered => {
                member.get(&self.vrs, values)?;
                self.fresh = true;
                for (slot, &i) in self.exchanged.iter_mut().zip(&self.outputs_at) {
                    *slot = values[i];
                }
                &self.exchanged
            }
            OutputsRead::Alone => {
                member.get(&self.outputs, &mut self.exchanged)?;
                &self.exchanged
            }
        };
        self.passed_on(member, out, time)
    }

    /// The exchange of a run whose Gets write every value in place and whose outputs passed
    /// on are the block `outputs` of them ([`Exchange::in_place_outputs`]): the Get of `vrs`
    /// into `values` (this FMU's block of the observation's signals) and the outputs'
    /// finiteness test, as [`Reads::exchange`] of a block; the values are not marked fresh, as
    /// no sample follows that would reuse them.
    #[inline(always)]
    pub(super) fn exchange_in_place<'a>(
        &self,
        member: &mut Member,
        values: &'a mut [f64],
        outputs: Range<usize>,
        time: f64,
    ) -> Result<&'a [f64], Box<MasterError>> {
        member.get(&self.vrs, values)?;
        self.passed_on(member, &values[outputs], time)
    }

    /// The exchanged outputs `out` when all are finite numbers; an output that is not is the
    /// loop diverging: it is not passed on.
    #[inline(always)]
    fn passed_on<'a>(
        &self,
        member: &Member,
        out: &'a [f64],
        time: f64,
    ) -> Result<&'a [f64], Box<MasterError>> {
        if (self.finite.0)(out) {
            Ok(out)
        } else {
            Err(self.diverged(member, out, time))
        }
    }

    /// Where the exchange finds the outputs among the values of `vrs` when they are a block
    /// of them read in the same Get.
    fn outputs_block(&self) -> Option<Range<usize>> {
        match self.read {
            OutputsRead::Block { from, to } => Some(from..to),
            OutputsRead::Gathered | OutputsRead::Alone => None,
        }
    }

    /// The divergence the first non-finite one of the exchanged outputs `out` shows.
    #[cold]
    #[inline(never)]
    fn diverged(&self, member: &Member, out: &[f64], time: f64) -> Box<MasterError> {
        let i = out.iter().position(|x| !x.is_finite()).unwrap_or(0);
        Box::new(MasterError::Diverged {
            fmu: member.file.clone(),
            value_reference: self.outputs[i],
            value: out[i],
            time,
        })
    }

    /// Makes `values` those of `vrs` now: they are when the exchange read them after the
    /// latest step, else a Get reads them.
    #[inline(always)]
    pub(super) fn sample(
        &mut self,
        member: &mut Member,
        values: &mut [f64],
    ) -> Result<(), Box<MasterError>> {
        if !self.fresh {
            member.get(&self.vrs, values)?;
        }
        self.fresh = false;
        Ok(())
    }
}

/// The values read from both FMUs at the latest communication point, and the observation made
/// of them. When the observed signals are all that is read, in declaration order, the Gets
/// write straight into the observation's blocks of plant and controller signals
/// ([`signal_blocks`]) and nothing is copied after; otherwise they write into the two buffers
/// and the observation is gathered from them.
pub(super) struct Sampled {
    /// The plant's values of its `vrs` (empty when read in place).
    plant: Vec<f64>,
    /// The controller's values of its `vrs` (empty when read in place).
    controller: Vec<f64>,
    in_place: bool,
    /// The observation at the latest communication point sampled.
    pub(super) observed: Observation,
}

impl Sampled {
    /// The buffers of `plant_values` and `controller_values` values, or the observation's
    /// blocks with `in_place`.
    fn new(plant_values: usize, controller_values: usize, in_place: bool) -> Self {
        let buffer = |len: usize| if in_place { Vec::new() } else { vec![0.0; len] };
        Self {
            plant: buffer(plant_values),
            controller: buffer(controller_values),
            in_place,
            observed: Observation::default(),
        }
    }

    /// The observation's blocks of plant and controller signals, where the Gets write when
    /// they read in place.
    #[inline(always)]
    pub(super) fn signal_blocks(&mut self) -> (&mut [f64], &mut [f64]) {
        let (plant, controller) = signal_blocks(&mut self.observed).split_at_mut(PLANT_VALUES);
        (plant, controller)
    }

    /// Where the Gets of the plant's and the controller's `vrs` write.
    #[inline(always)]
    pub(super) fn buffers(&mut self) -> (&mut [f64], &mut [f64]) {
        if self.in_place {
            self.signal_blocks()
        } else {
            (&mut self.plant, &mut self.controller)
        }
    }
}

/// The exchange: what is read from each FMU, the inputs it sets into the other, and the
/// recorded row's reads.
pub(super) struct Exchange {
    pub(super) plant: Reads,
    pub(super) controller: Reads,
    pub(super) into_controller: Vec<u32>,
    pub(super) into_plant: Vec<u32>,
    /// The values read and the observation.
    pub(super) sampled: Sampled,
    /// The reads of the recorded row; `None` when rows are not recorded.
    pub(super) row: Option<RowReads>,
    /// Where each observed signal is in the plant's and the controller's values.
    pub(super) positions: SignalPositions,
    /// The plant's constants, read once after initialization.
    pub(super) constants: PlantConstants<f64>,
}

/// Where the outputs each FMU passes on lie in its block of the observation's signals
/// ([`signal_blocks`]), for a run whose exchanges read in place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct InPlaceOutputs {
    /// The plant's outputs set into the controller, in the plant's block.
    pub(super) plant: Range<usize>,
    /// The controller's outputs set into the plant, in the controller's block.
    pub(super) controller: Range<usize>,
}

/// Rows at least this many communication steps apart read the recorded variables that are not
/// read at every point by a Get of their own where a row is due; closer ones read them in the
/// Get of every point. A Get of another array than the call before costs an FMU made with
/// this project's fmi2-export a new plan of the array, and the next step's Get another: at
/// h = 1e-4 s of the default scenario, rows apart cost about 9300 instructions more per row
/// and save about 600 per step: even at about 15 steps (callgrind per step of `cosim-runner
/// run --step 1e-4 --stop S --output-interval I` for S = 1, 2, `bench/callgrind_per_step.py`,
/// both ways, I = 8e-4, 16e-4 and 32e-4).
pub(super) const ROWS_APART_FROM: u64 = 16;

/// What a recorded row is made of: for each column, the side and the index into that side's
/// values read at every communication point ([`Reads::vrs`]) followed by its `*_rest`, the
/// recorded variables that are not among those, read by one more Get of each FMU (none when
/// there are none) only where a row is due, into `*_values` after a copy of the former. Rows
/// fewer than [`ROWS_APART_FROM`] steps apart have no rest: their variables are read with the
/// others at every point.
pub(super) struct RowReads {
    plant_rest: Vec<u32>,
    controller_rest: Vec<u32>,
    /// The plant's values read at the latest row's point and then those of `plant_rest` (empty
    /// without a rest).
    plant_values: Vec<f64>,
    /// The controller's values read at the latest row's point and then those of
    /// `controller_rest` (empty without a rest).
    controller_values: Vec<f64>,
    layout: Vec<(Side, usize)>,
}

impl RowReads {
    /// The row of `layout` with the rests `plant_rest` and `controller_rest` after the plant's
    /// `plant_read` and the controller's `controller_read` values read at every point.
    fn new(
        layout: Vec<(Side, usize)>,
        (plant_read, plant_rest): (usize, Vec<u32>),
        (controller_read, controller_rest): (usize, Vec<u32>),
    ) -> Self {
        let values = |read: usize, rest: &[u32]| match rest.len() {
            0 => Vec::new(),
            more => vec![0.0; read + more],
        };
        Self {
            plant_values: values(plant_read, &plant_rest),
            controller_values: values(controller_read, &controller_rest),
            plant_rest,
            controller_rest,
            layout,
        }
    }

    /// The row of the `recorded` variables read apart from the plant's `plant_vrs` and the
    /// controller's `controller_vrs` read at every communication point: those among them
    /// taken from there, the rest by the row's own Gets.
    fn apart(recorded: &[(Side, u32)], plant_vrs: &[u32], controller_vrs: &[u32]) -> Self {
        let (mut plant_all, mut controller_all) = (plant_vrs.to_vec(), controller_vrs.to_vec());
        let layout = row_layout(recorded, &mut plant_all, &mut controller_all);
        let plant_rest = plant_all.split_off(plant_vrs.len());
        let controller_rest = controller_all.split_off(controller_vrs.len());
        Self::new(
            layout,
            (plant_vrs.len(), plant_rest),
            (controller_vrs.len(), controller_rest),
        )
    }
}

/// For each of the `recorded` variables, its side and its index into that side's `plant_vrs`
/// or `controller_vrs`, to which it is appended where missing.
fn row_layout(
    recorded: &[(Side, u32)],
    plant_vrs: &mut Vec<u32>,
    controller_vrs: &mut Vec<u32>,
) -> Vec<(Side, usize)> {
    recorded
        .iter()
        .map(|&(side, vr)| match side {
            Side::Plant => (side, index_of(plant_vrs, vr)),
            Side::Controller => (side, index_of(controller_vrs, vr)),
        })
        .collect()
}

impl Exchange {
    /// Values read so far no longer describe the FMUs (after a restore, or initialization).
    pub(super) fn forget_reads(&mut self) {
        self.plant.fresh = false;
        self.controller.fresh = false;
    }

    /// When the Gets of both FMUs write the observed signals, and nothing else, in place
    /// ([`Sampled`]) and each FMU's exchanged outputs are a block of its values read in that
    /// same Get: where those blocks are. Then an exchange after a step leaves the
    /// observation's signals complete and the sample has nothing to read or copy but a due
    /// row's other variables ([`record_row`]).
    pub(super) fn in_place_outputs(&self) -> Option<InPlaceOutputs> {
        if !self.sampled.in_place {
            return None;
        }
        Some(InPlaceOutputs {
            plant: self.plant.outputs_block()?,
            controller: self.controller.outputs_block()?,
        })
    }
}

/// Whether every one of `values` is a finite number, without a branch per value (the culprit
/// is looked for after): `0 x` is `+0` or `-0` for a finite `x` and NaN for an infinite or NaN
/// one, so the sums of the products, two lanes side by side, are 0 exactly when all are
/// finite (in any order of summation). For any number of values.
#[inline(always)]
fn all_finite(values: &[f64]) -> bool {
    let mut lanes = [0.0f64; 2];
    let pairs = values.chunks_exact(2);
    let last = pairs.remainder().first().map_or(0.0, |x| 0.0 * x);
    for pair in pairs {
        lanes[0] += 0.0 * pair[0];
        lanes[1] += 0.0 * pair[1];
    }
    lanes[0] + lanes[1] + last == 0.0
}

/// [`all_finite`] for `N` values, straight-line code without a test of the length per value
/// (the pairs' sums in two lanes); another number of values takes the general test.
fn all_finite_of<const N: usize>(values: &[f64]) -> bool {
    match <&[f64; N]>::try_from(values) {
        Ok(fixed) => all_finite(fixed),
        Err(_) => all_finite(values),
    }
}

/// The finiteness test of the exchanged outputs of one FMU, chosen once from their number
/// (the default wiring exchanges 11 from the plant and 1 from the controller): one indirect
/// call of code written out for that number instead of a loop over groups of values.
#[derive(Clone, Copy)]
struct FiniteTest(fn(&[f64]) -> bool);

impl FiniteTest {
    /// The tests written out for each number of values up to 16.
    const FIXED: [fn(&[f64]) -> bool; 17] = [
        all_finite_of::<0>,
        all_finite_of::<1>,
        all_finite_of::<2>,
        all_finite_of::<3>,
        all_finite_of::<4>,
        all_finite_of::<5>,
        all_finite_of::<6>,
        all_finite_of::<7>,
        all_finite_of::<8>,
        all_finite_of::<9>,
        all_finite_of::<10>,
        all_finite_of::<11>,
        all_finite_of::<12>,
        all_finite_of::<13>,
        all_finite_of::<14>,
        all_finite_of::<15>,
        all_finite_of::<16>,
    ];

    /// The test of `len` values: written out up to 16, the general one beyond.
    fn of_len(len: usize) -> Self {
        Self(Self::FIXED.get(len).copied().unwrap_or(all_finite))
    }
}

/// Appends `vr` to `vrs` unless it is among them; returns its index.
pub(super) fn index_of(vrs: &mut Vec<u32>, vr: u32) -> usize {
    match vrs.iter().position(|&v| v == vr) {
        Some(i) => i,
        None => {
            vrs.push(vr);
            vrs.len() - 1
        }
    }
}

/// Builds the exchange of `wiring` for rows every `record_every` steps: without rows only the
/// observed variables and the exchanged outputs are read, and so at every point that is not a
/// row's when rows are at least [`ROWS_APART_FROM`] steps apart.
pub(super) fn exchange(
    wiring: &Wiring,
    record_every: Option<u64>,
    coupling: Coupling,
    plant: &Fmu,
    controller: &Fmu,
) -> Exchange {
    let mut plant_vrs = Vec::new();
    let mut controller_vrs = Vec::new();
    let plant_at = wiring
        .plant_signals
        .try_map(|vr| Ok::<_, ()>(index_of(&mut plant_vrs, vr)))
        .unwrap_or_else(|()| unreachable!());
    let controller_at = wiring
        .controller_signals
        .try_map(|vr| Ok::<_, ()>(index_of(&mut controller_vrs, vr)))
        .unwrap_or_else(|()| unreachable!());
    // Rows less than `ROWS_APART_FROM` steps apart: their variables read with the others.
    let read_with_the_others = record_every
        .filter(|&every| every < ROWS_APART_FROM)
        .map(|_| row_layout(&wiring.recorded, &mut plant_vrs, &mut controller_vrs));
    let (from_plant, into_controller): (Vec<u32>, Vec<u32>) =
        wiring.to_controller.iter().copied().unzip();
    let (from_controller, into_plant): (Vec<u32>, Vec<u32>) =
        wiring.to_plant.iter().copied().unzip();
    // The outputs exchanged are read too; whether each is without feedthrough is asked of
    // all that is read.
    let without_feedthrough = |fmu: &Fmu, vrs: &[u32], outputs: &[u32]| {
        let description = fmu.model_description();
        vrs.iter()
            .chain(outputs)
            .all(|&vr| description.output_without_feedthrough(vr))
    };
    // Gauss-Seidel sets the plant's inputs after its exchange and nothing into the controller
    // after its own; Jacobi sets both after both exchanges.
    let plant_shared = without_feedthrough(plant, &plant_vrs, &from_plant);
    let controller_shared = coupling == Coupling::GaussSeidel
        || without_feedthrough(controller, &controller_vrs, &from_controller);
    let plant = Reads::new(plant_vrs, from_plant, plant_shared);
    let controller = Reads::new(controller_vrs, from_controller, controller_shared);
    let positions = SignalPositions::new(plant_at, controller_at);
    let row = record_every.map(|_| match read_with_the_others {
        Some(layout) => RowReads::new(layout, (0, Vec::new()), (0, Vec::new())),
        None => RowReads::apart(&wiring.recorded, &plant.vrs, &controller.vrs),
    });
    let (plant_values, controller_values) = (plant.vrs.len(), controller.vrs.len());
    let in_place = positions.read_in_place(plant_values, controller_values);
    Exchange {
        plant,
        controller,
        into_controller,
        into_plant,
        sampled: Sampled::new(plant_values, controller_values, in_place),
        row,
        positions,
        constants: PlantConstants {
            omega_1: f64::NAN,
            tip_coupling: f64::NAN,
        },
    }
}

/// Reads the observation at communication point `t` into `x.sampled.observed` and, when
/// `record` and rows are kept, the recorded row into `row` (its buffer reused from row to row);
/// returns whether it did: at most one Get per FMU of the values read at every point, none
/// where the exchange after the latest step already read them, and for a row one more of its
/// other variables ([`record_row`]).
#[inline(always)]
pub(super) fn sample(
    t: f64,
    x: &mut Exchange,
    plant_fmu: &mut Member,
    controller_fmu: &mut Member,
    record: bool,
    row: &mut Vec<f64>,
) -> Result<bool, Box<MasterError>> {
    let row_due = record && x.row.is_some();
    if x.sampled.in_place && x.plant.fresh && x.controller.fresh && !row_due {
        // The exchanges after the step read every observed signal into the observation and no
        // row is due: what [`sample_reading`] would do then.
        x.plant.fresh = false;
        x.controller.fresh = false;
        let observed = &mut x.sampled.observed;
        observed.t = t;
        observed.tip_coupling = x.constants.tip_coupling;
        return Ok(false);
    }
    sample_reading(t, x, plant_fmu, controller_fmu, record, row)
}

/// [`sample`] in every case: the Gets of values not read yet, the row, the observation.
#[inline(never)]
fn sample_reading(
    t: f64,
    x: &mut Exchange,
    plant_fmu: &mut Member,
    controller_fmu: &mut Member,
    record: bool,
    row: &mut Vec<f64>,
) -> Result<bool, Box<MasterError>> {
    let in_place = x.sampled.in_place;
    let (plant, controller) = x.sampled.buffers();
    x.plant.sample(plant_fmu, plant)?;
    x.controller.sample(controller_fmu, controller)?;
    let recorded = record && record_row(t, x, plant_fmu, controller_fmu, row)?;
    if in_place {
        // The signals are in place; the time and the constant are not read.
        let observed = &mut x.sampled.observed;
        observed.t = t;
        observed.tip_coupling = x.constants.tip_coupling;
    } else {
        let (plant, controller) = (&x.sampled.plant, &x.sampled.controller);
        let observation = x.positions.observation(t, plant, controller, &x.constants);
        x.sampled.observed = observation;
    }
    Ok(recorded)
}

/// When rows are recorded, the row at communication point `t` into `row`: the values read at
/// this point already ([`Sampled::buffers`]) and the row's other variables, read by one more
/// Get of each FMU that has any; returns whether rows are recorded.
#[inline(never)]
pub(super) fn record_row(
    t: f64,
    x: &mut Exchange,
    plant_fmu: &mut Member,
    controller_fmu: &mut Member,
    row: &mut Vec<f64>,
) -> Result<bool, Box<MasterError>> {
    let Some(reads) = x.row.as_mut() else {
        return Ok(false);
    };
    let (plant, controller) = x.sampled.buffers();
    let plant = with_rest(plant_fmu, plant, &reads.plant_rest, &mut reads.plant_values)?;
    let controller = with_rest(
        controller_fmu,
        controller,
        &reads.controller_rest,
        &mut reads.controller_values,
    )?;
    row.clear();
    row.push(t);
    row.extend(reads.layout.iter().map(|&(side, i)| match side {
        Side::Plant => plant[i],
        Side::Controller => controller[i],
    }));
    Ok(true)
}

/// The `values` read at every point, alone without a `rest`; else copied into `all`, followed
/// there by the values of `rest` now, read by one Get of `fmu`.
#[inline(always)]
fn with_rest<'a>(
    fmu: &mut Member,
    values: &'a [f64],
    rest: &[u32],
    all: &'a mut [f64],
) -> Result<&'a [f64], Box<MasterError>> {
    if rest.is_empty() {
        return Ok(values);
    }
    let (read, rest_values) = all.split_at_mut(values.len());
    read.copy_from_slice(values);
    fmu.get(rest, rest_values)?;
    Ok(all)
}

/// Reads the plant's constants once, after initialization.
pub(super) fn read_constants(
    plant: &mut Member,
    wiring: &Wiring,
) -> Result<PlantConstants<f64>, MasterError> {
    let c = &wiring.plant_constants;
    let mut values = [0.0; 2];
    plant.get(&[c.omega_1, c.tip_coupling], &mut values)?;
    let [omega_1, tip_coupling] = values;
    Ok(PlantConstants {
        omega_1,
        tip_coupling,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_finiteness_test_finds_a_non_finite_value_at_every_position() {
        let finite = [
            0.0,
            -0.0,
            1.5,
            -2.0e300,
            f64::MIN_POSITIVE,
            f64::MAX,
            -f64::MAX,
        ];
        // The test chosen for each number of values (written out up to 16, the general one
        // beyond), each on values of every number: its own (the written-out code) and the
        // others (the general test then).
        let tests: Vec<(usize, FiniteTest)> =
            (0..=27).map(|len| (len, FiniteTest::of_len(len))).collect();
        for len in 0..=27 {
            let values: Vec<f64> = (0..len).map(|i| finite[i % finite.len()]).collect();
            for &(chosen_for, test) in &tests {
                let case = format!("test of {chosen_for} values on {len}");
                assert!((test.0)(&values), "{case}: {values:?}");
                for at in 0..len {
                    for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                        let mut with_bad = values.clone();
                        with_bad[at] = bad;
                        assert!(!(test.0)(&with_bad), "{case}: {with_bad:?}");
                    }
                }
            }
        }
    }
}

//! The exchange between the two FMUs at a communication point: what is read from each (the
//! observed signals, the recorded columns, the exchanged outputs, in one Get where the model
//! description allows it), what is set into the other, and the observation and row built from
//! the values read.

use crate::import::Fmu;
use crate::scenario::Coupling;
use crate::verify::Observation;

use super::error::MasterError;
use super::member::Member;
use super::observe::{observation, ControllerSignals, PlantConstants, PlantSignals};
use super::wiring::{Side, Wiring};

/// What the master reads from one FMU at a communication point: the variables the verifier
/// observes, then those recorded, then the outputs exchanged with the other FMU that are
/// neither. Allocated once.
pub(super) struct Reads {
    pub(super) vrs: Vec<u32>,
    pub(super) values: Vec<f64>,
    /// The exchanged outputs, in connection order.
    pub(super) outputs: Vec<u32>,
    /// The position of each of `outputs` in `vrs`.
    pub(super) outputs_at: Vec<usize>,
    /// Where the exchanged outputs start in `vrs` when they lie there side by side in
    /// connection order (then the exchange copies them as one block).
    pub(super) outputs_from: Option<usize>,
    /// Whether the exchange reads all of `vrs` in one Get and the sample reuses the values:
    /// possible when nothing is set into this FMU between the two, or when every one of `vrs`
    /// is an output that depends on no input.
    pub(super) shared: bool,
    /// `values` were read by the exchange after the latest step and not used yet.
    pub(super) fresh: bool,
}

impl Reads {
    pub(super) fn new(mut vrs: Vec<u32>, outputs: Vec<u32>) -> Self {
        let outputs_at: Vec<usize> = outputs.iter().map(|&vr| index_of(&mut vrs, vr)).collect();
        let outputs_from = outputs_at.first().copied().filter(|&first| {
            (first..)
                .zip(&outputs_at)
                .all(|(expected, &at)| at == expected)
        });
        Self {
            values: vec![0.0; vrs.len()],
            vrs,
            outputs,
            outputs_at,
            outputs_from,
            shared: false,
            fresh: false,
        }
    }

    /// Reads the exchanged outputs into `out`, and the whole of `vrs` with them when shared.
    /// An output that is not a finite number is the loop diverging: it is not passed on.
    pub(super) fn exchange(
        &mut self,
        member: &mut Member,
        out: &mut [f64],
        time: f64,
    ) -> Result<(), MasterError> {
        if self.shared {
            member.get(&self.vrs, &mut self.values)?;
            let block = self
                .outputs_from
                .and_then(|from| self.values.get(from..from + out.len()));
            match block {
                Some(block) => out.copy_from_slice(block),
                None => {
                    for (slot, &i) in out.iter_mut().zip(&self.outputs_at) {
                        *slot = self.values[i];
                    }
                }
            }
            self.fresh = true;
        } else {
            member.get(&self.outputs, out)?;
        }
        // Every value tested without a branch per value; the culprit is looked for after.
        if out.iter().fold(true, |all, x| all & x.is_finite()) {
            Ok(())
        } else {
            Err(self.diverged(member, out, time))
        }
    }

    /// The divergence the first non-finite one of the exchanged outputs `out` shows.
    #[cold]
    #[inline(never)]
    fn diverged(&self, member: &Member, out: &[f64], time: f64) -> MasterError {
        let i = out.iter().position(|x| !x.is_finite()).unwrap_or(0);
        MasterError::Diverged {
            fmu: member.file.clone(),
            value_reference: self.outputs[i],
            value: out[i],
            time,
        }
    }

    /// The values of `vrs` now: those the exchange read after the latest step, or a new Get.
    pub(super) fn sample(&mut self, member: &mut Member) -> Result<&[f64], MasterError> {
        if !self.fresh {
            member.get(&self.vrs, &mut self.values)?;
        }
        self.fresh = false;
        Ok(&self.values)
    }
}

/// The exchange: what is read from each FMU, the inputs it sets into the other, and where
/// each recorded column comes from.
pub(super) struct Exchange {
    pub(super) plant: Reads,
    pub(super) controller: Reads,
    pub(super) into_controller: Vec<u32>,
    pub(super) into_plant: Vec<u32>,
    pub(super) to_controller_values: Vec<f64>,
    pub(super) to_plant_values: Vec<f64>,
    /// For each recorded column: side and index into that side's values; `None` when rows
    /// are not recorded.
    pub(super) row_layout: Option<Vec<(Side, usize)>>,
    /// Where each observed plant signal is in the plant's values.
    pub(super) plant_at: PlantSignals<usize>,
    /// Where each observed controller signal is in the controller's values.
    pub(super) controller_at: ControllerSignals<usize>,
    /// The plant's constants, read once after initialization.
    pub(super) constants: PlantConstants<f64>,
}

impl Exchange {
    /// Values read so far no longer describe the FMUs (after a restore, or initialization).
    pub(super) fn forget_reads(&mut self) {
        self.plant.fresh = false;
        self.controller.fresh = false;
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

/// Builds the exchange of `wiring`. With `record_rows` off only the observed variables (and
/// the exchanged outputs) are read and no row is made.
pub(super) fn exchange(
    wiring: &Wiring,
    record_rows: bool,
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
    let row_layout = record_rows.then(|| {
        wiring
            .recorded
            .iter()
            .map(|&(side, vr)| match side {
                Side::Plant => (side, index_of(&mut plant_vrs, vr)),
                Side::Controller => (side, index_of(&mut controller_vrs, vr)),
            })
            .collect()
    });
    let (from_plant, into_controller): (Vec<u32>, Vec<u32>) =
        wiring.to_controller.iter().copied().unzip();
    let (from_controller, into_plant): (Vec<u32>, Vec<u32>) =
        wiring.to_plant.iter().copied().unzip();
    let mut plant_reads = Reads::new(plant_vrs, from_plant);
    let mut controller_reads = Reads::new(controller_vrs, from_controller);
    let without_feedthrough = |fmu: &Fmu, reads: &Reads| {
        let description = fmu.model_description();
        reads
            .vrs
            .iter()
            .all(|&vr| description.output_without_feedthrough(vr))
    };
    // Gauss-Seidel sets the plant's inputs after its exchange and nothing into the controller
    // after its own; Jacobi sets both after both exchanges.
    plant_reads.shared = without_feedthrough(plant, &plant_reads);
    controller_reads.shared =
        coupling == Coupling::GaussSeidel || without_feedthrough(controller, &controller_reads);
    Exchange {
        to_controller_values: vec![0.0; into_controller.len()],
        to_plant_values: vec![0.0; into_plant.len()],
        plant: plant_reads,
        controller: controller_reads,
        into_controller,
        into_plant,
        row_layout,
        plant_at,
        controller_at,
        constants: PlantConstants {
            omega_1: f64::NAN,
            tip_coupling: f64::NAN,
        },
    }
}

/// Reads the observation at communication point `t` into `observed` and, when `record` and
/// rows are kept, the recorded row into `row` (its buffer reused from row to row); returns
/// whether it did: at most one Get per FMU, none where the exchange after the latest step
/// already read the values.
pub(super) fn sample(
    t: f64,
    x: &mut Exchange,
    plant_fmu: &mut Member,
    controller_fmu: &mut Member,
    record: bool,
    observed: &mut Observation,
    row: &mut Vec<f64>,
) -> Result<bool, MasterError> {
    let plant = x.plant.sample(plant_fmu)?;
    let controller = x.controller.sample(controller_fmu)?;
    let layout = x.row_layout.as_ref().filter(|_| record);
    if let Some(layout) = layout {
        row.clear();
        row.push(t);
        row.extend(layout.iter().map(|&(side, i)| match side {
            Side::Plant => plant[i],
            Side::Controller => controller[i],
        }));
    }
    *observed = observation(
        t,
        &x.plant_at,
        plant,
        &x.controller_at,
        controller,
        &x.constants,
    );
    Ok(layout.is_some())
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

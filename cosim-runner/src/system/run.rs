//! The master loop of a general system: fixed communication step `h` on the grid `t0 + k h`;
//! Gauss-Seidel (each instance in the step order is stepped, then its outputs are passed to
//! the inputs they connect to, so later instances see the new values and earlier ones see them
//! at the next step) or Jacobi (every instance steps on the previous point's inputs, then all
//! outputs are passed); initialization passes every instance's outputs in step order once
//! between entering and exiting initialization mode. Inputs not connected keep their start
//! values. With a `FlexibleLink` instance the plant-side checks observe every point.

use std::time::{Duration, Instant};

use crate::import::Fmu;
use crate::master::member::{instantiate, open, Member};
use crate::master::sink::RowSink;
use crate::master::MasterError;
use crate::scenario::{check_time_grid, Coupling};
use crate::verify::{Verification, Verifier};

use super::checks::PlantSide;
use super::error::SystemError;
use super::wiring::{Channel, Column, Kind, SystemWiring, Transfer};
use super::System;

/// What a completed system run produced.
#[derive(Debug)]
pub struct SystemOutput {
    /// `"time"` then the recorded variables (`"instance.variable"`).
    pub columns: Vec<String>,
    /// One row per communication point, `t0` included, Integer and Boolean values as numbers
    /// (`true` = 1), when the rows were kept in memory ([`run_system_on`]); empty when they
    /// went to another [`RowSink`] ([`run_system_into`]).
    pub rows: Vec<Vec<f64>>,
    /// The plant-side checks, when an instance is a `FlexibleLink`.
    pub verification: Option<Verification>,
    /// The Gauss-Seidel step order used (instance names).
    pub order: Vec<String>,
    /// With plant-side checks: the `FlexibleLink` instance and the one driving its `u`.
    pub plant_side: Option<(usize, Option<usize>)>,
    /// Per instance, the `modelName` of its model description.
    pub model_names: Vec<String>,
    /// Per instance, the `guid` of its model description.
    pub guids: Vec<String>,
    /// Communication steps taken.
    pub steps: u64,
    /// Wall-clock time of initialization and stepping.
    pub elapsed: Duration,
}

impl SystemOutput {
    /// The line `cosim-runner run` prints after a system run (after the system's name): steps
    /// and time, how many instances, the step order.
    pub fn summary_line(&self) -> String {
        format!(
            "{} steps in {:.4} s, {} instances, step order {}",
            self.steps,
            self.elapsed.as_secs_f64(),
            self.order.len(),
            self.order.join(", ")
        )
    }
}

/// Values read from one instance for one transfer, one list per type.
#[derive(Default)]
struct Values {
    real: Vec<f64>,
    integer: Vec<i32>,
    boolean: Vec<bool>,
}

/// Reads the sources of `transfer` from `from`.
fn read(transfer: &Transfer, from: &mut Member, values: &mut Values) -> Result<(), MasterError> {
    let (real, integer, boolean) = (&transfer.real, &transfer.integer, &transfer.boolean);
    values.real.resize(real.sources.len(), 0.0);
    values.integer.resize(integer.sources.len(), 0);
    values.boolean.resize(boolean.sources.len(), false);
    if !real.sources.is_empty() {
        from.get(&real.sources, &mut values.real)?;
    }
    if !integer.sources.is_empty() {
        let result = from
            .instance
            .get_integer(&integer.sources, &mut values.integer);
        result.map_err(from.fail())?;
    }
    if !boolean.sources.is_empty() {
        let result = from
            .instance
            .get_boolean(&boolean.sources, &mut values.boolean);
        result.map_err(from.fail())?;
    }
    Ok(())
}

/// Writes `values` into the targets of `transfer` on `to`.
fn write(transfer: &Transfer, to: &mut Member, values: &Values) -> Result<(), MasterError> {
    let (real, integer, boolean): (&Channel, &Channel, &Channel) =
        (&transfer.real, &transfer.integer, &transfer.boolean);
    if !real.targets.is_empty() {
        to.set(&real.targets, &values.real)?;
    }
    if !integer.targets.is_empty() {
        let result = to.instance.set_integer(&integer.targets, &values.integer);
        result.map_err(to.fail())?;
    }
    if !boolean.targets.is_empty() {
        let result = to.instance.set_boolean(&boolean.targets, &values.boolean);
        result.map_err(to.fail())?;
    }
    Ok(())
}

/// Passes every output of instance `from` to the inputs it is connected to.
fn push(
    wiring: &SystemWiring,
    members: &mut [Member],
    from: usize,
    values: &mut Values,
) -> Result<(), MasterError> {
    for transfer in wiring.transfers.iter().filter(|t| t.from == from) {
        read(transfer, &mut members[from], values)?;
        write(transfer, &mut members[transfer.to], values)?;
    }
    Ok(())
}

/// The recorded values of one row into `out` (cleared first): `t`, then column by column.
fn row(
    t: f64,
    columns: &[Column],
    members: &mut [Member],
    out: &mut Vec<f64>,
) -> Result<(), MasterError> {
    out.clear();
    out.push(t);
    for column in columns {
        let member = &mut members[column.instance];
        let value = match column.kind {
            Kind::Real => {
                let mut v = [0.0];
                member.get(&[column.vr], &mut v)?;
                v[0]
            }
            Kind::Integer => {
                let mut v = [0];
                let r = member.instance.get_integer(&[column.vr], &mut v);
                r.map_err(member.fail())?;
                f64::from(v[0])
            }
            Kind::Boolean => {
                let mut v = [false];
                let r = member.instance.get_boolean(&[column.vr], &mut v);
                r.map_err(member.fail())?;
                f64::from(u8::from(v[0]))
            }
        };
        out.push(value);
    }
    Ok(())
}

/// Opens every archive of `system` and runs it ([`run_system_on`]).
pub fn run_system(system: &System) -> Result<SystemOutput, SystemError> {
    let fmus = open_instances(system)?;
    run_system_on(system, &fmus)
}

/// The archive of every instance of `system`, opened (extracted and loaded), in instance
/// order, after its time grid is checked.
pub fn open_instances(system: &System) -> Result<Vec<Fmu>, SystemError> {
    grid(system)?;
    let fmus = system
        .instances
        .iter()
        .map(|i| open(&i.fmu))
        .collect::<Result<Vec<Fmu>, MasterError>>()?;
    Ok(fmus)
}

fn grid(system: &System) -> Result<u64, SystemError> {
    check_time_grid(system.start, system.stop, system.step).map_err(|(field, reason)| {
        SystemError::Invalid {
            system: system.name.clone(),
            field,
            reason,
        }
    })
}

/// Runs `system` on archives opened before (one per instance, in order) with every row kept
/// in [`SystemOutput::rows`] ([`run_system_into`] with a `Vec` as the sink).
pub fn run_system_on(system: &System, fmus: &[Fmu]) -> Result<SystemOutput, SystemError> {
    let mut rows = Vec::new();
    let mut output = run_system_into(system, fmus, Some(&mut rows as &mut dyn RowSink))?;
    output.rows = rows;
    Ok(output)
}

/// Runs `system` on archives opened before (one per instance, in order): checks the wiring
/// before anything runs, instantiates, sets the parameters, initializes, steps to `stop`,
/// hands a row to `sink` at every communication point (every [`System::output_interval`] and
/// at the last point, when the system has one) as soon as it is read (none when `sink` is
/// `None`; [`SystemOutput::rows`] stays empty) and, with a `FlexibleLink` instance, judges
/// the plant-side checks. Instances are terminated after a completed run and freed in every
/// case.
pub fn run_system_into(
    system: &System,
    fmus: &[Fmu],
    mut sink: Option<&mut dyn RowSink>,
) -> Result<SystemOutput, SystemError> {
    let steps = grid(system)?;
    system
        .validate()
        .map_err(|(field, reason)| SystemError::Invalid {
            system: system.name.clone(),
            field,
            reason,
        })?;
    let wiring = SystemWiring::resolve(system, fmus)?;
    let plant_side = PlantSide::resolve(system, fmus)?;
    let started = Instant::now();
    let mut members = Vec::with_capacity(fmus.len());
    for (spec, fmu) in system.instances.iter().zip(fmus) {
        members.push(instantiate(fmu, &spec.fmu, &spec.name)?);
    }
    for (member, settings) in members.iter_mut().zip(&wiring.settings) {
        member.apply(settings)?;
    }
    let (t0, h) = (system.start, system.step);
    for member in &mut members {
        let result = member
            .instance
            .setup_experiment(None, t0, Some(system.stop))
            .and_then(|()| member.instance.enter_initialization_mode());
        result.map_err(member.fail())?;
    }
    let mut values = Values::default();
    for &i in &wiring.order {
        push(&wiring, &mut members, i, &mut values)?;
    }
    for member in &mut members {
        let result = member.instance.exit_initialization_mode();
        result.map_err(member.fail())?;
    }
    let mut checks = match &plant_side {
        Some(side) => {
            let constants = side.constants(&mut members)?;
            let settings = side.settings(system, &mut members, constants.omega_1)?;
            Some((side, constants, Verifier::new(settings)))
        }
        None => None,
    };
    let record_every = system
        .record_every()
        .map_err(|(field, reason)| SystemError::Invalid {
            system: system.name.clone(),
            field,
            reason,
        })?;
    let mut columns = vec!["time".to_string()];
    columns.extend(wiring.columns.iter().cloned());
    if let Some(sink) = sink.as_deref_mut() {
        // t0, every `record_every`-th point and the last one.
        let rows = 1 + steps / record_every + u64::from(!steps.is_multiple_of(record_every));
        sink.begin(&columns, rows).map_err(MasterError::from)?;
    }
    // One buffer for every row: the sink copies or formats what it keeps.
    let mut recorded_row = Vec::with_capacity(columns.len());
    if let Some(sink) = sink.as_deref_mut() {
        row(t0, &wiring.recorded, &mut members, &mut recorded_row)?;
        sink.push(&recorded_row).map_err(MasterError::from)?;
    }
    if let Some((side, constants, verifier)) = &mut checks {
        verifier.observe(&side.observe(t0, &mut members, constants)?);
    }
    for k in 0..steps {
        // The grid point t0 + k h, not a running sum.
        let tc = t0 + k as f64 * h;
        match system.coupling {
            Coupling::GaussSeidel => {
                for &i in &wiring.order {
                    members[i].step(tc, h)?;
                    push(&wiring, &mut members, i, &mut values)?;
                }
            }
            Coupling::Jacobi => {
                for member in &mut members {
                    member.step(tc, h)?;
                }
                for i in 0..members.len() {
                    push(&wiring, &mut members, i, &mut values)?;
                }
            }
        }
        let t = t0 + (k + 1) as f64 * h;
        let record = (k + 1) % record_every == 0 || k + 1 == steps;
        if let Some(sink) = sink.as_deref_mut().filter(|_| record) {
            row(t, &wiring.recorded, &mut members, &mut recorded_row)?;
            sink.push(&recorded_row).map_err(MasterError::from)?;
        }
        if let Some((side, constants, verifier)) = &mut checks {
            verifier.observe(&side.observe(t, &mut members, constants)?);
        }
    }
    for member in &mut members {
        let result = member.instance.terminate();
        result.map_err(member.fail())?;
    }
    Ok(SystemOutput {
        columns,
        rows: Vec::new(),
        verification: checks.map(|(side, _, verifier)| side.finish(system, verifier)),
        plant_side: plant_side
            .as_ref()
            .map(|side| (side.plant, side.controller)),
        model_names: fmus
            .iter()
            .map(|f| f.model_description().model_name.clone())
            .collect(),
        guids: fmus
            .iter()
            .map(|f| f.model_description().guid.clone())
            .collect(),
        order: wiring
            .order
            .iter()
            .map(|&i| system.instances[i].name.clone())
            .collect(),
        steps,
        elapsed: started.elapsed(),
    })
}

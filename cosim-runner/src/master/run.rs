//! The master algorithm: fixed communication step `h` on the grid `t0 + k h`, Gauss-Seidel
//! (plant, then controller: no delay) or Jacobi (both with the previous point's inputs: one step
//! of delay), initialization with the initial exchange along the connections, Discard and Error
//! handling, optional step rejection, and at every communication point the verifier's
//! observation and one recorded row.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use crate::import::Fmu;
use crate::scenario::{Coupling, Scenario};
use crate::verify::settings::vibration_window;
use crate::verify::{Law, Verification, Verifier, VerifierSettings};

use super::error::{MasterError, Usage};
use super::exchange::{exchange, read_constants, record_row, sample, Exchange, InPlaceOutputs};
use super::member::{instantiate, open, Member, Slot};
use super::observe::PlantConstants;
use super::sink::RowSink;
use super::wiring::Wiring;

/// What a completed (or, when expected, diverged) run produced.
#[derive(Debug)]
pub struct RunOutput {
    /// `"time"` then the recorded variables (`"plant.theta"`, `"controller.u"`, ...).
    pub columns: Vec<String>,
    /// One row per recorded communication point, `t0` included, when the rows were kept in
    /// memory ([`run_on`] with [`RunOptions::record_rows`]); empty when they went to another
    /// [`RowSink`] ([`run_into`]) or were not recorded.
    pub rows: Vec<Vec<f64>>,
    /// The live verifier's checks and figures of the run.
    pub verification: Verification,
    /// Communication steps taken.
    pub steps: u64,
    /// Steps that were rejected and retried with halved steps.
    pub rejected_steps: u64,
    /// For a scenario that expects divergence: why the run stopped early.
    pub divergence: Option<String>,
    /// Wall-clock time of initialization and stepping.
    pub elapsed: Duration,
}

/// Called with (steps done, steps in total) every few hundred steps.
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64);

struct Session {
    plant: Member,
    controller: Member,
    exchange: Exchange,
    coupling: Coupling,
    max_halvings: Option<u32>,
    rejected_steps: u64,
}

impl Session {
    #[inline(always)]
    fn plant_to_controller(&mut self, time: f64) -> Result<(), Box<MasterError>> {
        let x = &mut self.exchange;
        let (values, _) = x.sampled.buffers();
        let outputs = x.plant.exchange(&mut self.plant, values, time)?;
        self.controller.set(&x.into_controller, outputs)
    }

    #[inline(always)]
    fn controller_to_plant(&mut self, time: f64) -> Result<(), Box<MasterError>> {
        let x = &mut self.exchange;
        let (_, values) = x.sampled.buffers();
        let outputs = x.controller.exchange(&mut self.controller, values, time)?;
        self.plant.set(&x.into_plant, outputs)
    }

    /// One coupled step over `[tc, tc + h]` without rejection; inlined into the run loop (and
    /// into `advance`), with the importer's calls inlined into it.
    #[inline(always)]
    fn coupled_step(&mut self, tc: f64, h: f64) -> Result<(), Box<MasterError>> {
        match self.coupling {
            Coupling::GaussSeidel => {
                self.plant.step(tc, h)?;
                self.plant_to_controller(tc + h)?;
                self.controller.step(tc, h)?;
                self.controller_to_plant(tc + h)
            }
            Coupling::Jacobi => {
                self.plant.step(tc, h)?;
                self.controller.step(tc, h)?;
                let x = &mut self.exchange;
                let (plant_values, controller_values) = x.sampled.buffers();
                let to_controller = x.plant.exchange(&mut self.plant, plant_values, tc + h)?;
                let to_plant =
                    x.controller
                        .exchange(&mut self.controller, controller_values, tc + h)?;
                self.controller.set(&x.into_controller, to_controller)?;
                self.plant.set(&x.into_plant, to_plant)
            }
        }
    }

    /// [`Exchange::in_place_outputs`] when the steps are Gauss-Seidel without step rejection:
    /// then every step can be [`Session::in_place_step`].
    fn in_place_outputs(&self) -> Option<InPlaceOutputs> {
        if self.coupling == Coupling::GaussSeidel && self.max_halvings.is_none() {
            self.exchange.in_place_outputs()
        } else {
            None
        }
    }

    /// [`Session::coupled_step`] of Gauss-Seidel for a run whose exchanges read in place, with
    /// the outputs passed on at `outputs`: the same calls (DoStep, Get, Set of the plant's
    /// outputs, DoStep, Get, Set of the controller's), tests and errors, without deciding
    /// again on every step how the values are read; after it the observation's signals are
    /// those at `tc + h`.
    #[inline(always)]
    fn in_place_step(
        &mut self,
        tc: f64,
        h: f64,
        outputs: &InPlaceOutputs,
    ) -> Result<(), Box<MasterError>> {
        let x = &mut self.exchange;
        let (plant_values, controller_values) = x.sampled.signal_blocks();
        self.plant.step(tc, h)?;
        let to_controller = x.plant.exchange_in_place(
            &mut self.plant,
            plant_values,
            outputs.plant.clone(),
            tc + h,
        )?;
        self.controller.set(&x.into_controller, to_controller)?;
        self.controller.step(tc, h)?;
        let to_plant = x.controller.exchange_in_place(
            &mut self.controller,
            controller_values,
            outputs.controller.clone(),
            tc + h,
        )?;
        self.plant.set(&x.into_plant, to_plant)
    }

    /// [`sample`] of both FMUs at communication point `t`: the observation, and the row into
    /// `row` when `record`; returns whether a row was recorded.
    #[inline(always)]
    fn sample(
        &mut self,
        t: f64,
        record: bool,
        row: &mut Vec<f64>,
    ) -> Result<bool, Box<MasterError>> {
        sample(
            t,
            &mut self.exchange,
            &mut self.plant,
            &mut self.controller,
            record,
            row,
        )
    }

    fn save(&mut self, slot: Slot) -> Result<(), MasterError> {
        self.plant.save(slot)?;
        self.controller.save(slot)
    }

    /// Restores both FMUs; values read before are stale.
    fn restore(&mut self, slot: Slot) -> Result<(), MasterError> {
        self.exchange.forget_reads();
        self.plant.restore(slot)?;
        self.controller.restore(slot)
    }

    /// Redoes the grid step `[tc, tc + h]` from its checkpoint as `2^halvings` equal steps.
    fn redo_in_pieces(&mut self, tc: f64, h: f64, halvings: u32) -> Result<(), Box<MasterError>> {
        self.restore(Slot::Checkpoint)?;
        self.rejected_steps += 1;
        let pieces = 1u32 << halvings;
        let piece = h / f64::from(pieces);
        for i in 0..pieces {
            self.advance(tc + f64::from(i) * piece, piece, halvings)?;
        }
        Ok(())
    }

    /// A coupled step; with step rejection on, a Discard restores both FMUs and the step is
    /// retried as two halves, each of which may be halved again up to the limit.
    fn advance(&mut self, tc: f64, h: f64, halvings: u32) -> Result<(), Box<MasterError>> {
        let Some(limit) = self.max_halvings else {
            return self.coupled_step(tc, h);
        };
        self.save(Slot::Step)?;
        match self.coupled_step(tc, h) {
            Err(error) if matches!(*error, MasterError::Discarded { .. }) && halvings < limit => {
                self.restore(Slot::Step)?;
                self.rejected_steps += 1;
                let half = 0.5 * h;
                self.advance(tc, half, halvings + 1)?;
                self.advance(tc + half, half, halvings + 1)
            }
            other => other,
        }
    }
}

fn can_get_and_set_state(fmu: &Fmu) -> bool {
    fmu.model_description()
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_get_and_set_fmu_state)
}

/// The verifier's settings: law and gains as the controller FMU has them after the scenario's
/// parameters were set, the window of `vibration_decay` from the plant's lowest natural
/// frequency, tolerances and expectations from the scenario.
fn verifier_settings(
    scenario: &Scenario,
    controller: &mut Member,
    wiring: &Wiring,
    constants: &PlantConstants<f64>,
) -> Result<VerifierSettings, MasterError> {
    let g = &wiring.gains;
    let mut codes = [0; 2];
    let result = controller
        .instance
        .get_integer(&[g.law, g.nominal_modes], &mut codes);
    result.map_err(controller.fail())?;
    let [law_code, nominal_modes] = codes;
    let mut gains = [0.0; 8];
    controller.get(
        &[
            g.lambda, g.k, g.eps_e, g.eps_s, g.lambda2, g.k2, g.phi_b, g.gamma,
        ],
        &mut gains,
    )?;
    let [lambda, k, eps_e, eps_s, lambda2, k2, phi_b, gamma] = gains;
    let law = Law::from_code(law_code).ok_or_else(|| MasterError::Variable {
        fmu: controller.file.clone(),
        name: "law".to_string(),
        usage: Usage::Observed,
        reason: format!("is {law_code}, not a law the verifier knows (0, 1 or 2)"),
    })?;
    let defaults = VerifierSettings::default();
    Ok(VerifierSettings {
        law,
        lambda,
        lambda2,
        k,
        k2,
        gamma,
        nominal_modes: usize::try_from(nominal_modes).unwrap_or(1).clamp(1, 4),
        eps_e,
        eps_s,
        phi_b,
        step: scenario.step,
        decrease_tolerance: scenario
            .checks
            .tolerances
            .decrease
            .unwrap_or(defaults.decrease_tolerance),
        rate_tolerance: scenario
            .checks
            .tolerances
            .rate
            .unwrap_or(defaults.rate_tolerance),
        settle_time: scenario.settle_time.unwrap_or(defaults.settle_time),
        tracking_tolerance: defaults.tracking_tolerance,
        vibration_window: if constants.omega_1.is_finite() && constants.omega_1 > 0.0 {
            vibration_window(constants.omega_1)
        } else {
            defaults.vibration_window
        },
        expectations: scenario.checks.expectations.clone(),
    })
}

/// The message of a step's error that is the divergence `scenario` expects (the run stops
/// there), else the run's error.
fn expected_divergence(
    error: Box<MasterError>,
    scenario: &Scenario,
) -> Result<String, MasterError> {
    if error.is_divergence() && scenario.expect_divergence {
        Ok(error.to_string())
    } else {
        Err(*error)
    }
}

/// How often the progress callback is called.
const PROGRESS_EVERY: u64 = 500;

/// A countdown to every `every`-th step, standing in for `taken % every == 0` on every step
/// (no division).
struct Every {
    every: u64,
    left: u64,
}

impl Every {
    fn new(every: u64) -> Self {
        Self { every, left: every }
    }

    /// Counts one more step; whether the number of steps counted is a multiple of `every`
    /// (every step when `every` is 0 or 1).
    #[inline]
    fn tick(&mut self) -> bool {
        if self.left <= 1 {
            self.left = self.every;
            true
        } else {
            self.left -= 1;
            false
        }
    }
}

/// What a run keeps besides its verification.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOptions {
    /// Record one row per communication point into [`RunOutput::rows`]; when off, only the
    /// variables the verifier observes are read and `rows` stays empty.
    pub record_rows: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self { record_rows: true }
    }
}

/// The number of communication steps, or the scenario's time grid at fault.
fn step_count(scenario: &Scenario) -> Result<u64, MasterError> {
    scenario
        .step_count()
        .map_err(|(field, reason)| MasterError::Scenario {
            scenario: scenario.name.clone(),
            field,
            reason,
        })
}

/// The plant and controller archives of a scenario, opened (extracted and loaded) once so that
/// several runs can instantiate them in turn.
pub struct FmuPair {
    plant: Fmu,
    controller: Fmu,
    plant_file: PathBuf,
    controller_file: PathBuf,
}

impl FmuPair {
    /// Opens the scenario's plant and controller archives.
    pub fn open(scenario: &Scenario) -> Result<Self, MasterError> {
        let plant_file = scenario.plant_fmu();
        let controller_file = scenario.controller_fmu();
        Ok(Self {
            plant: open(&plant_file)?,
            controller: open(&controller_file)?,
            plant_file,
            controller_file,
        })
    }
}

/// Runs a scenario: opens both FMUs, checks the wiring before anything runs, initializes with
/// the initial exchange, steps to `stop` and verifies at every communication point. FMUs are
/// terminated and freed in every case (after fmi2Error freed without Terminate).
pub fn run(scenario: &Scenario, progress: Progress<'_>) -> Result<RunOutput, MasterError> {
    run_with(scenario, RunOptions::default(), progress)
}

/// [`run`] with `options`.
pub fn run_with(
    scenario: &Scenario,
    options: RunOptions,
    progress: Progress<'_>,
) -> Result<RunOutput, MasterError> {
    step_count(scenario)?;
    let pair = FmuPair::open(scenario)?;
    run_on(&pair, scenario, options, progress)
}

/// [`run`] on archives opened before (the scenario's `fmu` paths are not looked at), with
/// `options`.
pub fn run_on(
    pair: &FmuPair,
    scenario: &Scenario,
    options: RunOptions,
    progress: Progress<'_>,
) -> Result<RunOutput, MasterError> {
    let mut rows = Vec::new();
    let sink = options.record_rows.then_some(&mut rows as &mut dyn RowSink);
    let mut output = run_into(pair, scenario, sink, progress)?;
    output.rows = rows;
    Ok(output)
}

/// The number of rows a run of `steps` steps records, one every `record_every` steps: `t0`,
/// every `record_every`-th point and the last one.
fn recorded_rows(steps: u64, record_every: u64) -> u64 {
    1 + steps / record_every + u64::from(!steps.is_multiple_of(record_every))
}

/// [`run_on`] with the rows handed to `sink` as they are sampled (none are recorded when it is
/// `None`); [`RunOutput::rows`] stays empty.
pub fn run_into(
    pair: &FmuPair,
    scenario: &Scenario,
    mut sink: Option<&mut dyn RowSink>,
    progress: Progress<'_>,
) -> Result<RunOutput, MasterError> {
    let steps = step_count(scenario)?;
    let FmuPair {
        plant: plant_fmu,
        controller: controller_fmu,
        plant_file,
        controller_file,
    } = pair;
    let wiring = Wiring::resolve(
        scenario,
        plant_fmu,
        controller_fmu,
        plant_file,
        controller_file,
    )?;
    let max_halvings = scenario.step_rejection.map(|r| r.max_halvings);
    if max_halvings.is_some() {
        for (fmu, file) in [(plant_fmu, plant_file), (controller_fmu, controller_file)] {
            if !can_get_and_set_state(fmu) {
                return Err(MasterError::Capability {
                    fmu: file.clone(),
                    reason: "step rejection needs canGetAndSetFMUstate=\"true\"".into(),
                });
            }
        }
    }
    let record_every =
        scenario
            .record_every()
            .map_err(|(field, reason)| MasterError::Scenario {
                scenario: scenario.name.clone(),
                field,
                reason,
            })?;
    let started = Instant::now();
    let exchange = exchange(
        &wiring,
        sink.is_some().then_some(record_every),
        scenario.coupling,
        plant_fmu,
        controller_fmu,
    );
    let mut session = Session {
        plant: instantiate(plant_fmu, plant_file, "plant")?,
        controller: instantiate(controller_fmu, controller_file, "controller")?,
        exchange,
        coupling: scenario.coupling,
        max_halvings,
        rejected_steps: 0,
    };
    session.plant.apply(&wiring.plant_settings)?;
    session.controller.apply(&wiring.controller_settings)?;
    let (t0, h) = (scenario.start, scenario.step);
    for member in [&mut session.plant, &mut session.controller] {
        let result = member
            .instance
            .setup_experiment(None, t0, Some(scenario.stop))
            .and_then(|()| member.instance.enter_initialization_mode());
        result.map_err(member.fail())?;
    }
    session.plant_to_controller(t0)?;
    session.controller_to_plant(t0)?;
    for member in [&mut session.plant, &mut session.controller] {
        let result = member.instance.exit_initialization_mode();
        result.map_err(member.fail())?;
    }
    // Values read in initialization mode are not taken for the first communication point.
    session.exchange.forget_reads();
    session.exchange.constants = read_constants(&mut session.plant, &wiring)?;
    let settings = verifier_settings(
        scenario,
        &mut session.controller,
        &wiring,
        &session.exchange.constants,
    )?;
    let mut verifier = Verifier::new(settings);
    let mut columns = vec!["time".to_string()];
    columns.extend(wiring.columns.iter().cloned());
    if let Some(sink) = sink.as_deref_mut() {
        sink.begin(&columns, recorded_rows(steps, record_every))?;
    }
    // One row buffer, refilled at every recorded point.
    let mut row = Vec::with_capacity(columns.len());
    let recorded = session.sample(t0, true, &mut row)?;
    verifier.observe(&session.exchange.sampled.observed);
    if let (Some(sink), true) = (sink.as_deref_mut(), recorded) {
        sink.push(&row)?;
    }
    let mut divergence = None;
    let mut taken = 0;
    let mut row_due = Every::new(record_every);
    let mut progress_due = Every::new(PROGRESS_EVERY);
    // The step index k in floating point, counted exactly (a run has at most 1e9 steps), so
    // that the grid points need no integer conversion.
    let mut index = 0.0;
    // The steps of a run whose exchanges read in place, Gauss-Seidel, without step rejection:
    // what the general loop below does then (its sample reads and copies nothing where no row
    // is due, and no step is redone), the observation lacking only its time after each step
    // (its constant `tip_coupling` was set by the sample at t0, and no Get writes it). The
    // steps go in runs that end where a row or the progress is due (every `record_every`-th
    // and every `PROGRESS_EVERY`-th step, and the last), with the row recorded and the
    // progress reported after each: at the same steps as the countdowns of the general loop,
    // without their tests on every step.
    if let Some(outputs) = session.in_place_outputs() {
        // Without rows, no run ends for one before the last step.
        let mut next_row = if sink.is_some() { record_every } else { steps };
        let mut next_progress = PROGRESS_EVERY;
        'steps: while taken < steps {
            let (start, end) = (taken, steps.min(next_row).min(next_progress));
            for k in start..end {
                let tc = t0 + index * h;
                if let Err(error) = session.in_place_step(tc, h, &outputs) {
                    taken = k;
                    divergence = Some(expected_divergence(error, scenario)?);
                    break 'steps;
                }
                index += 1.0;
                session.exchange.sampled.observed.t = t0 + index * h;
                verifier.observe(&session.exchange.sampled.observed);
            }
            taken = end;
            if taken == next_row || taken == steps {
                next_row += record_every;
                if let Some(sink) = sink.as_deref_mut() {
                    let t = session.exchange.sampled.observed.t;
                    record_row(
                        t,
                        &mut session.exchange,
                        &mut session.plant,
                        &mut session.controller,
                        &mut row,
                    )?;
                    sink.push(&row)?;
                }
            }
            if taken == next_progress || taken == steps {
                next_progress += PROGRESS_EVERY;
                progress(taken, steps);
            }
        }
    } else {
        for k in 0..steps {
            // The grid point t0 + k h, not a running sum.
            let tc = t0 + index * h;
            let advanced = if session.max_halvings.is_some() {
                session.save(Slot::Checkpoint)?;
                session.advance(tc, h, 0)
            } else {
                session.coupled_step(tc, h)
            };
            if let Err(error) = advanced {
                divergence = Some(expected_divergence(error, scenario)?);
                break;
            }
            taken = k + 1;
            index += 1.0;
            let t = t0 + index * h;
            // Rows at every `record_every`-th point and at the last one.
            let record = row_due.tick() || taken == steps;
            let mut recorded = session.sample(t, record, &mut row)?;
            // Step rejection after a failed check: a step that would raise V while |s| > eps_s is
            // redone from its checkpoint in 2, 4, ... pieces (the controller samples more often)
            // up to the limit; the last attempt stands and the verifier judges it.
            let mut halvings = 0;
            while session.max_halvings.is_some_and(|limit| halvings < limit)
                && verifier.would_violate_decrease(&session.exchange.sampled.observed)
            {
                halvings += 1;
                session.redo_in_pieces(tc, h, halvings)?;
                recorded = session.sample(t, record, &mut row)?;
            }
            verifier.observe(&session.exchange.sampled.observed);
            if let (Some(sink), true) = (sink.as_deref_mut(), recorded) {
                sink.push(&row)?;
            }
            if progress_due.tick() || taken == steps {
                progress(taken, steps);
            }
        }
    }
    if divergence.is_none() {
        for member in [&mut session.plant, &mut session.controller] {
            let result = member.instance.terminate();
            result.map_err(member.fail())?;
        }
    }
    Ok(RunOutput {
        columns,
        rows: Vec::new(),
        verification: verifier.finish(),
        steps: taken,
        rejected_steps: session.rejected_steps,
        divergence,
        elapsed: started.elapsed(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_countdown_is_due_where_the_count_is_a_multiple() {
        for every in 1..=7 {
            let mut due = Every::new(every);
            let ticks: Vec<bool> = (1..=60).map(|_| due.tick()).collect();
            let multiples: Vec<bool> = (1..=60u64).map(|n| n % every == 0).collect();
            assert_eq!(ticks, multiples, "every {every}");
        }
        let mut always = Every::new(0);
        assert!((0..5).all(|_| always.tick()));
    }
}

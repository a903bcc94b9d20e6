//! Robustness of the exported FMI API of dist/FlexibleLink.fmu and
//! dist/FuzzyTSMC.fmu, driven through the importer: seeded random call
//! sequences (setup, enter/exit initialization, step, get/set of every base
//! type, terminate, reset, FMU states and mutated serialized states) with
//! valid and invalid value references, NaN/inf/huge values and random
//! communication points and step sizes. Properties:
//! - no crash and no hang: each sequence runs on a watchdog thread;
//! - every failure is an error status (fmi2Error or fmi2Discard), never
//!   fmi2Fatal, an invalid status or a panic;
//! - calls naming an unknown value reference never succeed;
//! - after fmi2Error only Reset or SetFMUstate are used (the master's rule,
//!   enforced by the importer), after which the instance works again.
//!
//! The FMUs are skipped with a note when `make fmus` has not run.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use cosim_runner::import::{
    BaseType, FmiError, Fmu, FmuState, Instance, InstanceOptions, LogEcho, Status, StepResult,
};
use fmi2_sys::fmi2Status;

use common::Rng;

const SEEDS: u64 = 200;
const CALLS: usize = 400;
/// A sequence of CALLS calls takes milliseconds; this much means a hang.
const WATCHDOG: Duration = Duration::from_secs(20);
const INVALID_VRS: &[u32] = &[9999, 150, 300, u32::MAX];
const REALS: &[f64] = &[
    0.0,
    1e-3,
    -0.5,
    1.0,
    2.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e308,
    -1e308,
    5e-324,
    1e-300,
    -0.0,
];
const INTEGERS: &[i32] = &[0, 1, 2, 3, 4, 5, -1, i32::MIN, i32::MAX];
/// Huge steps are left to `huge_steps_return` (one hang would stop the
/// random sequences at the first seed drawing one).
const STEPS: &[f64] = &[
    1e-4,
    1e-4,
    1e-3,
    1.0 / 60.0,
    0.0,
    -1e-4,
    f64::NAN,
    5e-324,
    1e-12,
    0.05,
];

fn dist(name: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../dist")
        .join(name);
    if path.is_file() {
        Some(path)
    } else {
        eprintln!(
            "note: {} not built (run `make fmus`); skipped",
            path.display()
        );
        None
    }
}

/// Value references by base type, from the model description.
struct Vrs {
    by_type: Vec<(BaseType, Vec<u32>)>,
}

impl Vrs {
    fn new(fmu: &Fmu) -> Self {
        let mut by_type: Vec<(BaseType, Vec<u32>)> = Vec::new();
        // max_substep sets the work per step: a vanishing value hangs
        // FlexibleLink (see `huge_steps_return`), which would stop these
        // sequences at the first seed drawing one.
        let vars = &fmu.model_description().model_variables;
        for v in vars.iter().filter(|v| v.name != "max_substep") {
            let t = v.kind.base_type();
            match by_type.iter_mut().find(|(b, _)| *b == t) {
                Some((_, list)) => list.push(v.value_reference),
                None => by_type.push((t, vec![v.value_reference])),
            }
        }
        Self { by_type }
    }

    fn of(&self, t: BaseType) -> &[u32] {
        self.by_type
            .iter()
            .find(|(b, _)| *b == t)
            .map_or(&[], |(_, l)| l.as_slice())
    }

    /// 0..=4 references of type `t`, sometimes an unknown one among them;
    /// returns whether all are known.
    fn draw(&self, rng: &mut Rng, t: BaseType) -> (Vec<u32>, bool) {
        let known = self.of(t);
        let n = rng.below(5);
        let mut all_known = true;
        let vrs = (0..n)
            .map(|_| {
                if known.is_empty() || rng.chance(15) {
                    all_known = false;
                    rng.pick(INVALID_VRS)
                } else {
                    rng.pick(known)
                }
            })
            .collect();
        (vrs, all_known)
    }
}

fn real(rng: &mut Rng) -> f64 {
    if rng.chance(20) {
        f64::from_bits(rng.next())
    } else {
        rng.pick(REALS)
    }
}

/// What one sequence observed, for the coverage checks.
#[derive(Default)]
struct Tally {
    ok_steps: usize,
    errors: usize,
    recoveries: usize,
}

/// Records the call in progress for the watchdog and failure messages.
fn note(trace: &Mutex<String>, text: String) {
    *trace.lock().unwrap() = text;
}

/// One seeded call sequence on one instance.
struct Sequence<'a> {
    rng: Rng,
    inst: Instance,
    vrs: &'a Vrs,
    states: Vec<FmuState>,
    serialized: Vec<u8>,
    /// The next expected communication point.
    t: f64,
    tally: Tally,
    /// The call in progress, read by the watchdog.
    trace: Arc<Mutex<String>>,
    /// Where the instance should be: 0 instantiated, 1 initialization mode,
    /// 2 stepping; steers the plausible calls.
    phase: u8,
}

impl Sequence<'_> {
    fn traced(&self) -> String {
        self.trace.lock().unwrap().clone()
    }

    /// Checks a failed call: an error status (or the importer's refusal),
    /// never fmi2Fatal, fmi2Pending or an invalid status.
    fn failed(&mut self, error: &FmiError) {
        match error.status() {
            None
            | Some(Status::Known(fmi2Status::fmi2Error))
            | Some(Status::Known(fmi2Status::fmi2Discard)) => self.tally.errors += 1,
            Some(other) => panic!("{}: returned {other}: {error}", self.traced()),
        }
    }

    /// After fmi2Error the master may only reset or restore a state.
    fn recover(&mut self) {
        let result = if !self.states.is_empty() && self.rng.chance(50) {
            let i = self.rng.below(self.states.len());
            note(&self.trace, format!("set_fmu_state({i}) after an error"));
            self.inst.set_fmu_state(&self.states[i])
        } else {
            note(&self.trace, "reset after an error".into());
            self.t = 0.0;
            self.phase = 0;
            self.inst.reset()
        };
        match result {
            Ok(()) => self.tally.recoveries += 1,
            Err(e) => self.failed(&e),
        }
    }

    /// One random call.
    fn call(&mut self) {
        if self.inst.is_errored() {
            self.recover();
            return;
        }
        // Purely random calls rarely get past initialization: six in ten
        // follow the phase (setup, enter, exit, then steps at t with h =
        // 1e-4), the others are drawn from everything below.
        let plausible = self.rng.chance(60);
        let choice = match (plausible, self.phase) {
            (true, 0) if self.rng.chance(50) => 0,
            (true, 0) => 1,
            (true, 1) => 2,
            (true, _) => 3,
            (false, _) => self.rng.below(15),
        };
        let rng = &mut self.rng;
        let vrs = self.vrs;
        let (result, unknown_vr): (Result<(), FmiError>, bool) = match choice {
            0 => {
                let wild = !plausible;
                let tolerance = (wild && rng.chance(50)).then(|| real(rng));
                let start = if wild && rng.chance(50) {
                    real(rng)
                } else {
                    0.0
                };
                let stop = (wild && rng.chance(50)).then(|| real(rng));
                note(
                    &self.trace,
                    format!("setup_experiment({tolerance:?}, {start:e}, {stop:?})"),
                );
                self.t = start;
                (self.inst.setup_experiment(tolerance, start, stop), false)
            }
            1 => {
                note(&self.trace, "enter_initialization_mode".into());
                let result = self.inst.enter_initialization_mode();
                if result.is_ok() {
                    self.phase = 1;
                }
                (result, false)
            }
            2 => {
                note(&self.trace, "exit_initialization_mode".into());
                let result = self.inst.exit_initialization_mode();
                if result.is_ok() {
                    self.phase = 2;
                }
                (result, false)
            }
            3..=5 => {
                let h = if plausible { 1e-4 } else { rng.pick(STEPS) };
                let tc = match if plausible { 5 } else { rng.below(6) } {
                    0 => real(rng),
                    1 => self.t + 1e-13 * self.t.abs(),
                    _ => self.t,
                };
                let no_prior = rng.chance(50);
                note(&self.trace, format!("do_step({tc:e}, {h:e})"));
                let result = self.inst.do_step(tc, h, no_prior);
                if let Ok(StepResult::Ok | StepResult::Warning) = result {
                    self.tally.ok_steps += 1;
                    self.t = tc + h;
                }
                (result.map(drop), false)
            }
            6 => {
                let (v, known) = vrs.draw(rng, BaseType::Real);
                let mut values = vec![0.0; v.len()];
                note(&self.trace, format!("get_real({v:?})"));
                (self.inst.get_real(&v, &mut values), !known)
            }
            7 | 8 => {
                let (v, known) = vrs.draw(rng, BaseType::Real);
                let values: Vec<f64> = v.iter().map(|_| real(rng)).collect();
                note(&self.trace, format!("set_real({v:?}, {values:?})"));
                (self.inst.set_real(&v, &values), !known)
            }
            9 => {
                let (v, known) = vrs.draw(rng, BaseType::Integer);
                if rng.chance(50) {
                    let mut values = vec![0; v.len()];
                    note(&self.trace, format!("get_integer({v:?})"));
                    (self.inst.get_integer(&v, &mut values), !known)
                } else {
                    let values: Vec<i32> = v.iter().map(|_| rng.pick(INTEGERS)).collect();
                    note(&self.trace, format!("set_integer({v:?}, {values:?})"));
                    (self.inst.set_integer(&v, &values), !known)
                }
            }
            10 => {
                let (v, known) = vrs.draw(rng, BaseType::Boolean);
                if rng.chance(50) {
                    let mut values = vec![false; v.len()];
                    note(&self.trace, format!("get_boolean({v:?})"));
                    (self.inst.get_boolean(&v, &mut values), !known)
                } else {
                    let values: Vec<bool> = v.iter().map(|_| rng.chance(50)).collect();
                    note(&self.trace, format!("set_boolean({v:?}, {values:?})"));
                    (self.inst.set_boolean(&v, &values), !known)
                }
            }
            11 => {
                let (v, known) = vrs.draw(rng, BaseType::String);
                if rng.chance(50) {
                    note(&self.trace, format!("get_string({v:?})"));
                    (self.inst.get_string(&v).map(drop), !known)
                } else {
                    // A printf directive in the value must stay data.
                    let values: Vec<&str> = v.iter().map(|_| "x%s%n\u{e9}").collect();
                    note(&self.trace, format!("set_string({v:?})"));
                    (self.inst.set_string(&v, &values), !known)
                }
            }
            12 => {
                note(&self.trace, "terminate".into());
                (self.inst.terminate(), false)
            }
            13 => {
                note(&self.trace, "reset".into());
                self.t = 0.0;
                self.phase = 0;
                (self.inst.reset(), false)
            }
            _ => (self.state_call(), false),
        };
        match result {
            Ok(()) => assert!(
                !unknown_vr,
                "{}: succeeded with an unknown value reference",
                self.traced()
            ),
            Err(e) => self.failed(&e),
        }
    }

    /// FMU-state calls: get, set, free, serialize, deserialize mutated bytes.
    fn state_call(&mut self) -> Result<(), FmiError> {
        let rng = &mut self.rng;
        let n = self.states.len();
        match rng.below(5) {
            0 if n < 4 => {
                note(&self.trace, "get_fmu_state".into());
                self.inst.get_fmu_state().map(|s| self.states.push(s))
            }
            1 if n > 0 => {
                let i = rng.below(n);
                note(&self.trace, format!("set_fmu_state({i})"));
                self.inst.set_fmu_state(&self.states[i])
            }
            2 if n > 0 => {
                let i = rng.below(n);
                note(&self.trace, format!("free_fmu_state({i})"));
                self.inst.free_fmu_state(self.states.swap_remove(i))
            }
            3 if n > 0 => {
                let i = rng.below(n);
                note(&self.trace, format!("serialize_fmu_state({i})"));
                let bytes = self.inst.serialize_fmu_state(&self.states[i]);
                bytes.map(|b| self.serialized = b)
            }
            _ => {
                let mut bytes = self.serialized.clone();
                let what = match rng.below(4) {
                    0 => "as serialized".to_string(),
                    1 if !bytes.is_empty() => {
                        let at = rng.below(bytes.len());
                        bytes[at] ^= 1 << rng.below(8);
                        format!("bit flip at {at}")
                    }
                    2 => {
                        let at = rng.below(bytes.len() + 1);
                        bytes.truncate(at);
                        format!("truncated to {at}")
                    }
                    _ => {
                        let extra = rng.below(16);
                        bytes.extend((0..extra).map(|_| rng.next() as u8));
                        "extended".to_string()
                    }
                };
                note(
                    &self.trace,
                    format!("deserialize_fmu_state({} bytes, {what})", bytes.len()),
                );
                self.inst.deserialize_fmu_state(&bytes).map(|s| {
                    if self.states.len() < 4 {
                        self.states.push(s);
                    }
                })
            }
        }
    }
}

/// Runs one seeded sequence on a watchdog thread.
fn run_seed(fmu: &Fmu, seed: u64) -> Tally {
    let trace = Arc::new(Mutex::new(String::from("instantiate")));
    let (done, finished) = mpsc::channel();
    let worker = {
        let fmu = fmu.clone();
        let trace = Arc::clone(&trace);
        std::thread::spawn(move || {
            let vrs = Vrs::new(&fmu);
            let mut rng = Rng::new(seed);
            let options = InstanceOptions {
                logging_on: rng.chance(50),
                log_capacity: 8,
                echo: LogEcho::Off,
            };
            let inst = fmu
                .instantiate(&format!("seed-{seed}"), &options)
                .unwrap_or_else(|e| panic!("{e}"));
            let mut sequence = Sequence {
                rng,
                inst,
                vrs: &vrs,
                states: Vec::new(),
                serialized: Vec::new(),
                t: 0.0,
                tally: Tally::default(),
                trace,
                phase: 0,
            };
            for _ in 0..CALLS {
                sequence.call();
            }
            let Sequence {
                inst,
                states,
                tally,
                ..
            } = sequence;
            drop(states);
            drop(inst);
            let _ = done.send(());
            tally
        })
    };
    match finished.recv_timeout(WATCHDOG) {
        Ok(()) => worker
            .join()
            .unwrap_or_else(|_| panic!("seed {seed}: panicked")),
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            let last = trace.lock().unwrap().clone();
            match worker.join() {
                Err(panic) => std::panic::resume_unwind(panic),
                Ok(_) => unreachable!("seed {seed}: worker ended without reporting ({last})"),
            }
        }
        Err(mpsc::RecvTimeoutError::Timeout) => panic!(
            "seed {seed}: no return within {WATCHDOG:?}; last call: {}",
            trace.lock().unwrap()
        ),
    }
}

fn random_sequences(name: &str) {
    let Some(path) = dist(name) else { return };
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut total = Tally::default();
    for seed in 0..SEEDS {
        let tally = run_seed(&fmu, seed);
        total.ok_steps += tally.ok_steps;
        total.errors += tally.errors;
        total.recoveries += tally.recoveries;
    }
    eprintln!(
        "{name}: {} calls, {} successful steps, {} error statuses, {} recoveries",
        SEEDS as usize * CALLS,
        total.ok_steps,
        total.errors,
        total.recoveries
    );
    // The sequences reached stepping, errors and recovery from them: the
    // properties above were exercised, not vacuously true.
    assert!(
        total.ok_steps > 50,
        "{name}: only {} successful steps",
        total.ok_steps
    );
    assert!(total.errors > 100, "{name}: only {} errors", total.errors);
    assert!(
        total.recoveries > 10,
        "{name}: only {} recoveries",
        total.recoveries
    );
}

#[test]
fn flexible_link_survives_random_call_sequences() {
    random_sequences("FlexibleLink.fmu");
}

#[test]
fn fuzzy_tsmc_survives_random_call_sequences() {
    random_sequences("FuzzyTSMC.fmu");
}

/// Runs `body` on a thread; `Err` naming `what` unless it returns within
/// `limit` (a hung thread is left behind; the test fails anyway).
fn within(limit: Duration, what: &str, body: impl FnOnce() + Send + 'static) -> Result<(), String> {
    let (done, finished) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        body();
        let _ = done.send(());
    });
    match finished.recv_timeout(limit) {
        Ok(()) => {
            worker.join().unwrap();
            Ok(())
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
            Err(panic) => std::panic::resume_unwind(panic),
            Ok(()) => Ok(()),
        },
        Err(mpsc::RecvTimeoutError::Timeout) => Err(format!("{what}: no return within {limit:?}")),
    }
}

/// A step whose length (or the internal substep) makes the work unbounded
/// must be refused or bounded, not run for hours: DoStep(0, h) for huge
/// and infinite h, with and without a declared stop time, and a step after
/// setting a vanishing max_substep (FlexibleLink) must return within 5 s.
#[test]
fn huge_steps_return() {
    let mut hangs = Vec::new();
    for name in ["FlexibleLink.fmu", "FuzzyTSMC.fmu"] {
        let Some(path) = dist(name) else { continue };
        let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{e}"));
        let max_substep = fmu.variable("max_substep").map(|v| v.value_reference);
        let mut cases: Vec<(f64, Option<f64>, Option<f64>)> = Vec::new();
        for h in [1e300, f64::INFINITY, 1e7] {
            cases.push((h, None, None));
            cases.push((h, Some(10.0), None));
        }
        if max_substep.is_some() {
            cases.push((1e-4, None, Some(1e-300)));
        }
        for (h, stop, substep) in cases {
            let what = format!("{name}: DoStep(0, {h:e}), stop {stop:?}, max_substep {substep:?}");
            let fmu = fmu.clone();
            let outcome = within(Duration::from_secs(5), &what.clone(), move || {
                let mut inst = fmu
                    .instantiate(
                        "huge",
                        &InstanceOptions {
                            echo: LogEcho::Off,
                            ..InstanceOptions::default()
                        },
                    )
                    .unwrap();
                if let (Some(vr), Some(value)) = (max_substep, substep) {
                    if inst.set_real(&[vr], &[value]).is_err() {
                        return; // refused: nothing to step
                    }
                }
                inst.setup_experiment(None, 0.0, stop).unwrap();
                inst.enter_initialization_mode().unwrap();
                if inst.exit_initialization_mode().is_err() {
                    return;
                }
                if let Err(e) = inst.do_step(0.0, h, true) {
                    assert!(
                        matches!(
                            e.status(),
                            Some(Status::Known(
                                fmi2Status::fmi2Error | fmi2Status::fmi2Discard
                            ))
                        ),
                        "{what}: {e}"
                    );
                }
            });
            hangs.extend(outcome.err());
        }
    }
    assert!(hangs.is_empty(), "{}", hangs.join("\n"));
}

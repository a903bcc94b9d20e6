//! The sweep's worker threads: each opens the FMU pair once and takes the next run from an
//! atomic work index until none is left, and reports how long it was busy and how much of
//! that it spent on a CPU and waiting for one ([`WorkerTiming`]).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::api::sweep_row;
use crate::master::{FmuPair, MasterError};
use crate::scenario::Scenario;

use super::grid::Variation;
use super::summary::SummaryRow;

/// What one worker thread of a sweep did, from the sweep's start to its end (its pair of FMUs
/// opened, its runs, the pair freed and its folders removed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkerTiming {
    /// The runs it took from the work index.
    pub runs: usize,
    /// Wall time from the sweep's start to the worker's end. The sweep's `elapsed` minus this
    /// is the time the worker had no work while another finished its last run.
    pub busy: Duration,
    /// The kernel's account of the thread (`/proc/thread-self/schedstat`: time on a CPU and
    /// time runnable but waiting for one, in that order), `None` where the kernel has none.
    /// `busy - on_cpu - waiting` is the time the thread was blocked (files, locks).
    pub schedstat: Option<ThreadSchedule>,
}

/// A thread's time on a CPU and runnable but waiting for one, since it started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreadSchedule {
    /// Time running on a CPU.
    pub on_cpu: Duration,
    /// Time runnable but waiting for a CPU (other processes had them).
    pub waiting: Duration,
}

impl ThreadSchedule {
    /// The calling thread's account: the first two numbers of `/proc/thread-self/schedstat`
    /// (nanoseconds on a CPU, nanoseconds waiting on a run queue).
    fn of_this_thread() -> Option<Self> {
        let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
        let mut numbers = text.split_whitespace().map(str::parse::<u64>);
        let on_cpu = numbers.next()?.ok()?;
        let waiting = numbers.next()?.ok()?;
        Some(Self {
            on_cpu: Duration::from_nanos(on_cpu),
            waiting: Duration::from_nanos(waiting),
        })
    }
}

/// The rows of a sweep, in run order, and how long it took.
#[derive(Debug)]
pub struct SweepOutcome {
    /// One row per variation, in the variations' order, completed or failed.
    pub rows: Vec<SummaryRow>,
    /// The worker threads the runs were spread over.
    pub threads: usize,
    /// Wall time from the first archive opened to the last run finished.
    pub elapsed: Duration,
    /// Each worker's runs and times, in the order the workers were started.
    pub workers: Vec<WorkerTiming>,
}

impl SweepOutcome {
    /// Completed and failed runs per second of wall time.
    pub fn runs_per_second(&self) -> f64 {
        self.rows.len() as f64 / self.elapsed.as_secs_f64()
    }
}

/// One worker: open the pair, then run variations until the index passes the end.
fn work(
    base: &Scenario,
    variations: &[Variation],
    next: &AtomicUsize,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<SummaryRow>, MasterError> {
    let pair = FmuPair::open(base)?;
    let mut rows = Vec::new();
    loop {
        let index = next.fetch_add(1, Ordering::Relaxed);
        let Some(variation) = variations.get(index) else {
            return Ok(rows);
        };
        rows.push(sweep_row(&pair, base, index, variation));
        done();
    }
}

/// Runs every variation of `base` on `threads` worker threads (at least one, and no more than
/// there are variations: each worker opens its own pair of FMUs), calling `done` after each
/// run. A run that fails becomes a row with its error; failing to open the archives, or to
/// start a worker, fails the sweep.
pub fn run_sweep(
    base: &Scenario,
    variations: &[Variation],
    threads: usize,
    done: &(dyn Fn() + Sync),
) -> Result<SweepOutcome, MasterError> {
    let threads = threads.clamp(1, variations.len().max(1));
    let next = AtomicUsize::new(0);
    let collected = Mutex::new(Vec::with_capacity(variations.len()));
    let started = Instant::now();
    let finished: Vec<Result<WorkerTiming, MasterError>> = std::thread::scope(|scope| {
        // A worker that cannot be started fails the sweep with that error, once the workers
        // that did start have taken every run.
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                std::thread::Builder::new().spawn_scoped(scope, || {
                    let rows = work(base, variations, &next, done)?;
                    let timing = WorkerTiming {
                        runs: rows.len(),
                        busy: started.elapsed(),
                        schedstat: ThreadSchedule::of_this_thread(),
                    };
                    if let Ok(mut all) = collected.lock() {
                        all.extend(rows);
                    }
                    Ok::<WorkerTiming, MasterError>(timing)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|spawned| match spawned {
                Ok(handle) => match handle.join() {
                    Ok(result) => result,
                    Err(panic) => std::panic::resume_unwind(panic),
                },
                Err(error) => Err(MasterError::WorkerThread(error)),
            })
            .collect()
    });
    let elapsed = started.elapsed();
    let workers = finished.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut rows = collected
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    rows.sort_by_key(|r| r.index);
    Ok(SweepOutcome {
        rows,
        threads,
        elapsed,
        workers,
    })
}

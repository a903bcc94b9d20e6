//! The sweep's worker threads: each opens the FMU pair once and takes the next run from an
//! atomic work index until none is left.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::api::sweep_row;
use crate::master::{FmuPair, MasterError};
use crate::scenario::Scenario;

use super::grid::Variation;
use super::summary::SummaryRow;

/// The rows of a sweep, in run order, and how long it took.
#[derive(Debug)]
pub struct SweepOutcome {
    /// One row per variation, in the variations' order, completed or failed.
    pub rows: Vec<SummaryRow>,
    /// The worker threads the runs were spread over.
    pub threads: usize,
    /// Wall time from the first archive opened to the last run finished.
    pub elapsed: Duration,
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

/// Runs every variation of `base` on `threads` worker threads (at least one), calling `done`
/// after each run. A run that fails becomes a row with its error; failing to open the archives
/// fails the sweep.
pub fn run_sweep(
    base: &Scenario,
    variations: &[Variation],
    threads: usize,
    done: &(dyn Fn() + Sync),
) -> Result<SweepOutcome, MasterError> {
    let threads = threads.max(1);
    let next = AtomicUsize::new(0);
    let collected = Mutex::new(Vec::with_capacity(variations.len()));
    let started = Instant::now();
    let failures: Vec<MasterError> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let rows = work(base, variations, &next, done)?;
                    if let Ok(mut all) = collected.lock() {
                        all.extend(rows);
                    }
                    Ok::<(), MasterError>(())
                })
            })
            .collect();
        handles
            .into_iter()
            .filter_map(|h| match h.join() {
                Ok(result) => result.err(),
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    });
    let elapsed = started.elapsed();
    if let Some(error) = failures.into_iter().next() {
        return Err(error);
    }
    let mut rows = collected
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    rows.sort_by_key(|r| r.index);
    Ok(SweepOutcome {
        rows,
        threads,
        elapsed,
    })
}

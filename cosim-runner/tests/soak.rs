//! Soak: 10 000 instantiate, initialize, step, get, terminate and free cycles of both FMUs of
//! the project (`dist/*.fmu`) in one process, through the C ABI. After the first 100 cycles
//! (allocator warm-up) the resident memory stays within 1 MB: nothing is kept per instance.

mod common;

use cosim_runner::import::{Causality, Fmu, InstanceOptions, LogEcho};

use common::dist;

const CYCLES: usize = 10_000;
const WARM_UP: usize = 100;
/// Allowed growth of the resident memory after the warm-up [bytes].
const FLAT: i64 = 1024 * 1024;

/// Resident memory of this process [bytes] (procfs's `self/statm`, second field, in pages).
fn resident() -> i64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("statm");
    let pages: i64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .expect("resident pages");
    // SAFETY: sysconf has no preconditions.
    pages * unsafe { libc::sysconf(libc::_SC_PAGESIZE) }
}

/// One cycle on `fmu`: instantiate, set up, initialize, one step, read the outputs,
/// terminate, free (on drop).
fn cycle(fmu: &Fmu, outputs: &[u32], values: &mut [f64]) {
    let options = InstanceOptions {
        echo: LogEcho::Warnings,
        ..InstanceOptions::default()
    };
    let mut instance = fmu.instantiate("soak", &options).expect("instantiated");
    instance.setup_experiment(None, 0.0, None).expect("set up");
    instance.enter_initialization_mode().expect("initializing");
    instance.exit_initialization_mode().expect("initialized");
    instance.do_step(0.0, 1e-4, true).expect("a step");
    instance.get_real(outputs, values).expect("outputs");
    assert!(values.iter().all(|v| v.is_finite()));
    instance.terminate().expect("terminated");
}

#[test]
fn ten_thousand_cycles_of_both_fmus_keep_memory_flat() {
    let fmus: Vec<(Fmu, Vec<u32>)> = ["FlexibleLink.fmu", "FuzzyTSMC.fmu"]
        .iter()
        .map(|file| {
            let fmu = Fmu::open(dist(file)).unwrap_or_else(|e| panic!("{e}"));
            let outputs = fmu
                .model_description()
                .model_variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .map(|v| v.value_reference)
                .collect();
            (fmu, outputs)
        })
        .collect();
    let mut values = vec![0.0; 64];
    let mut after_warm_up = 0;
    let mut highest = 0;
    for k in 0..CYCLES {
        for (fmu, outputs) in &fmus {
            cycle(fmu, outputs, &mut values[..outputs.len()]);
        }
        if k + 1 == WARM_UP {
            after_warm_up = resident();
        } else if k + 1 > WARM_UP && (k + 1) % 500 == 0 {
            highest = highest.max(resident());
        }
    }
    highest = highest.max(resident());
    assert!(
        highest - after_warm_up <= FLAT,
        "resident memory grew by {} kB after {WARM_UP} cycles ({} kB then)",
        (highest - after_warm_up) / 1024,
        after_warm_up / 1024
    );
}

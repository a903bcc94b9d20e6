//! A short sweep (8 runs of 0.5 s on 2 threads) writes one row per run, in order, with the
//! variation's parameters, and each row's figures equal a run of the same scenario alone
//! through the master.

mod common;

use cosim_runner::master;
use cosim_runner::scenario::{builtin, Scenario};
use cosim_runner::sweep::{run_sweep, write_summary, SummaryRow, VariationSet};

use common::dist;

fn base() -> Scenario {
    let mut s = builtin::find(builtin::DEFAULT_SCENARIO).expect("the default scenario");
    s.plant.fmu = Some(dist("FlexibleLink.fmu"));
    s.controller.fmu = Some(dist("FuzzyTSMC.fmu"));
    s.stop = 0.5;
    s
}

#[test]
fn sweep_rows_match_single_runs() {
    let base = base();
    let set = VariationSet::Grid {
        payload: vec![0.0, 0.0167],
        length: vec![0.22, 0.242],
        d0: vec![1e-3, 5e-3],
        stiffness: vec![2.69],
        damping: vec![0.0],
    };
    let variations = set.variations();
    let counted = std::sync::atomic::AtomicUsize::new(0);
    let done = || {
        counted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let outcome = run_sweep(&base, &variations, 2, &done).expect("the sweep runs");
    assert_eq!(outcome.rows.len(), 8);
    assert_eq!(counted.into_inner(), 8);
    // Each worker's account: its runs add up to the sweep's, it was busy for no longer than
    // the sweep, and its time on a CPU and waiting for one fit in that.
    assert_eq!(outcome.workers.len(), 2);
    assert_eq!(outcome.workers.iter().map(|w| w.runs).sum::<usize>(), 8);
    for w in &outcome.workers {
        assert!(w.busy <= outcome.elapsed, "{w:?} in {:?}", outcome.elapsed);
        let schedule = w
            .schedstat
            .expect("Linux keeps /proc/thread-self/schedstat");
        assert!(schedule.on_cpu > std::time::Duration::ZERO, "{w:?}");
        // The kernel's clock and the wall clock differ by a scheduler tick at most.
        let tick = std::time::Duration::from_millis(10);
        assert!(schedule.on_cpu + schedule.waiting <= w.busy + tick, "{w:?}");
    }
    for (k, (row, v)) in outcome.rows.iter().zip(&variations).enumerate() {
        assert_eq!(row.index, k);
        assert_eq!(
            (row.payload, row.length, row.d0),
            (v.payload, v.length, v.d0)
        );
        assert_eq!(row.error, None);
        let alone = v.apply(&base, k);
        assert_eq!(
            alone.plant.parameters["L"].to_string(),
            v.length.to_string()
        );
        let output = master::run(&alone, &mut |_, _| {}).expect("the run alone");
        let expected = SummaryRow::of_run(k, v, &output);
        assert_eq!(row, &expected, "run {k} in the sweep vs alone");
        assert_eq!(row.steps, 5000);
    }
    assert_ne!(
        outcome.rows[0].reaching_time_bound, outcome.rows[2].reaching_time_bound,
        "the link length reaches the plant"
    );
    assert_ne!(
        outcome.rows[0].reaching_time, outcome.rows[4].reaching_time,
        "the payload reaches the plant"
    );
    let dir = tempfile::tempdir().expect("a temporary folder");
    write_summary(dir.path(), "sweep", &outcome.rows).expect("the summary is written");
    let csv = std::fs::read_to_string(dir.path().join("sweep.csv")).expect("sweep.csv");
    assert_eq!(csv.lines().count(), 9, "a header and one line per run");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("sweep.json")).expect("sweep.json"),
    )
    .expect("valid JSON");
    assert_eq!(json.as_array().map(Vec::len), Some(8));
    assert_eq!(json[3]["d0"], 5e-3);
    let html = std::fs::read_to_string(dir.path().join("sweep.html")).expect("sweep.html");
    let map = html
        .split("data-plot=\"pass-fail-map\"")
        .nth(1)
        .and_then(|rest| rest.split("</svg>").next())
        .expect("the pass/fail map");
    assert_eq!(
        map.matches("<circle").count(),
        8 + 2,
        "a dot per run, two legend dots"
    );
    // The runs end before the settle time, so their error is not finite and the error plots
    // say why they are left out.
    for parameter in ["payload", "length", "d0"] {
        assert!(
            html.contains(&format!("data-plot=\"error-vs-{parameter}\""))
                || html.contains("no finite values to plot"),
            "the error against {parameter}"
        );
    }
    assert!(html.contains("href=\"sweep.csv\""));
}

//! Cost of one controller DoStep (one sample of the sampled-data law) with the fuzzy scheduler
//! on and off. Run: `cargo bench -p fmu-controller --bench do_step`.
//!
//! The model is created exactly as `fmi2Instantiate` creates it (the table's start values) and
//! driven through the `Model` trait that the exported `fmi2DoStep` dispatches to; the measured
//! hub angle changes every sample so the scheduler sees a new input each time.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fmi2_export::instance::fresh_model;
use fuzzy_tsmc::variables::vr;

fn controller_do_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("controller_do_step");
    for fuzzy in [true, false] {
        let mut controller =
            fresh_model(&fuzzy_tsmc::DEFINITION).expect("the table's start values are accepted");
        assert!(controller.set_boolean(vr::FUZZY, fuzzy));
        assert!(controller.set_real(vr::THETA, 0.01));
        controller
            .initialize(0.0)
            .expect("default parameters are valid");
        let h = 1e-4;
        let mut k = 0u64;
        let label = if fuzzy { "fuzzy" } else { "fixed" };
        group.bench_with_input(BenchmarkId::from_parameter(label), &fuzzy, |b, _| {
            b.iter(|| {
                let t = k as f64 * h;
                assert!(controller.set_real(vr::THETA, 0.01 * (-(t * 20.0)).exp()));
                assert!(controller.set_real(vr::W_TIP, 5e-5 * (280.0 * t).sin()));
                controller
                    .do_step(black_box(t), black_box(h))
                    .expect("a sample succeeds");
                k += 1;
            })
        });
    }
    group.finish();
}

criterion_group!(benches, controller_do_step);
criterion_main!(benches);

//! Cost of one 1 ms communication step of the FlexibleLink plant at N = 1, 2, 4 with the
//! default integration settings (README "Performance"). Run: `cargo bench -p fmu-plant`.
//!
//! The model is created exactly as `fmi2Instantiate` creates it (the table's start values),
//! then driven through the `Model` trait that the exported `fmi2DoStep` dispatches to.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use flexible_link::variables::vr;
use fmi2_export::instance::fresh_model;

fn plant_do_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("plant_do_step_1ms");
    for n_modes in [1, 2, 4] {
        let mut plant =
            fresh_model(&flexible_link::DEFINITION).expect("the table's start values are accepted");
        assert!(plant.set_integer(vr::N_MODES, n_modes));
        assert!(plant.set_real(vr::Q_START_1, 1e-4));
        assert!(plant.set_real(vr::U, 1e-3));
        plant.initialize(0.0).expect("default parameters are valid");
        let mut t = 0.0;
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("N={n_modes}")),
            &n_modes,
            |b, _| {
                b.iter(|| {
                    plant
                        .do_step(black_box(t), black_box(1e-3))
                        .expect("a 1 ms step succeeds");
                    t += 1e-3;
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, plant_do_step);
criterion_main!(benches);

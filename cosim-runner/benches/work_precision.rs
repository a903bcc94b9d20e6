//! Work-precision of the plant integrator on the bump scenario, open loop: the hub torque is
//! the one the default closed loop (N = 1, defaults, h = 1e-4 s) applied, recorded per
//! communication step and held over it, plus the built-in disturbance (docs/model.md, section
//! 'Disturbance') evaluated at every stage, exactly as the plant FMU sees it. For N = 1, 2, 4
//! and RK4/RK6 at several substeps,
//! the error of `theta` and `w_tip` at 10 s against RK6 with 30 substeps per step, relative
//! to the largest magnitude of each over the run (`theta(10 s)` itself is near 0), versus
//! right-hand-side evaluations; writes the curves as an SVG plot and one JSON line per
//! point on stdout.
//!
//! Run: `cargo bench -p cosim-runner --bench work_precision -- OUT.svg`.

use std::process::ExitCode;

use cosim_runner::native::{run_native, NativeSetup};
use flexlink_model::disturbance::DisturbanceProfile;
use flexlink_model::integrator::{advance, IntegratorSettings, Method};
use flexlink_model::{ArmModel, ArmParameters, ArmState};
use plotters::prelude::*;

const H: f64 = 1e-4;
const STOP: f64 = 10.0;

/// One point of the curves.
struct Point {
    n_modes: usize,
    method: Method,
    substeps: u32,
    evaluations: u64,
    theta_error: f64,
    w_tip_error: f64,
}

/// `(theta, w_tip)` at `STOP`, their largest magnitudes over the run and the right-hand-side
/// evaluations of the open-loop run.
fn open_loop(
    arm: &ArmModel,
    torque: &[f64],
    settings: &IntegratorSettings,
) -> ([f64; 2], [f64; 2], u64) {
    let profile = DisturbanceProfile::default();
    let mut x = ArmState {
        theta: 0.01,
        ..ArmState::default()
    };
    let mut evaluations = 0;
    let mut scale = [0.0_f64; 2];
    for (k, &u) in torque.iter().enumerate() {
        let tc = k as f64 * H;
        let applied = |t: f64| u + profile.torque(t);
        evaluations += advance(arm, &mut x, tc, H, &applied, settings);
        scale[0] = scale[0].max(x.theta.abs());
        scale[1] = scale[1].max(arm.tip_deflection(&x.q).abs());
    }
    ([x.theta, arm.tip_deflection(&x.q)], scale, evaluations)
}

fn plot(file: &str, points: &[Point]) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(file, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let floor = 1e-16;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Plant integrator work-precision (bump, open loop, 10 s)",
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((1e5f64..1e7f64).log_scale(), (floor..1e-2f64).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("right-hand-side evaluations over 10 s")
        .y_desc("max(|theta err|/max|theta|, |w_tip err|/max|w_tip|) at 10 s")
        .draw()?;
    let colours = [RED, BLUE, GREEN, MAGENTA, CYAN, BLACK];
    let mut c = 0;
    for n_modes in [1, 2, 4] {
        for method in [Method::Rk4, Method::Rk6] {
            let colour = colours[c % colours.len()];
            c += 1;
            let series: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.n_modes == n_modes && p.method == method)
                .map(|p| {
                    (
                        p.evaluations as f64,
                        p.theta_error.max(p.w_tip_error).max(floor),
                    )
                })
                .collect();
            chart
                .draw_series(LineSeries::new(series.clone(), colour.stroke_width(2)))?
                .label(format!("{method:?}, N = {n_modes}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            chart.draw_series(
                series
                    .into_iter()
                    .map(|p| Circle::new(p, 3, colour.filled())),
            )?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() -> ExitCode {
    let Some(file) = std::env::args().skip(1).find(|a| a.ends_with(".svg")) else {
        eprintln!("work_precision: usage: work_precision OUT.svg");
        return ExitCode::from(2);
    };
    let steps = (STOP / H).round() as u64;
    let mut torque = Vec::with_capacity(steps as usize);
    let recorded = run_native(&NativeSetup::default(), H, steps, |k, _, out| {
        if k < steps {
            torque.push(out.u + 0.0);
        }
    });
    if let Err(error) = recorded {
        eprintln!("work_precision: {error}");
        return ExitCode::from(1);
    }
    let mut points = Vec::new();
    for n_modes in [1, 2, 4] {
        let Ok(arm) = ArmModel::new(&ArmParameters {
            n_modes,
            ..ArmParameters::default()
        }) else {
            eprintln!("work_precision: invalid arm for N = {n_modes}");
            return ExitCode::from(1);
        };
        let reference_settings = IntegratorSettings {
            method: Method::Rk6,
            max_substep: H / 30.0,
        };
        let (reference, scale, _) = open_loop(&arm, &torque, &reference_settings);
        for method in [Method::Rk4, Method::Rk6] {
            for substeps in [1, 2, 3, 5, 10] {
                let settings = IntegratorSettings {
                    method,
                    max_substep: H / f64::from(substeps),
                };
                let (end, _, evaluations) = open_loop(&arm, &torque, &settings);
                let p = Point {
                    n_modes,
                    method,
                    substeps,
                    evaluations,
                    theta_error: (end[0] - reference[0]).abs() / scale[0],
                    w_tip_error: (end[1] - reference[1]).abs() / scale[1],
                };
                println!(
                    "{{\"n_modes\": {}, \"method\": \"{:?}\", \"substeps\": {}, \
                     \"evaluations\": {}, \"theta_error\": {:e}, \"w_tip_error\": {:e}, \
                     \"default\": {}}}",
                    p.n_modes,
                    p.method,
                    p.substeps,
                    p.evaluations,
                    p.theta_error,
                    p.w_tip_error,
                    settings == IntegratorSettings::for_modes(p.n_modes)
                );
                points.push(p);
            }
        }
    }
    if let Err(error) = plot(&file, &points) {
        eprintln!("work_precision: {file}: {error}");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

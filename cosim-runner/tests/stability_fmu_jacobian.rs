//! The stability analysis on the plant FMU's own Jacobian (issue 17, part 5): the importer's
//! `fmi2GetDirectionalDerivative`, the plant's continuous Jacobian from it against the runner's
//! central differences, the sampled-data loop built on it against the default analysis, and
//! `cosim-runner stability --jacobian fmu` (docs/verification.md, section 'Sampled-data
//! stability').

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use nalgebra::DMatrix;

use cosim_runner::import::{FmiError, Fmu, InstanceOptions};
use cosim_runner::native::NativeSetup;
use cosim_runner::scenario::{builtin, ParameterValue, Scenario};
use cosim_runner::stability::plant_jacobian::{
    checked_from_fmu, from_central_differences, from_fmu, rest_torque, PlantJacobianError,
    CROSS_CHECK_TOLERANCE,
};
use cosim_runner::stability::setup::native_setup;
use cosim_runner::stability::{analyse, analyse_with_plant, jacobian, jacobian_with_plant};

use common::{cosim_runner, dist};

/// A collocated (unstable at rest, the elastic instability) and a tip-rate (stable) scenario.
const SCENARIOS: [&str; 2] = ["bump-disturbance-fuzzy", "tip-rate-bump-disturbance-fuzzy"];

/// The built-in `name` with `n_modes = n` for the plant and the controller's nominal model and
/// the plant parameters `extra`.
fn scenario(name: &str, n: usize, extra: &[(&str, f64)]) -> Scenario {
    let mut scenario = builtin::find(name).unwrap();
    let modes = ParameterValue::Number(n as f64);
    scenario.plant.parameters.insert("n_modes".into(), modes);
    scenario
        .controller
        .parameters
        .insert("nominal.n_modes".into(), modes);
    for &(parameter, value) in extra {
        scenario
            .plant
            .parameters
            .insert(parameter.into(), ParameterValue::Number(value));
    }
    scenario
}

fn setup(scenario: &Scenario) -> NativeSetup {
    native_setup(scenario).unwrap()
}

fn plant_fmu() -> Fmu {
    Fmu::open(dist("FlexibleLink.fmu")).unwrap()
}

/// `max_i max_j |X_ij - Y_ij| / max_j |X_ij|` over the rows `rows` of `x`.
fn row_relative_difference(
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    rows: std::ops::Range<usize>,
) -> f64 {
    rows.map(|i| {
        let scale = x.row(i).amax();
        let difference = (x.row(i) - y.row(i)).amax();
        if difference == 0.0 {
            0.0
        } else {
            difference / scale
        }
    })
    .fold(0.0, f64::max)
}

#[test]
fn the_fmus_plant_jacobian_equals_the_runners_central_differences_for_one_to_four_modes() {
    let fmu = plant_fmu();
    for name in SCENARIOS {
        for n in 1..=4 {
            for extra in [&[][..], &[("beta_s", 1e-3), ("m_p", 0.0167)][..]] {
                let scenario = scenario(name, n, extra);
                let setup = setup(&scenario);
                assert_eq!(
                    rest_torque(&setup).unwrap(),
                    0.0,
                    "{name}: the rest point is at rest"
                );
                let fmus = from_fmu(&fmu, &scenario.plant.parameters, &setup).unwrap();
                let runners = from_central_differences(&setup).unwrap();
                let nx = 2 + 2 * n;
                assert_eq!(fmus.a.shape(), (nx, nx));
                // Not trivially zero: d theta'/d theta_dot = 1, the first mode's stiffness
                // d qd_1'/d q_1 < 0, the torque's d theta_dot'/d u = 1/m_eff > 0.
                assert_eq!(fmus.a[(0, 1)], 1.0);
                assert!(fmus.a[(2 + n, 2)] < -1e3, "{}", fmus.a[(2 + n, 2)]);
                assert!(fmus.b[1] > 0.0);
                let difference = fmus.relative_difference(&runners);
                println!("{name}, N = {n}, {extra:?}: plant Jacobians differ by {difference:.1e}");
                assert!(
                    difference < 1e-9,
                    "{name}, N = {n}, {extra:?}: {difference:e} of a row's scale"
                );
            }
        }
    }
}

#[test]
fn a_plant_fmu_at_other_parameters_fails_the_cross_check() {
    // The FMU at a 0.1 % stiffer beam than the native setup: its Jacobian is still exact, but
    // not the runner's plant, and the cross-check says so.
    let fmu = plant_fmu();
    let scenario = scenario(SCENARIOS[1], 2, &[]);
    let setup = setup(&scenario);
    let mut stiffer = scenario.plant.parameters.clone();
    stiffer.insert("EI".into(), ParameterValue::Number(setup.arm.ei * 1.001));
    let fmus = from_fmu(&fmu, &stiffer, &setup).unwrap();
    let difference = fmus.relative_difference(&from_central_differences(&setup).unwrap());
    assert!(difference > 1e-4, "{difference:e}");
    match checked_from_fmu(&fmu, &stiffer, &setup) {
        Err(PlantJacobianError::Disagrees {
            difference: reported,
            tolerance,
        }) => {
            assert_eq!(reported, difference);
            assert_eq!(tolerance, CROSS_CHECK_TOLERANCE);
        }
        other => panic!("expected a disagreement, got {other:?}"),
    }
    let checked = checked_from_fmu(&fmu, &scenario.plant.parameters, &setup).unwrap();
    assert!(checked.relative_difference < CROSS_CHECK_TOLERANCE);
}

#[test]
fn the_loop_on_the_fmus_jacobian_has_the_eigenvalues_of_the_default_analysis() {
    let fmu = plant_fmu();
    let mut verdicts = Vec::new();
    for name in SCENARIOS {
        for n in 1..=4 {
            let scenario = scenario(name, n, &[]);
            let setup = setup(&scenario);
            let h = scenario.step;
            let plant = from_fmu(&fmu, &scenario.plant.parameters, &setup).unwrap();
            // The one-step maps: the plant's rows (RK6 on the nonlinear plant against the
            // exact discretisation of the FMU's linearisation) and the controller's.
            let nx = 2 + 2 * n;
            let default_map = jacobian(&setup, h, 0.0).unwrap();
            let fmu_map = jacobian_with_plant(&setup, h, 0.0, &plant).unwrap();
            let plant_rows = row_relative_difference(&default_map, &fmu_map, 0..nx);
            let controller_rows =
                row_relative_difference(&default_map, &fmu_map, nx..default_map.nrows());
            assert!(
                plant_rows < 1e-8,
                "{name}, N = {n}: plant rows {plant_rows:e}"
            );
            assert!(
                controller_rows < 1e-8,
                "{name}, N = {n}: controller rows {controller_rows:e}"
            );
            let native = analyse(&setup, h).unwrap();
            let on_fmu = analyse_with_plant(&setup, h, &plant).unwrap();
            assert_eq!(native.stable, on_fmu.stable, "{name}, N = {n}");
            let radius = (native.spectral_radius - on_fmu.spectral_radius).abs();
            assert!(radius < 1e-9, "{name}, N = {n}: spectral radius {radius:e}");
            assert_eq!(native.modes.len(), on_fmu.modes.len());
            for mode in &native.modes {
                let nearest = on_fmu
                    .modes
                    .iter()
                    .map(|other| (mode.re - other.re).hypot(mode.im - other.im))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    nearest < 1e-8,
                    "{name}, N = {n}: {mode:?} is {nearest:e} from the nearest"
                );
            }
            let eigenvalues = native
                .modes
                .iter()
                .map(|mode| {
                    on_fmu
                        .modes
                        .iter()
                        .map(|other| (mode.re - other.re).hypot(mode.im - other.im))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max);
            println!(
                "{name}, N = {n}, h = {h:e} s: one-step map rows differ by {plant_rows:.1e} \
                 (plant) and {controller_rows:.1e} (controller), eigenvalues by {eigenvalues:.1e}, \
                 spectral radius by {radius:.1e}; stable: {}",
                native.stable
            );
            verdicts.push(native.stable);
        }
    }
    // Both verdicts occur, so the agreement of the verdicts means something.
    assert!(
        verdicts.contains(&true) && verdicts.contains(&false),
        "{verdicts:?}"
    );
}

#[test]
fn the_importers_directional_derivative_checks_its_arguments_and_the_capability() {
    let fmu = plant_fmu();
    let vr = |name: &str| fmu.variable(name).unwrap().value_reference;
    let mut plant = fmu
        .instantiate("plant", &InstanceOptions::default())
        .unwrap();
    plant.setup_experiment(None, 0.0, None).unwrap();
    plant.enter_initialization_mode().unwrap();
    plant.exit_initialization_mode().unwrap();
    let unknowns = [vr("der(theta)"), vr("der(theta_dot)")];
    let knowns = [vr("theta_dot"), vr("u")];
    let mut sensitivity = [0.0; 2];
    // A seed shorter than the knowns and a sensitivity shorter than the unknowns are refused
    // before the FMU is called, and leave the instance usable.
    for (seed, length) in [(&[1.0][..], 2), (&[1.0, 0.0][..], 1)] {
        let error = plant
            .get_directional_derivative(&unknowns, &knowns, seed, &mut sensitivity[..length])
            .unwrap_err();
        assert!(
            matches!(
                error,
                FmiError::Refused {
                    function: "fmi2GetDirectionalDerivative",
                    ..
                }
            ),
            "{error}"
        );
        assert!(!plant.is_errored());
    }
    plant
        .get_directional_derivative(&unknowns, &knowns, &[1.0, 0.0], &mut sensitivity)
        .unwrap();
    assert_eq!(sensitivity[0], 1.0, "d theta' / d theta_dot");
    plant
        .get_directional_derivative(&unknowns, &knowns, &[0.0, 1.0], &mut sensitivity)
        .unwrap();
    assert_eq!(sensitivity[0], 0.0, "d theta' / d u");
    assert!(sensitivity[1] > 0.0, "d theta_dot' / d u = 1 / m_eff");
    // An unknown value reference is the FMU's error, reported as such.
    let error = plant
        .get_directional_derivative(&[999_999], &knowns, &[1.0, 0.0], &mut sensitivity[..1])
        .unwrap_err();
    assert!(matches!(error, FmiError::Status { .. }), "{error}");

    // The controller does not declare providesDirectionalDerivative: refused without a call.
    let controller_fmu = Fmu::open(dist("FuzzyTSMC.fmu")).unwrap();
    let mut controller = controller_fmu
        .instantiate("controller", &InstanceOptions::default())
        .unwrap();
    let error = controller
        .get_directional_derivative(&[0], &[0], &[1.0], &mut [0.0])
        .unwrap_err();
    assert!(
        error.to_string().contains("providesDirectionalDerivative"),
        "{error}"
    );
    assert!(!controller.is_errored());
}

/// `cosim-runner stability ARGS --config FILE` with `scenario`'s plant FMU set to `plant`.
fn stability_cli(scenario: &Scenario, plant: &str, args: &[&str]) -> (String, String, Option<i32>) {
    let mut scenario = scenario.clone();
    scenario.plant.fmu = Some(dist(plant));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("scenario.json");
    std::fs::write(&file, serde_json::to_string(&scenario).unwrap()).unwrap();
    let mut all = vec!["stability", "--config", file.to_str().unwrap()];
    all.extend_from_slice(args);
    cosim_runner(&all)
}

/// The spectral radius of the first line of `stability`'s text output.
fn spectral_radius(stdout: &str) -> f64 {
    let after = stdout.split("spectral radius ").nth(1).unwrap();
    after.split(',').next().unwrap().parse().unwrap()
}

#[test]
fn cli_stability_takes_the_plants_jacobian_from_the_fmu_on_request() {
    let stable = scenario(SCENARIOS[1], 1, &[]);
    let (native, _, code) = stability_cli(&stable, "FlexibleLink.fmu", &[]);
    assert_eq!(code, Some(0));
    assert!(!native.contains("plant Jacobian"), "{native}");
    let (on_fmu, stderr, code) = stability_cli(&stable, "FlexibleLink.fmu", &["--jacobian", "fmu"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        on_fmu.contains("plant Jacobian: fmi2GetDirectionalDerivative of")
            && on_fmu.contains("FlexibleLink.fmu, within"),
        "{on_fmu}"
    );
    let (a, b) = (spectral_radius(&native), spectral_radius(&on_fmu));
    assert!(a < 1.0 && (a - b).abs() < 1e-9, "{a} {b}");
    assert_eq!(native.lines().count() + 1, on_fmu.lines().count());

    let (json, _, code) = stability_cli(
        &stable,
        "FlexibleLink.fmu",
        &["--jacobian", "fmu", "--json"],
    );
    assert_eq!(code, Some(0));
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    let check = &value["plant_jacobian"];
    assert_eq!(check["source"], "fmi2GetDirectionalDerivative");
    assert!(check["relative_difference"].as_f64().unwrap() < CROSS_CHECK_TOLERANCE);
    assert_eq!(value["stable"], true);
    let (json, _, _) = stability_cli(&stable, "FlexibleLink.fmu", &["--json"]);
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(value.get("plant_jacobian").is_none());

    // The unstable collocated loop stays unstable on the FMU's Jacobian (exit 1), a plant
    // without state derivatives is refused (exit 1, naming the state), a bad choice is a usage
    // error (exit 2).
    let unstable = scenario(SCENARIOS[0], 1, &[]);
    let (_, stderr, code) = stability_cli(&unstable, "FlexibleLink.fmu", &["--jacobian", "fmu"]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("unstable"), "{stderr}");
    let (_, stderr, code) = stability_cli(&stable, "FuzzyTSMC.fmu", &["--jacobian", "fmu"]);
    assert_eq!(code, Some(1));
    assert!(
        stderr.contains("declares no derivative of the state \"theta\""),
        "{stderr}"
    );
    let (_, _, code) = stability_cli(&stable, "FlexibleLink.fmu", &["--jacobian", "finite"]);
    assert_eq!(code, Some(2));
}

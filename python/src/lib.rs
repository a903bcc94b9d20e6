//! `flexlink_cosim._native`: the cosim-runner library seen from Python. The Python package
//! (`flexlink_cosim/__init__.py`) builds its API over these functions.
//!
//! - Every error of the runner becomes one [`CosimError`] carrying the runner's one-line
//!   message, the one the CLI prints after `cosim-runner: `; a panic inside the runner becomes
//!   a `CosimError` as well, never a Python-visible panic.
//! - Runs release the GIL (`Python::detach`) while they open FMUs and step.
//! - A scenario's source is passed as `(kind, value)`: `("builtin", name)`, `("file", path)`
//!   or `("json", text)`, so that a sweep's workers resolve it exactly as the client did.
//! - A run's rows come back as one `RowBuffer` (python/src/rows.rs) that numpy takes without a
//!   copy.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use cosim_runner::api::{self, Overrides, ScenarioSource};
use cosim_runner::import::{Fmu, VariableKind};
use cosim_runner::master::{self, FmuPair, RunOutput};
use cosim_runner::report::json::verification_json;
use cosim_runner::report::Provenance;
use cosim_runner::scenario::{builtin, Scenario, DEFAULT_CONTROLLER_FMU, DEFAULT_PLANT_FMU};
use cosim_runner::ssp;
use cosim_runner::sweep::{check_run_count, SummaryRow, Variation, VariationSet};
use cosim_runner::system::{self, System, SystemOutput};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

mod rows;

use rows::{FlatRows, RowBuffer};

create_exception!(
    flexlink_cosim._native,
    CosimError,
    PyException,
    "An error of the co-simulation runner; its message is the runner's one-line message."
);

/// The runner's one-line form of `error` as a [`CosimError`].
fn cosim_error(error: impl std::fmt::Display) -> PyErr {
    CosimError::new_err(error.to_string().replace('\n', " "))
}

/// Runs `work` with the GIL released; a panic inside becomes an error instead of unwinding
/// into Python.
fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, String> + Send,
) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work)))
        .unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!("internal error (a bug of the runner): {what}"))
        })
        .map_err(cosim_error)
}

/// The scenario of `(kind, value)`.
fn load(kind: &str, value: &str) -> Result<Scenario, String> {
    let source = match kind {
        "builtin" => ScenarioSource::Builtin(Some(value)),
        "file" => ScenarioSource::File(Path::new(value)),
        "json" => ScenarioSource::Json {
            text: value,
            origin: Path::new("<dict>"),
        },
        other => return Err(format!("scenario source \"{other}\": unknown kind")),
    };
    api::load_scenario(source).map_err(|e| e.to_string())
}

/// The scenario of `(kind, value)` with the step, output interval, FMU and stop overrides
/// applied (in the CLI's order: `--step`, `--output-interval`, then the rest, the result
/// checked by [`api::apply_overrides`]); `fmu_dir` supplies each archive that neither an
/// override nor the scenario names.
#[allow(clippy::too_many_arguments)]
fn prepared(
    kind: &str,
    value: &str,
    plant: Option<PathBuf>,
    controller: Option<PathBuf>,
    stop: Option<f64>,
    step: Option<f64>,
    output_interval: Option<f64>,
    fmu_dir: Option<PathBuf>,
) -> Result<Scenario, String> {
    let mut scenario = load(kind, value)?;
    if let Some(step) = step {
        scenario.step = step;
    }
    if output_interval.is_some() {
        scenario.output_interval = output_interval;
    }
    let mut overrides = Overrides {
        plant,
        controller,
        stop,
        set: Vec::new(),
    };
    if let Some(dir) = fmu_dir {
        let in_dir = |default: &str| Path::new(default).file_name().map(|name| dir.join(name));
        if overrides.plant.is_none() && scenario.plant.fmu.is_none() {
            overrides.plant = in_dir(DEFAULT_PLANT_FMU);
        }
        if overrides.controller.is_none() && scenario.controller.fmu.is_none() {
            overrides.controller = in_dir(DEFAULT_CONTROLLER_FMU);
        }
    }
    api::apply_overrides(&mut scenario, &overrides).map_err(|e| e.to_string())?;
    Ok(scenario)
}

/// The scenario of `(kind, value)` as JSON text (the format of a scenario file).
#[pyfunction]
fn scenario_json(py: Python<'_>, kind: &str, value: &str) -> PyResult<String> {
    detached(py, || {
        let scenario = load(kind, value)?;
        serde_json::to_string_pretty(&scenario).map_err(|e| e.to_string())
    })
}

/// The summary of one run as a dict.
fn summary<'py>(py: Python<'py>, output: &RunOutput) -> PyResult<Bound<'py, PyDict>> {
    let v = &output.verification;
    let d = PyDict::new(py);
    d.set_item("steps", output.steps)?;
    d.set_item("rejected_steps", output.rejected_steps)?;
    d.set_item("elapsed_s", output.elapsed.as_secs_f64())?;
    d.set_item("checks_held", v.checks.iter().filter(|c| c.held).count())?;
    d.set_item("checks_total", v.checks.len())?;
    let names = |checks: Vec<&cosim_runner::verify::Check>| -> Vec<String> {
        checks.into_iter().map(|c| c.name.clone()).collect()
    };
    d.set_item("unexpected_failures", names(v.unexpected_failures()))?;
    d.set_item("unexpected_passes", names(v.unexpected_passes()))?;
    for figure in [
        "max_abs_e_after_settle",
        "reaching_time",
        "reaching_time_bound",
    ] {
        d.set_item(figure, v.figures.get(figure).copied().unwrap_or(f64::NAN))?;
    }
    d.set_item("divergence", output.divergence.clone())?;
    d.set_item("line", api::summary_line(output))?;
    Ok(d)
}

/// Runs one scenario with its rows recorded (a row every `output_interval` seconds when given,
/// as `cosim-runner run --output-interval`) and, when `out` is given, writes results.csv,
/// verification.json and report.html there as `cosim-runner run --out` does. Returns
/// `(columns, rows, verification.json text, summary dict)`, the rows one [`RowBuffer`] of
/// every row's values, row after row.
#[pyfunction]
#[pyo3(signature = (kind, value, plant=None, controller=None, stop=None, step=None, fmu_dir=None, out=None, output_interval=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn run<'py>(
    py: Python<'py>,
    kind: &str,
    value: &str,
    plant: Option<PathBuf>,
    controller: Option<PathBuf>,
    stop: Option<f64>,
    step: Option<f64>,
    fmu_dir: Option<PathBuf>,
    out: Option<PathBuf>,
    output_interval: Option<f64>,
) -> PyResult<(Vec<String>, RowBuffer, String, Bound<'py, PyDict>)> {
    let (scenario, output, json, rows) = detached(py, || {
        let scenario = prepared(
            kind,
            value,
            plant,
            controller,
            stop,
            step,
            output_interval,
            fmu_dir,
        )?;
        let (output, json, rows) = run_recorded(&scenario, out.as_deref())?;
        Ok((scenario, output, json, rows))
    })?;
    let summary = summary(py, &output)?;
    summary.set_item("scenario", scenario.name)?;
    Ok((output.columns, rows, json, summary))
}

/// Runs `scenario` with its rows recorded into one flat buffer and, when `out` is given,
/// streamed into `out/results.csv` and finished with verification.json and report.html, as
/// `cosim-runner run --out` does; returns the output, the verification.json text and the rows.
fn run_recorded(
    scenario: &Scenario,
    out: Option<&Path>,
) -> Result<(RunOutput, String, RowBuffer), String> {
    let pair = FmuPair::open(scenario).map_err(|e| e.to_string())?;
    let mut rows = FlatRows::new(out);
    let output = master::run_into(&pair, scenario, Some(&mut rows), &mut |_, _| {})
        .map_err(|e| e.to_string())?;
    // With result files, the text is the one written to verification.json.
    let json = match rows.take_results() {
        Some(results) => {
            results
                .finish(scenario, &output)
                .map_err(|e| e.to_string())?
                .verification_json
        }
        None => {
            let provenance = Provenance::of_run(scenario).map_err(|e| e.to_string())?;
            verification_json(&scenario.name, &output.verification, &provenance)
                .map_err(|e| e.to_string())
                .and_then(|b| String::from_utf8(b).map_err(|e| e.to_string()))?
        }
    };
    Ok((output, json, rows.into_buffer()))
}

/// The summary of a general system's run as a dict: steps, time, instances and step order,
/// the plant-side checks' counts when there are any, and the line `cosim-runner run` prints.
fn system_summary<'py>(
    py: Python<'py>,
    system: &System,
    output: &SystemOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("scenario", &system.name)?;
    d.set_item("steps", output.steps)?;
    d.set_item("elapsed_s", output.elapsed.as_secs_f64())?;
    let names: Vec<&str> = system.instances.iter().map(|i| i.name.as_str()).collect();
    d.set_item("instances", names)?;
    d.set_item("order", &output.order)?;
    let names = |checks: Vec<&cosim_runner::verify::Check>| -> Vec<String> {
        checks.into_iter().map(|c| c.name.clone()).collect()
    };
    match &output.verification {
        Some(v) => {
            let applicable = v.checks.iter().filter(|c| c.applicable);
            d.set_item("checks_held", applicable.clone().filter(|c| c.held).count())?;
            d.set_item("checks_total", applicable.count())?;
            d.set_item("not_applicable", names(v.not_applicable()))?;
            d.set_item("unexpected_failures", names(v.unexpected_failures()))?;
            d.set_item("unexpected_passes", names(v.unexpected_passes()))?;
        }
        None => {
            d.set_item("checks_held", 0)?;
            d.set_item("checks_total", 0)?;
            d.set_item("not_applicable", Vec::<String>::new())?;
            d.set_item("unexpected_failures", Vec::<String>::new())?;
            d.set_item("unexpected_passes", Vec::<String>::new())?;
        }
    }
    d.set_item("line", output.summary_line())?;
    Ok(d)
}

/// What a general system run returns to Python before the summary is built.
enum SystemRun {
    /// An SSP archive in the two-FMU form, run as that scenario (every check applies).
    Scenario(Scenario, RunOutput),
    System(System, SystemOutput),
}

/// Runs a general system, a JSON system file (with `"instances"`) or an SSP archive (`.ssp`),
/// as `cosim-runner run --config SYSTEM.json` and `cosim-runner run x.ssp` do (an archive in
/// the two-FMU form runs as that scenario), with its rows recorded (a row every
/// `output_interval` seconds when given, as `--output-interval`); with `out` the result files
/// are written there as the CLI writes them, `results.csv` streamed while the system runs.
/// Returns `(columns, rows, verification.json text or None without checks, summary dict)`,
/// the rows one [`RowBuffer`] of every row's values, row after row.
#[pyfunction]
#[pyo3(signature = (path, stop=None, step=None, out=None, output_interval=None))]
#[allow(clippy::type_complexity)]
fn run_system<'py>(
    py: Python<'py>,
    path: PathBuf,
    stop: Option<f64>,
    step: Option<f64>,
    out: Option<PathBuf>,
    output_interval: Option<f64>,
) -> PyResult<(Vec<String>, RowBuffer, Option<String>, Bound<'py, PyDict>)> {
    let (run, json, rows) = detached(py, || {
        let is_ssp = path.extension().is_some_and(|e| e == "ssp");
        let (mut system, archive) = if is_ssp {
            let read = ssp::read_ssp(&path).map_err(|e| e.to_string())?;
            (read.system.clone(), Some(read))
        } else {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
            if !system::is_system_json(&text) {
                return Err(format!(
                    "{}: not a general system (it has no \"instances\"); run a scenario file \
                     with run()",
                    path.display()
                ));
            }
            (
                System::from_json(&text, &path).map_err(|e| e.to_string())?,
                None,
            )
        };
        if let Some(stop) = stop {
            system.stop = stop;
        }
        if let Some(step) = step {
            system.step = step;
        }
        if output_interval.is_some() {
            system.output_interval = output_interval;
        }
        // The archive's extracted FMUs live until the run is over.
        if let Some(mut scenario) = archive.as_ref().and_then(|_| system.as_scenario()) {
            let overrides = Overrides {
                stop,
                ..Overrides::default()
            };
            api::apply_overrides(&mut scenario, &overrides).map_err(|e| e.to_string())?;
            let (output, json, rows) = run_recorded(&scenario, out.as_deref())?;
            drop(archive);
            return Ok((SystemRun::Scenario(scenario, output), Some(json), rows));
        }
        let opened;
        let fmus = match &archive {
            Some(read) => &read.fmus,
            None => {
                opened = system::open_instances(&system).map_err(|e| e.to_string())?;
                &opened
            }
        };
        let mut rows = FlatRows::new(out.as_deref());
        let output =
            system::run_system_into(&system, fmus, Some(&mut rows)).map_err(|e| e.to_string())?;
        if let (Some(results), Some(dir)) = (rows.take_results(), &out) {
            system::finish_system_run(results, dir, &system, &output).map_err(|e| e.to_string())?;
        }
        drop(archive);
        let json = match (&output.verification, output.plant_side) {
            (Some(verification), Some((plant, controller))) => {
                let provenance = system::output::provenance(&system, &output, plant, controller);
                let text = verification_json(&system.name, verification, &provenance)
                    .map_err(|e| e.to_string())
                    .and_then(|b| String::from_utf8(b).map_err(|e| e.to_string()))?;
                Some(text)
            }
            _ => None,
        };
        Ok((SystemRun::System(system, output), json, rows.into_buffer()))
    })?;
    match run {
        SystemRun::Scenario(scenario, output) => {
            let summary = summary(py, &output)?;
            summary.set_item("scenario", scenario.name)?;
            Ok((output.columns, rows, json, summary))
        }
        SystemRun::System(system, output) => {
            let summary = system_summary(py, &system, &output)?;
            Ok((output.columns, rows, json, summary))
        }
    }
}

/// The stability of the scenario's linearised sampled-data loop at its step (or at `step`), as
/// `cosim-runner stability --json` prints it, as JSON text.
#[pyfunction]
#[pyo3(signature = (kind, value, step=None))]
fn stability(py: Python<'_>, kind: &str, value: &str, step: Option<f64>) -> PyResult<String> {
    detached(py, || {
        let mut scenario = load(kind, value)?;
        if let Some(step) = step {
            scenario.step = step;
        }
        let setup = api::stability_setup(&scenario).map_err(|e| e.to_string())?;
        let result =
            cosim_runner::stability::analyse(&setup, scenario.step).map_err(|e| e.to_string())?;
        serde_json::to_string(&result).map_err(|e| e.to_string())
    })
}

/// The built-in scenarios as `(name, description, is_default)`.
#[pyfunction]
fn list_scenarios() -> Vec<(String, String, bool)> {
    builtin::matrix()
        .into_iter()
        .map(|s| {
            let default = s.name == builtin::DEFAULT_SCENARIO;
            (s.name, s.description, default)
        })
        .collect()
}

/// What `cosim-runner inspect` prints, as a dict: model name, FMI version, GUID, description,
/// the Co-Simulation capabilities and the variables.
#[pyfunction]
fn inspect<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let fmu = detached(py, || Fmu::open(&path).map_err(|e| e.to_string()))?;
    let md = fmu.model_description();
    let d = PyDict::new(py);
    d.set_item("model_name", &md.model_name)?;
    d.set_item("fmi_version", &md.fmi_version)?;
    d.set_item("guid", &md.guid)?;
    d.set_item("description", &md.description)?;
    if let Some(cs) = &md.co_simulation {
        let c = PyDict::new(py);
        c.set_item("modelIdentifier", &cs.model_identifier)?;
        for (name, value) in cs.capabilities() {
            c.set_item(name, value)?;
        }
        c.set_item("maxOutputDerivativeOrder", cs.max_output_derivative_order)?;
        d.set_item("co_simulation", c)?;
    } else {
        d.set_item("co_simulation", py.None())?;
    }
    let variables = PyList::empty(py);
    for v in &md.model_variables {
        let e = PyDict::new(py);
        e.set_item("name", &v.name)?;
        e.set_item("value_reference", v.value_reference)?;
        e.set_item("causality", v.causality.to_string())?;
        e.set_item("variability", format!("{:?}", v.variability).to_lowercase())?;
        e.set_item("type", v.kind.base_type().to_string())?;
        e.set_item("description", &v.description)?;
        match &v.kind {
            VariableKind::Real { unit, start, .. } => {
                e.set_item("unit", unit)?;
                e.set_item("start", start)?;
            }
            VariableKind::Integer { start, .. } | VariableKind::Enumeration { start, .. } => {
                e.set_item("unit", py.None())?;
                e.set_item("start", start)?;
            }
            VariableKind::Boolean { start, .. } => {
                e.set_item("unit", py.None())?;
                e.set_item("start", start)?;
            }
            VariableKind::String { start, .. } => {
                e.set_item("unit", py.None())?;
                e.set_item("start", start)?;
            }
        }
        variables.append(e)?;
    }
    d.set_item("variables", variables)?;
    Ok(d)
}

/// One run's `(payload, length, d0, stiffness, damping)`.
type Parameters = (f64, f64, f64, f64, f64);

/// The parameters of each run, in run order; a set of more than `cosim-runner sweep`'s
/// `MAX_RUNS` is refused with its message before any variation is made (it would exhaust
/// the memory of the interpreter).
fn parameters(set: &VariationSet) -> PyResult<Vec<Parameters>> {
    check_run_count(set.count()).map_err(cosim_error)?;
    Ok(set
        .variations()
        .into_iter()
        .map(|v| (v.payload, v.length, v.d0, v.stiffness, v.damping))
        .collect())
}

/// The variations of a grid, as `cosim-runner sweep --payload .. --length .. --d0 ..
/// --stiffness .. --damping ..` draws them: every combination, payload slowest, damping
/// fastest.
#[pyfunction]
fn grid_variations(
    payload: Vec<f64>,
    length: Vec<f64>,
    d0: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
) -> PyResult<Vec<Parameters>> {
    parameters(&VariationSet::Grid {
        payload,
        length,
        d0,
        stiffness,
        damping,
    })
}

/// `[min, max]` of a Monte Carlo range, or the error for it.
fn range(name: &str, (min, max): (f64, f64)) -> PyResult<[f64; 2]> {
    if min <= max {
        Ok([min, max])
    } else {
        Err(cosim_error(format!(
            "sweep: {name}: expected `min,max` with min <= max for a Monte Carlo sweep"
        )))
    }
}

/// The variations of a Monte Carlo sweep, as `cosim-runner sweep --monte-carlo RUNS --seed
/// SEED` draws them from the `(min, max)` ranges.
#[pyfunction]
fn monte_carlo_variations(
    runs: usize,
    seed: u64,
    payload: (f64, f64),
    length: (f64, f64),
    d0: (f64, f64),
    stiffness: (f64, f64),
    damping: (f64, f64),
) -> PyResult<Vec<Parameters>> {
    parameters(&VariationSet::MonteCarlo {
        runs,
        seed,
        payload: range("payload", payload)?,
        length: range("length", length)?,
        d0: range("d0", d0)?,
        stiffness: range("stiffness", stiffness)?,
        damping: range("damping", damping)?,
    })
}

/// Checks a sweep before anything runs, as `cosim-runner sweep` does: the base scenario with
/// its overrides, then every variation's plant.
#[pyfunction]
#[pyo3(signature = (kind, value, variations, plant=None, controller=None, stop=None, step=None, fmu_dir=None))]
#[allow(clippy::too_many_arguments)]
fn check_sweep(
    py: Python<'_>,
    kind: &str,
    value: &str,
    variations: Vec<Parameters>,
    plant: Option<PathBuf>,
    controller: Option<PathBuf>,
    stop: Option<f64>,
    step: Option<f64>,
    fmu_dir: Option<PathBuf>,
) -> PyResult<()> {
    detached(py, || {
        let base = prepared(kind, value, plant, controller, stop, step, None, fmu_dir)?;
        let variations: Vec<Variation> = variations
            .into_iter()
            .map(|(payload, length, d0, stiffness, damping)| Variation {
                payload,
                length,
                d0,
                stiffness,
                damping,
            })
            .collect();
        api::check_variations(&base, &variations).map_err(|e| e.to_string())
    })
}

/// A sweep row as a dict with the columns of `sweep.csv`, in its order.
fn row_dict<'py>(py: Python<'py>, r: &SummaryRow) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("index", r.index)?;
    d.set_item("payload", r.payload)?;
    d.set_item("length", r.length)?;
    d.set_item("d0", r.d0)?;
    d.set_item("stiffness", r.stiffness)?;
    d.set_item("damping", r.damping)?;
    d.set_item("steps", r.steps)?;
    d.set_item("max_abs_e_after_settle", r.max_abs_e_after_settle)?;
    d.set_item("reaching_time", r.reaching_time)?;
    d.set_item("reaching_time_bound", r.reaching_time_bound)?;
    d.set_item("reached_within_bound", r.reached_within_bound)?;
    d.set_item("checks_held", r.checks_held)?;
    d.set_item("checks_total", r.checks_total)?;
    d.set_item("unexpected_failures", r.unexpected_failures)?;
    d.set_item("error", &r.error)?;
    Ok(d)
}

/// A sweep worker: the base scenario and its FMU pair, opened once and reused by every run
/// given to it (one per Dask worker process).
#[pyclass(frozen)]
struct SweepWorker {
    base: Scenario,
    pair: FmuPair,
}

#[pymethods]
impl SweepWorker {
    /// Resolves the base scenario as `run` does and opens its plant and controller archives.
    #[new]
    #[pyo3(signature = (kind, value, plant=None, controller=None, stop=None, step=None, fmu_dir=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        kind: &str,
        value: &str,
        plant: Option<PathBuf>,
        controller: Option<PathBuf>,
        stop: Option<f64>,
        step: Option<f64>,
        fmu_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        detached(py, || {
            let base = prepared(kind, value, plant, controller, stop, step, None, fmu_dir)?;
            let pair = FmuPair::open(&base).map_err(|e| e.to_string())?;
            Ok(Self { base, pair })
        })
    }

    /// The summary row of run `index` with these plant parameters `(payload, length, d0,
    /// stiffness, damping)`, as `cosim-runner sweep` computes it (a failed run is a row with
    /// its error).
    fn run<'py>(
        &self,
        py: Python<'py>,
        index: usize,
        parameters: Parameters,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (payload, length, d0, stiffness, damping) = parameters;
        let variation = Variation {
            payload,
            length,
            d0,
            stiffness,
            damping,
        };
        let row = detached(py, || {
            Ok(api::sweep_row(&self.pair, &self.base, index, &variation))
        })?;
        row_dict(py, &row)
    }
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CosimError", m.py().get_type::<CosimError>())?;
    m.add_function(wrap_pyfunction!(scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(run_system, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    m.add_function(wrap_pyfunction!(list_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(grid_variations, m)?)?;
    m.add_function(wrap_pyfunction!(monte_carlo_variations, m)?)?;
    m.add_function(wrap_pyfunction!(check_sweep, m)?)?;
    m.add_class::<SweepWorker>()?;
    m.add_class::<RowBuffer>()?;
    Ok(())
}

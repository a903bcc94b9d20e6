//! `cosim-runner`: runs the flexible-link co-simulation scenarios, verifies them, lists the
//! built-in matrix and inspects FMUs. Errors are one line `cosim-runner: <culprit>: <what>`
//! with exit code 1; usage errors exit with 2.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use cosim_runner::api::{self, summary_line, Overrides, ScenarioSource};
use cosim_runner::import::{Fmu, VariableKind};
use cosim_runner::master::output::StreamedResults;
use cosim_runner::master::{self, FmuPair, RowSink, RunOutput};
use cosim_runner::report;
use cosim_runner::scenario::{builtin, Coupling, ParameterValue, Scenario};
use cosim_runner::ssp;
use cosim_runner::stability::plant_jacobian::{checked_from_fmu, CheckedPlantJacobian};
use cosim_runner::stability::plot::{stability_map_svg, MapLine};
use cosim_runner::stability::{self, Stability};
use cosim_runner::sweep::{check_run_count, run_sweep, write_summary, VariationSet, WorkerTiming};
use cosim_runner::system::{self, System};

/// `println!` whose failure is the command's (`?` on [`write_line`]): output that cannot be
/// written ends the command through its error path.
macro_rules! outln {
    ($($arg:tt)*) => {
        write_line(format_args!($($arg)*))?
    };
}

#[derive(Parser)]
#[command(
    name = "cosim-runner",
    version,
    about = "FMI 2.0 co-simulation master with live Lyapunov and finite-time verification"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario (built-in by name, the default one, or a JSON file) and write
    /// results.csv, verification.json and report.html.
    Run(RunArgs),
    /// Run the whole built-in matrix and write one folder per scenario plus index.html; exits
    /// non-zero if a check that is expected to hold fails.
    Verify(VerifyArgs),
    /// Run many variations of one scenario (tip payload, link length, disturbance amplitude
    /// d0) on every core and write one summary row per run into sweep.csv and sweep.json.
    Sweep(SweepArgs),
    /// Linearise the sampled-data closed loop of a scenario at rest (constant reference, no
    /// disturbance) and print the eigenvalues of its one-step map: modulus, growth rate
    /// ln|lambda|/h and frequency, the spectral radius and a verdict; with --sweep-steps,
    /// write an SVG stability map over the communication step.
    Stability(StabilityArgs),
    /// Write a scenario (built-in by name, a JSON scenario or system file) as an SSP 1.0
    /// archive: the FMUs, SystemStructure.ssd, the parameters in a .ssv file.
    ExportSsp(ExportSspArgs),
    /// List the built-in scenarios.
    List,
    /// Print an FMU's variables (causality, type, unit) and capabilities.
    Inspect {
        /// The .fmu archive.
        fmu: PathBuf,
    },
}

#[derive(Args)]
struct ExportSspArgs {
    /// A built-in scenario (see `list`) or a JSON scenario or system file.
    scenario: String,
    /// The SSP archive to write.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

#[derive(Args)]
struct RunArgs {
    /// A built-in scenario (see `list`) or an SSP archive (`.ssp`); the default scenario when
    /// neither this nor --config.
    #[arg(conflicts_with = "config")]
    scenario: Option<String>,
    /// A JSON scenario or general system file (format: SCENARIOS.md).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
    /// Coupling instead of the scenario's.
    #[arg(long, value_enum)]
    coupling: Option<CouplingArg>,
    /// Communication step in seconds instead of the scenario's.
    #[arg(long, value_name = "H", allow_hyphen_values = true)]
    step: Option<f64>,
    /// Record no rows and write no result file, only print the summary (for timing the
    /// master and the FMUs without the CSV and the report).
    #[arg(long)]
    no_results: bool,
    /// Record a row every T seconds (a whole number of steps) instead of at every
    /// communication point; every check still runs at every point.
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    output_interval: Option<f64>,
}

/// The values of `--coupling`, the scenario's [`Coupling`] by its JSON names.
#[derive(Clone, Copy, ValueEnum)]
enum CouplingArg {
    /// Step the plant, pass its outputs to the controller, step the controller, pass `u` back:
    /// no delay.
    GaussSeidel,
    /// Step both with the inputs of the previous communication point: one step of delay.
    Jacobi,
}

impl From<CouplingArg> for Coupling {
    fn from(arg: CouplingArg) -> Self {
        match arg {
            CouplingArg::GaussSeidel => Coupling::GaussSeidel,
            CouplingArg::Jacobi => Coupling::Jacobi,
        }
    }
}

#[derive(Args)]
struct StabilityArgs {
    /// A built-in scenario (see `list`); the default scenario when neither this nor --config.
    #[arg(conflicts_with = "config")]
    scenario: Option<String>,
    /// A JSON scenario file (format: SCENARIOS.md).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Communication step in seconds instead of the scenario's.
    #[arg(long, value_name = "H", allow_hyphen_values = true)]
    step: Option<f64>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Set a parameter, `plant.NAME=VALUE` or `controller.NAME=VALUE`; repeatable.
    #[arg(
        long = "set",
        value_name = "SIDE.NAME=VALUE",
        allow_hyphen_values = true
    )]
    set: Vec<String>,
    /// Sweep the step over `FROM,TO,COUNT` (log-spaced) and write the stability map as SVG.
    #[arg(
        long,
        value_name = "FROM,TO,COUNT",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    sweep_steps: Option<Vec<f64>>,
    /// With --sweep-steps: one line per tip payload m_p in kg.
    #[arg(
        long,
        value_name = "KG,..",
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0"
    )]
    payloads: Vec<f64>,
    /// With --sweep-steps: the SVG file.
    #[arg(long, value_name = "FILE", default_value = "out/stability.svg")]
    svg: PathBuf,
    /// The plant's linearisation: `native`, central differences of the integrated native
    /// plant; `fmu`, the plant FMU's fmi2GetDirectionalDerivative at the rest point,
    /// discretised exactly over the step and cross-checked against the runner's central
    /// differences (exit 1 when they differ by more than 1e-9 of a row's scale).
    #[arg(long, value_enum, default_value_t = JacobianArg::Native)]
    jacobian: JacobianArg,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum JacobianArg {
    Native,
    Fmu,
}

#[derive(Args)]
struct SweepArgs {
    /// The base scenario (built-in, see `list`); the default scenario when neither this nor
    /// --config.
    #[arg(conflicts_with = "config")]
    scenario: Option<String>,
    /// A JSON scenario file as the base (format: SCENARIOS.md).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Output folder for sweep.csv and sweep.json.
    #[arg(long, value_name = "DIR", default_value = "out/sweep")]
    out: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
    /// Tip payloads m_p in kg: a grid's values, or `min,max` with --monte-carlo.
    #[arg(
        long,
        value_name = "KG,..",
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0"
    )]
    payload: Vec<f64>,
    /// Link lengths L in m: a grid's values, or `min,max` with --monte-carlo.
    #[arg(
        long,
        value_name = "M,..",
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0.22"
    )]
    length: Vec<f64>,
    /// Disturbance amplitudes d0 in N m: a grid's values, or `min,max` with --monte-carlo.
    #[arg(
        long,
        value_name = "NM,..",
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0.001"
    )]
    d0: Vec<f64>,
    /// Bending stiffnesses EI in N m^2: a grid's values, or `min,max` with --monte-carlo.
    #[arg(
        long,
        value_name = "NM2,..",
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "2.69"
    )]
    stiffness: Vec<f64>,
    /// Stiffness-proportional damping beta_s in s: a grid's values, or `min,max` with
    /// --monte-carlo.
    #[arg(
        long,
        value_name = "S,..",
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0"
    )]
    damping: Vec<f64>,
    /// Communication step in seconds instead of the scenario's.
    #[arg(long, value_name = "H", allow_hyphen_values = true)]
    step: Option<f64>,
    /// Draw this many runs uniformly within the `min,max` ranges instead of the grid.
    #[arg(long, value_name = "RUNS")]
    monte_carlo: Option<usize>,
    /// Seed of the Monte Carlo draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Repeat the whole set of variations this many times (for throughput measurements).
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// Worker threads (default: every core; at most 256, and no more than there are runs).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

#[derive(Args)]
struct VerifyArgs {
    /// Output folder: one subfolder per scenario and index.html.
    #[arg(long, value_name = "DIR", default_value = "out/verify")]
    out: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
}

/// A failure of the command, already in its one-line form (without the program name).
/// Its exit code is 1 (a run failed or a check expected to hold failed), or 2 for input refused
/// before anything ran where a command promises that ([`Failure::input`]).
struct Failure {
    message: String,
    code: u8,
}

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(error: E) -> Self {
        Failure::new(error.to_string())
    }
}

impl Failure {
    /// A failure with exit code 1.
    fn new(message: String) -> Self {
        Self { message, code: 1 }
    }

    /// Bad input, refused before anything ran: exit code 2.
    fn input(message: String) -> Self {
        Self { message, code: 2 }
    }

    /// Standard output could not be written. A closed pipe (the reader of `| head` has gone)
    /// ends the command without a message and with 141, as SIGPIPE would have; any other error
    /// (`> /dev/full`) is one line naming standard output, exit code 1.
    fn stdout(error: &std::io::Error) -> Self {
        if error.kind() == std::io::ErrorKind::BrokenPipe {
            Self {
                message: String::new(),
                code: 141,
            }
        } else {
            Self::new(format!("standard output: {error}"))
        }
    }
}

fn main() -> ExitCode {
    // A closed pipe (`cosim-runner verify | head -1`) is a write error like any other, so that
    // the command ends through its error path, which removes what it made (a staging folder,
    // extracted FMUs), instead of being killed by SIGPIPE with them left behind; see
    // [`write_line`].
    // SAFETY: setting the disposition of SIGPIPE before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
    // SIGINT and SIGTERM remove the temporary extraction folders (import::cleanup).
    if let Err(e) = cosim_runner::import::cleanup::install_signal_cleanup() {
        return fail(Failure::new(e.to_string()));
    }
    // A crashing FMU gets one line naming it and the function, and the same clean-up.
    if let Err(e) = cosim_runner::import::crash::install_crash_guard() {
        return fail(Failure::new(e.to_string()));
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            // --help and --version go to standard output (exit 0), usage errors to standard
            // error (exit 2); help that cannot be written is a failure like any other output.
            let printed = error.print();
            let code = u8::try_from(error.exit_code()).unwrap_or(2);
            return match printed {
                Err(e) if !error.use_stderr() => fail(Failure::stdout(&e)),
                _ => ExitCode::from(code),
            };
        }
    };
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Verify(args) => verify(args),
        Command::Sweep(args) => sweep(args),
        Command::Stability(args) => stability(args),
        Command::ExportSsp(args) => export_ssp(&args),
        Command::List => list(),
        Command::Inspect { fmu } => inspect(&fmu),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => fail(failure),
    }
}

/// Ends the command with `failure`: its one line on standard error (none for a closed
/// standard output, whose reader has gone) and its exit code. A standard error that cannot be
/// written changes nothing: the exit code still says what happened.
fn fail(Failure { message, code }: Failure) -> ExitCode {
    use std::io::Write;
    if !message.is_empty() {
        let line = format!("cosim-runner: {}\n", message.replace('\n', " "));
        let _ = std::io::stderr().lock().write_all(line.as_bytes());
    }
    ExitCode::from(code)
}

/// Writes one line of the command's output to standard output, flushed. A write that fails is
/// the command's failure (see [`Failure::stdout`]), so that the command ends through its
/// error path instead of a panic in `println!`.
fn write_line(line: std::fmt::Arguments<'_>) -> Result<(), Failure> {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_fmt(line)
        .and_then(|()| stdout.write_all(b"\n"))
        .and_then(|()| stdout.flush())
        .map_err(|e| Failure::stdout(&e))
}

fn apply(scenario: &mut Scenario, overrides: &Overrides) -> Result<(), Failure> {
    Ok(api::apply_overrides(scenario, overrides)?)
}

fn progress_bar(label: &str) -> ProgressBar {
    let bar = ProgressBar::new(0);
    if std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} steps ({eta})")
        {
            bar.set_style(style);
        }
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_message(label.to_string());
    bar
}

/// Runs `scenario` with a progress bar, the rows handed to `sink` (none recorded without).
fn run_with_progress(
    scenario: &Scenario,
    sink: Option<&mut dyn RowSink>,
) -> Result<RunOutput, Failure> {
    let bar = progress_bar(&scenario.name);
    let mut report = |done: u64, total: u64| {
        bar.set_length(total);
        bar.set_position(done);
    };
    let result = match FmuPair::open(scenario) {
        Ok(pair) => master::run_into(&pair, scenario, sink, &mut report),
        Err(error) => Err(error),
    };
    bar.finish_and_clear();
    Ok(result?)
}

/// The scenario of a JSON file, else the built-in one called `name`, else the default one.
fn base_scenario(config: Option<&Path>, name: Option<&str>) -> Result<Scenario, Failure> {
    let source = match config {
        Some(file) => ScenarioSource::File(file),
        None => ScenarioSource::Builtin(name),
    };
    Ok(api::load_scenario(source)?)
}

/// What `run` was given besides a two-FMU scenario: a general system from JSON or SSP.
enum General {
    Json(System),
    Ssp(ssp::SspSystem),
}

/// The general system `run` was given, if it was one (an `.ssp`, or a JSON file with
/// `"instances"`).
fn general_source(args: &RunArgs) -> Result<Option<General>, Failure> {
    if let Some(name) = args.scenario.as_deref().filter(|n| n.ends_with(".ssp")) {
        return Ok(Some(General::Ssp(ssp::read_ssp(Path::new(name))?)));
    }
    if let Some(file) = &args.config {
        let text = std::fs::read_to_string(file)
            .map_err(|e| Failure::new(format!("{}: cannot read: {e}", file.display())))?;
        if system::is_system_json(&text) {
            return Ok(Some(General::Json(System::from_json(&text, file)?)));
        }
    }
    Ok(None)
}

/// Runs a general system and writes its result files; the exit code follows the applicable
/// checks expected to hold.
fn run_general(system: &System, fmus: Option<&[Fmu]>, args: &RunArgs) -> Result<(), Failure> {
    let mut system = system.clone();
    let overrides = &args.overrides;
    if overrides.plant.is_some() || overrides.controller.is_some() || !overrides.set.is_empty() {
        return Err(Failure::input(format!(
            "system \"{}\": --plant, --controller and --set apply to the two-FMU form only; \
             set a general system's archives and parameters in its file",
            system.name
        )));
    }
    if let Some(stop) = overrides.stop {
        system.stop = stop;
    }
    if let Some(coupling) = args.coupling {
        system.coupling = Coupling::from(coupling);
    }
    if let Some(step) = args.step {
        system.step = step;
    }
    if args.output_interval.is_some() {
        system.output_interval = args.output_interval;
    }
    let opened;
    let fmus = match fmus {
        Some(fmus) => fmus,
        None => {
            opened = system::open_instances(&system)?;
            &opened
        }
    };
    // results.csv streamed while the system runs, as for a scenario.
    let mut results = (!args.no_results).then(|| StreamedResults::new(&args.out));
    let sink = results.as_mut().map(|r| r as &mut dyn RowSink);
    let output = system::run_system_into(&system, fmus, sink)?;
    if let Some(results) = results {
        for file in system::finish_system_run(results, &args.out, &system, &output)? {
            outln!("wrote {}", file.display());
        }
    }
    outln!("{}: {}", system.name, output.summary_line());
    let Some(verification) = &output.verification else {
        return Ok(());
    };
    for check in &verification.checks {
        let verdict = if !check.applicable {
            "not applicable"
        } else if check.held {
            "held"
        } else {
            "failed"
        };
        outln!("  {}: {verdict}", check.name);
    }
    let unexpected: Vec<&str> = verification
        .unexpected_failures()
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    expected_checks_held(&format!("system \"{}\"", system.name), &unexpected)
}

fn run(args: RunArgs) -> Result<(), Failure> {
    // An SSP archive in the two-FMU form is run as that scenario (every check applies); its
    // extracted FMUs live until the run is over.
    let mut _archive = None;
    let mut scenario = match general_source(&args)? {
        Some(General::Json(system)) => return run_general(&system, None, &args),
        Some(General::Ssp(read)) => match read.system.as_scenario() {
            Some(scenario) => {
                _archive = Some(read);
                scenario
            }
            None => return run_general(&read.system, Some(&read.fmus), &args),
        },
        None => base_scenario(args.config.as_deref(), args.scenario.as_deref())?,
    };
    if let Some(coupling) = args.coupling.map(Coupling::from) {
        scenario.coupling = coupling;
        if coupling == Coupling::Jacobi {
            // The controller's s is computed from the plant one step earlier by design, so it
            // cannot equal the s recomputed from the current state (as the Jacobi scenario
            // files declare).
            scenario
                .checks
                .expectations
                .insert("s_consistency".to_string(), false);
        }
    }
    if let Some(step) = args.step {
        scenario.step = step;
    }
    if args.output_interval.is_some() {
        scenario.output_interval = args.output_interval;
    }
    apply(&mut scenario, &args.overrides)?;
    let mut results = (!args.no_results).then(|| StreamedResults::new(&args.out));
    let output = run_with_progress(&scenario, results.as_mut().map(|r| r as &mut dyn RowSink))?;
    let report = if let Some(results) = results {
        let bar = progress_bar(&scenario.name);
        if let Ok(style) = ProgressStyle::with_template("{msg} {spinner} {elapsed}") {
            bar.set_style(style);
        }
        bar.set_message(format!(
            "{}: writing verification.json and report.html",
            scenario.name
        ));
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        let written = results.finish(&scenario, &output);
        bar.finish_and_clear();
        Some(written?.report)
    } else {
        None
    };
    outln!("{}: {}", scenario.name, summary_line(&output));
    if output.rejected_steps > 0 {
        outln!(
            "{} steps were rejected and retried with halved steps",
            output.rejected_steps
        );
    }
    if let Some(finding) = &output.divergence {
        outln!("finding: the run stopped early as expected: {finding}");
    }
    for check in &output.verification.checks {
        if check.held != check.expected_to_hold {
            outln!(
                "  {}: {} (expected to {}), {} violations",
                check.name,
                if check.held { "held" } else { "failed" },
                if check.expected_to_hold {
                    "hold"
                } else {
                    "fail"
                },
                check.violation_count
            );
        }
    }
    if let Some(report) = report {
        outln!("report: {}", report.display());
    }
    let unexpected: Vec<&str> = output
        .verification
        .unexpected_failures()
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    expected_checks_held(&format!("scenario \"{}\"", scenario.name), &unexpected)
}

fn print_stability(name: &str, result: &Stability) -> Result<(), Failure> {
    outln!(
        "{name}: h = {:e} s, spectral radius {:.12}, growth rate of the least stable mode \
         {:+.6e} /s at {:.3} Hz: {}",
        result.step,
        result.spectral_radius,
        result.growth_rate_per_s,
        result.least_stable_frequency_hz,
        if result.stable {
            format!("stable (margin {:.3e})", result.margin)
        } else {
            "UNSTABLE".to_string()
        }
    );
    outln!(
        "  {:>24} {:>24} {:>16} {:>14} {:>12}",
        "re",
        "im",
        "|lambda|",
        "rate [1/s]",
        "freq [Hz]"
    );
    for mode in &result.modes {
        outln!(
            "  {:>24.16e} {:>24.16e} {:>16.12} {:>14} {:>12.3}",
            mode.re,
            mode.im,
            mode.modulus,
            mode.rate_per_s
                .map_or_else(|| "-inf".to_string(), |r| format!("{r:+.5e}")),
            mode.frequency_hz
        );
    }
    Ok(())
}

/// The line after `stability --jacobian fmu`'s table: where the plant's Jacobian came from and
/// how far it is from the runner's central differences.
fn plant_jacobian_line(fmu: &Fmu, checked: &CheckedPlantJacobian) -> String {
    format!(
        "  plant Jacobian: fmi2GetDirectionalDerivative of {}, within {:.1e} of the runner's \
         central differences (relative to each row's scale)",
        fmu.archive().display(),
        checked.relative_difference
    )
}

/// The `plant_jacobian` object of `stability --jacobian fmu --json`.
fn plant_jacobian_json(fmu: &Fmu, checked: &CheckedPlantJacobian) -> serde_json::Value {
    serde_json::json!({
        "source": "fmi2GetDirectionalDerivative",
        "fmu": fmu.archive().display().to_string(),
        "relative_difference": checked.relative_difference,
    })
}

fn stability(args: StabilityArgs) -> Result<(), Failure> {
    let mut scenario = base_scenario(args.config.as_deref(), args.scenario.as_deref())?;
    if let Some(step) = args.step {
        scenario.step = step;
    }
    for assignment in &args.set {
        api::set_parameter(&mut scenario, assignment)?;
    }
    let setup = api::stability_setup(&scenario)?;
    let plant_fmu = match args.jacobian {
        JacobianArg::Native => None,
        JacobianArg::Fmu => Some(Fmu::open(scenario.plant_fmu())?),
    };
    let Some(sweep) = args.sweep_steps else {
        let (result, checked) = match &plant_fmu {
            None => (stability::analyse(&setup, scenario.step)?, None),
            Some(fmu) => {
                let checked = checked_from_fmu(fmu, &scenario.plant.parameters, &setup)?;
                let result =
                    stability::analyse_with_plant(&setup, scenario.step, &checked.jacobian)?;
                (result, Some(checked))
            }
        };
        if args.json {
            match (&checked, &plant_fmu) {
                (Some(checked), Some(fmu)) => {
                    // The analysis' keys, then where the plant's Jacobian came from.
                    let mut value = serde_json::to_value(&result)?;
                    if let Some(object) = value.as_object_mut() {
                        object.insert("plant_jacobian".into(), plant_jacobian_json(fmu, checked));
                    }
                    outln!("{}", serde_json::to_string_pretty(&value)?);
                }
                _ => outln!("{}", serde_json::to_string_pretty(&result)?),
            }
        } else {
            print_stability(&scenario.name, &result)?;
            if let (Some(checked), Some(fmu)) = (&checked, &plant_fmu) {
                outln!("{}", plant_jacobian_line(fmu, checked));
            }
            // The analysis builds a loop the controller FMU refuses to run; say so.
            if let Err(refused) = setup.controller.check_tip_rate_design() {
                outln!("note: the controller FMU refuses this configuration: {refused}");
            }
        }
        return if result.stable {
            Ok(())
        } else {
            Err(Failure::new(format!(
                "scenario \"{}\": the sampled-data loop is unstable at h = {:e} s (growth rate \
                 {:+.4e} /s)",
                scenario.name, scenario.step, result.growth_rate_per_s
            )))
        };
    };
    let [from, to, count] = sweep[..] else {
        return Err(Failure::new(
            "stability: --sweep-steps takes FROM,TO,COUNT".into(),
        ));
    };
    if !(from > 0.0 && to > from && (2.0..=1000.0).contains(&count) && count.fract() == 0.0) {
        return Err(Failure::new(format!(
            "stability: --sweep-steps {from},{to},{count}: need 0 < FROM < TO and a whole COUNT \
             in 2..=1000"
        )));
    }
    if let Some(bad) = args
        .payloads
        .iter()
        .find(|m| !(m.is_finite() && **m >= 0.0))
    {
        return Err(Failure::new(format!(
            "stability: --payloads: {bad} is not a finite mass >= 0"
        )));
    }
    let steps: Vec<f64> = (0..count as usize)
        .map(|i| from * (to / from).powf(i as f64 / (count - 1.0)))
        .collect();
    let mut lines = Vec::new();
    let mut results = Vec::new();
    let mut checks = Vec::new();
    for &payload in &args.payloads {
        let mut variant = setup;
        variant.arm.m_p = payload;
        let checked = match &plant_fmu {
            None => None,
            Some(fmu) => {
                let mut parameters = scenario.plant.parameters.clone();
                parameters.insert("m_p".into(), ParameterValue::Number(payload));
                Some(checked_from_fmu(fmu, &parameters, &variant)?)
            }
        };
        let mut points = Vec::new();
        for &h in &steps {
            let result = match &checked {
                None => stability::analyse(&variant, h)?,
                Some(checked) => stability::analyse_with_plant(&variant, h, &checked.jacobian)?,
            };
            points.push((h, result.growth_rate_per_s));
            let mut row = serde_json::json!({
                "payload": payload,
                "step": h,
                "spectral_radius": result.spectral_radius,
                "growth_rate_per_s": result.growth_rate_per_s,
                "stable": result.stable,
            });
            if let (Some(checked), Some(fmu), Some(object)) =
                (&checked, &plant_fmu, row.as_object_mut())
            {
                object.insert("plant_jacobian".into(), plant_jacobian_json(fmu, checked));
            }
            results.push(row);
        }
        let label = format!("m_p = {payload} kg");
        if let (Some(checked), Some(fmu)) = (&checked, &plant_fmu) {
            checks.push(format!(
                "{label}: {}",
                plant_jacobian_line(fmu, checked).trim_start()
            ));
        }
        lines.push(MapLine { label, points });
    }
    let svg = stability_map_svg(&lines).map_err(|e| Failure::new(format!("stability map: {e}")))?;
    report::atomic::write_atomically(&args.svg, svg.as_bytes())?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&results)?);
    } else {
        for line in &lines {
            for (h, rate) in &line.points {
                outln!("{}: h = {h:.4e} s: growth rate {rate:+.6e} /s", line.label);
            }
        }
        for check in &checks {
            outln!("{check}");
        }
    }
    outln!("stability map: {}", args.svg.display());
    Ok(())
}

fn verify(args: VerifyArgs) -> Result<(), Failure> {
    let mut scenarios = builtin::matrix();
    for scenario in &mut scenarios {
        apply(scenario, &args.overrides)?;
    }
    let outcome = master::matrix::run_matrix(
        &scenarios,
        &args.out,
        |scenario, sink| run_with_progress(scenario, Some(sink)),
        |scenario, output| write_line(format_args!("{}: {}", scenario.name, summary_line(output))),
    )?;
    outln!("report: {}", outcome.index.display());
    expected_checks_held("verify", &outcome.unexpected)
}

/// `Ok` when no applicable check that was expected to hold failed; else the one-line failure
/// (exit code 1) that names `what` ran and each such check.
fn expected_checks_held(what: &str, unexpected: &[impl AsRef<str>]) -> Result<(), Failure> {
    if unexpected.is_empty() {
        return Ok(());
    }
    let names: Vec<&str> = unexpected.iter().map(AsRef::as_ref).collect();
    Err(Failure::new(format!(
        "{what}: {} applicable checks expected to hold failed: {}",
        names.len(),
        names.join(", ")
    )))
}

/// A `min,max` range given on the command line for a Monte Carlo sweep.
fn range(name: &str, values: &[f64]) -> Result<[f64; 2], Failure> {
    match *values {
        [x] => Ok([x, x]),
        [min, max] if min <= max => Ok([min, max]),
        _ => Err(Failure::input(format!(
            "sweep: --{name}: expected one value or `min,max` with min <= max for --monte-carlo"
        ))),
    }
}

fn variation_set(args: &SweepArgs) -> Result<VariationSet, Failure> {
    Ok(match args.monte_carlo {
        Some(runs) => VariationSet::MonteCarlo {
            runs,
            seed: args.seed,
            payload: range("payload", &args.payload)?,
            length: range("length", &args.length)?,
            d0: range("d0", &args.d0)?,
            stiffness: range("stiffness", &args.stiffness)?,
            damping: range("damping", &args.damping)?,
        },
        None => VariationSet::Grid {
            payload: args.payload.clone(),
            length: args.length.clone(),
            d0: args.d0.clone(),
            stiffness: args.stiffness.clone(),
            damping: args.damping.clone(),
        },
    })
}

/// One entry per worker of a sweep: its runs, the wall time it was busy and, where the kernel
/// keeps them, its time on a CPU and waiting for one (s).
fn worker_timings(workers: &[WorkerTiming]) -> String {
    let entries: Vec<String> = workers
        .iter()
        .map(|w| {
            let schedule = w.schedstat.map_or_else(String::new, |s| {
                format!(
                    " (on a CPU {:.3} s, waiting for one {:.3} s)",
                    s.on_cpu.as_secs_f64(),
                    s.waiting.as_secs_f64()
                )
            });
            format!(
                "{} runs busy {:.3} s{schedule}",
                w.runs,
                w.busy.as_secs_f64()
            )
        })
        .collect();
    entries.join("; ")
}

/// The most worker threads `sweep --threads` takes.
const MAX_THREADS: usize = 256;

fn sweep(args: SweepArgs) -> Result<(), Failure> {
    let input = |f: Failure| Failure::input(f.message);
    let mut base =
        base_scenario(args.config.as_deref(), args.scenario.as_deref()).map_err(input)?;
    if let Some(step) = args.step {
        base.step = step;
    }
    apply(&mut base, &args.overrides).map_err(input)?;
    let set = variation_set(&args)?;
    // Counted before any variation is made: a set too large to hold is refused, not built.
    let runs = set.count().saturating_mul(args.repeat as u128);
    if runs == 0 {
        return Err(Failure::input(
            "sweep: no runs (an empty list or --repeat 0)".into(),
        ));
    }
    check_run_count(runs).map_err(Failure::input)?;
    if let Some(threads) = args.threads.filter(|&n| n > MAX_THREADS) {
        return Err(Failure::input(format!(
            "sweep: --threads {threads}: at most {MAX_THREADS} (each worker opens its own pair \
             of FMUs)"
        )));
    }
    let variations: Vec<_> = std::iter::repeat_n(set.variations(), args.repeat)
        .flatten()
        .collect();
    api::check_variations(&base, &variations).map_err(|e| Failure::input(e.to_string()))?;
    // A folder the summary could not be written into is refused before the first run.
    report::atomic::check_output_folder(&args.out).map_err(|e| Failure::input(e.to_string()))?;
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = progress_bar(&base.name);
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs ({eta})") {
        bar.set_style(style);
    }
    bar.set_length(variations.len() as u64);
    let done = || bar.inc(1);
    let outcome = run_sweep(&base, &variations, threads, &done)?;
    bar.finish_and_clear();
    write_summary(&args.out, "sweep", &outcome.rows)?;
    let failed = outcome.rows.iter().filter(|r| r.error.is_some()).count();
    let unexpected = outcome
        .rows
        .iter()
        .filter(|r| r.unexpected_failures > 0)
        .count();
    outln!(
        "{}: {} runs on {} threads in {:.3} s ({:.2} runs/s), {failed} failed, {unexpected} with \
         checks expected to hold failing",
        base.name,
        outcome.rows.len(),
        outcome.threads,
        outcome.elapsed.as_secs_f64(),
        outcome.runs_per_second()
    );
    let held_all = outcome
        .rows
        .iter()
        .filter(|r| r.error.is_none() && r.checks_total > 0 && r.checks_held == r.checks_total)
        .count();
    outln!("{held_all} of {} runs held every check", outcome.rows.len());
    outln!("workers: {}", worker_timings(&outcome.workers));
    outln!("summary: {}", args.out.join("sweep.csv").display());
    if failed + unexpected > 0 {
        return Err(Failure::new(format!(
            "sweep: {failed} runs failed and {unexpected} had checks expected to hold failing \
             (rows in {})",
            args.out.join("sweep.csv").display()
        )));
    }
    Ok(())
}

fn export_ssp(args: &ExportSspArgs) -> Result<(), Failure> {
    let path = Path::new(&args.scenario);
    let system = if path.is_file() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Failure::new(format!("{}: cannot read: {e}", path.display())))?;
        if system::is_system_json(&text) {
            System::from_json(&text, path)?
        } else {
            System::try_from_scenario(&cosim_runner::scenario::Scenario::from_json(&text, path)?)?
        }
    } else {
        System::try_from_scenario(&api::load_scenario(ScenarioSource::Builtin(Some(
            &args.scenario,
        )))?)?
    };
    ssp::write_ssp(&system, &args.out)?;
    outln!("wrote {}", args.out.display());
    Ok(())
}

fn list() -> Result<(), Failure> {
    for scenario in builtin::matrix() {
        let default = if scenario.name == builtin::DEFAULT_SCENARIO {
            " (default)"
        } else {
            ""
        };
        outln!("{}{default}\n    {}", scenario.name, scenario.description);
    }
    Ok(())
}

fn inspect(file: &Path) -> Result<(), Failure> {
    let fmu = Fmu::open(file)?;
    let md = fmu.model_description();
    outln!(
        "model: {} (FMI {}, GUID {})",
        md.model_name,
        md.fmi_version,
        md.guid
    );
    if let Some(description) = &md.description {
        outln!("description: {description}");
    }
    if let Some(cs) = &md.co_simulation {
        outln!("Co-Simulation: modelIdentifier {}", cs.model_identifier);
        for (name, value) in cs.capabilities() {
            outln!("  {name} = {value}");
        }
        outln!(
            "  maxOutputDerivativeOrder = {}",
            cs.max_output_derivative_order
        );
    }
    outln!("variables ({}):", md.model_variables.len());
    outln!(
        "  {:<20} {:>5} {:<20} {:<11} {:<8} {:<9} start",
        "name",
        "vr",
        "causality",
        "variability",
        "type",
        "unit"
    );
    for v in &md.model_variables {
        let (unit, start) = match &v.kind {
            VariableKind::Real { unit, start, .. } => (unit.clone(), start.map(|x| x.to_string())),
            VariableKind::Integer { start, .. } | VariableKind::Enumeration { start, .. } => {
                (None, start.map(|x| x.to_string()))
            }
            VariableKind::Boolean { start, .. } => (None, start.map(|x| x.to_string())),
            VariableKind::String { start, .. } => (None, start.clone()),
        };
        outln!(
            "  {:<20} {:>5} {:<20} {:<11} {:<8} {:<9} {}",
            v.name,
            v.value_reference,
            v.causality.to_string(),
            format!("{:?}", v.variability).to_lowercase(),
            v.kind.base_type().to_string(),
            unit.unwrap_or_else(|| "-".into()),
            start.unwrap_or_else(|| "-".into())
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Coupling, CouplingArg};
    use clap::ValueEnum;

    #[test]
    fn every_coupling_value_of_the_cli_is_the_scenario_files_name_of_its_coupling() {
        let names: Vec<(String, String)> = CouplingArg::value_variants()
            .iter()
            .map(|arg| {
                let cli = arg
                    .to_possible_value()
                    .map(|v| v.get_name().to_string())
                    .unwrap_or_default();
                let coupling = Coupling::from(*arg);
                let json = serde_json::to_value(coupling)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default();
                assert_eq!(coupling.to_string(), json);
                (cli, json)
            })
            .collect();
        assert_eq!(
            names,
            [
                ("gauss-seidel".to_string(), "gauss-seidel".to_string()),
                ("jacobi".to_string(), "jacobi".to_string())
            ]
        );
    }
}

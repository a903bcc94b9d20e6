//! The result files of a general system run: `results.csv` and `report.html` always
//! ([`crate::report::system`]: a plot per recorded variable, per instance), and with
//! plant-side checks `verification.json`, each atomically (staged under a temporary name, then
//! moved into place), in one folder synced once at the end. `results.csv` is
//! either streamed while the system runs (a [`StreamedResults`] as the sink of
//! [`super::run_system_into`], then [`finish_system_run`]) or written from rows held in
//! memory ([`write_system_run`]); the files are the same byte for byte.

use std::fs;
use std::path::{Path, PathBuf};

use crate::master::output::{
    OutputError, StreamedResults, REPORT_HTML, RESULTS_CSV, VERIFICATION_JSON,
};
use crate::report::atomic::{sync_folder_of, StagedFile};
use crate::report::provenance::{now, FmuProvenance, GIT_REVISION, VERSION};
use crate::report::system::{system_report_html, PlantSideReport, ReportedInstance, SystemReport};
use crate::report::{self, Provenance, ReportError, Series};

use super::checks::PLANT_MODEL;
use super::run::SystemOutput;
use super::System;

/// The provenance of a system run with checks: the `FlexibleLink` instance as the plant and
/// the instance driving it (or none) as the controller.
pub fn provenance(
    system: &System,
    output: &SystemOutput,
    plant: usize,
    controller: Option<usize>,
) -> Provenance {
    let fmu = |i: Option<usize>| match i {
        Some(i) => FmuProvenance {
            path: system.instances[i].fmu.display().to_string(),
            model_name: output.model_names[i].clone(),
            guid: output.guids[i].clone(),
        },
        None => FmuProvenance {
            path: String::new(),
            model_name: String::new(),
            guid: String::new(),
        },
    };
    Provenance {
        command_line: crate::report::provenance::command_line(),
        version: VERSION.to_string(),
        git_revision: GIT_REVISION.to_string(),
        date: now(),
        plant: fmu(Some(plant)),
        controller: fmu(controller),
        coupling: system.coupling.to_string(),
        step: system.step,
        start: system.start,
        stop: system.stop,
        output_interval: system.output_interval.unwrap_or(system.step),
        changed_parameters: Vec::new(),
    }
}

/// Writes the result files of `output`, whose rows are in `output.rows`, into `dir` (created
/// if needed); returns the files written.
pub fn write_system_run(
    dir: &Path,
    system: &System,
    output: &SystemOutput,
) -> Result<Vec<PathBuf>, OutputError> {
    fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let series = Series {
        columns: &output.columns,
        rows: &output.rows,
        recorded: output.rows.len(),
    };
    let csv = dir.join(RESULTS_CSV);
    report::write_results_csv(&csv, &series)?;
    let mut written = vec![csv];
    written.extend(stage_checks_and_report(dir, system, output, &series)?.persist()?);
    Ok(written)
}

/// Moves the `results.csv` that `results` streamed into `dir` into place and writes the other
/// result files of `output` (the report's plots from the rows `results` kept); returns the
/// files written. As for a scenario ([`StreamedResults::finish`]), `verification.json` and
/// `report.html` are rendered, written and synced under temporary names while the formatting
/// thread writes and syncs the last rows; then the files are moved into place in the order
/// `results.csv`, `verification.json`, `report.html`, and their folder is synced once.
pub fn finish_system_run(
    mut results: StreamedResults,
    dir: &Path,
    system: &System,
    output: &SystemOutput,
) -> Result<Vec<PathBuf>, OutputError> {
    let (rows, recorded) = results.close_results()?;
    let series = Series {
        columns: &output.columns,
        rows: &rows,
        recorded,
    };
    let staged = stage_checks_and_report(dir, system, output, &series)?;
    // SIGINT or SIGTERM from here on waits until every file is in place.
    let _publishing = crate::import::cleanup::publishing();
    results.move_results_into_place()?;
    let mut written = vec![dir.join(RESULTS_CSV)];
    written.extend(staged.persist()?);
    Ok(written)
}

/// `report.html` and, with plant-side checks, `verification.json` of a system run, written and
/// synced under temporary names, not yet in place (dropped, they leave nothing).
struct StagedSystemFiles {
    /// `verification.json` and its path, with plant-side checks.
    json: Option<(StagedFile, PathBuf)>,
    report: StagedFile,
    report_path: PathBuf,
}

impl StagedSystemFiles {
    /// Moves `verification.json` (if any), then `report.html` into place and syncs their
    /// folder once (with any rename into it before, `results.csv`'s); returns their paths.
    fn persist(self) -> Result<Vec<PathBuf>, OutputError> {
        let mut written = Vec::new();
        if let Some((json, path)) = self.json {
            json.persist()?;
            written.push(path);
        }
        self.report.persist()?;
        sync_folder_of(&self.report_path)?;
        written.push(self.report_path);
        Ok(written)
    }
}

/// Renders `report.html` (plots from `series`) and, with plant-side checks,
/// `verification.json` of `dir`, and stages them ([`StagedFile`]).
fn stage_checks_and_report(
    dir: &Path,
    system: &System,
    output: &SystemOutput,
    series: &Series,
) -> Result<StagedSystemFiles, OutputError> {
    let mut json = None;
    let checks = match (&output.verification, output.plant_side) {
        (Some(verification), Some((plant, controller))) => {
            let provenance = provenance(system, output, plant, controller);
            let path = dir.join(VERIFICATION_JSON);
            let text = report::json::verification_json(&system.name, verification, &provenance)
                .map_err(|source| ReportError::Json {
                    path: path.clone(),
                    source,
                })?;
            json = Some((StagedFile::write(&path, &text)?, path));
            Some((verification, plant, controller))
        }
        _ => None,
    };
    let description = match checks {
        Some((_, plant, _)) => format!(
            "{} General system of {} FMUs ({PLANT_MODEL} instance \"{}\"), {} coupling, h = {} \
             s, from {} s to {} s, step order {}.",
            system.description,
            system.instances.len(),
            system.instances[plant].name,
            system.coupling,
            system.step,
            system.start,
            system.stop,
            output.order.join(", ")
        ),
        None => format!(
            "{} General system of {} FMUs, {} coupling, h = {} s, from {} s to {} s, step order \
             {}.",
            system.description,
            system.instances.len(),
            system.coupling,
            system.step,
            system.start,
            system.stop,
            output.order.join(", ")
        ),
    };
    let instances: Vec<ReportedInstance> = system
        .instances
        .iter()
        .enumerate()
        .map(|(i, spec)| ReportedInstance {
            name: spec.name.clone(),
            model_name: output.model_names[i].clone(),
            fmu: spec.fmu.display().to_string(),
            guid: output.guids[i].clone(),
        })
        .collect();
    let torque_input = checks.map(|(_, plant, _)| format!("{}.u", system.instances[plant].name));
    let torque = system
        .connections
        .iter()
        .find(|[_, to]| Some(to) == torque_input.as_ref())
        .map(|[from, _]| from.as_str());
    let reference = checks
        .and_then(|(_, _, controller)| controller)
        .map(|c| format!("{}.theta_d", system.instances[c].name))
        .filter(|name| series.column_index(name).is_some());
    let coupling = system.coupling.to_string();
    let html = dir.join(REPORT_HTML);
    let report = SystemReport {
        name: &system.name,
        description: description.trim_start(),
        instances: &instances,
        order: &output.order,
        coupling: &coupling,
        step: system.step,
        start: system.start,
        stop: system.stop,
        output_interval: system.output_interval.unwrap_or(system.step),
        plant_side: checks.map(|(verification, plant, _)| PlantSideReport {
            verification,
            plant: &system.instances[plant].name,
            torque,
            reference: reference.as_deref(),
            declared_reference: system.reference.as_ref(),
        }),
    };
    series.validate(&html)?;
    let staged = StagedFile::write(&html, system_report_html(&report, series).as_bytes())?;
    Ok(StagedSystemFiles {
        json,
        report: staged,
        report_path: html,
    })
}

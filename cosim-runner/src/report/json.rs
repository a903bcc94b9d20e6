//! `verification.json`: the verdict of one run.
//!
//! # Schema (`"schema": "cosim-runner/verification/1"`), also in `SCHEMA.md`
//!
//! ```text
//! {
//!   "schema": "cosim-runner/verification/1",
//!   "scenario": string,
//!   "summary": {
//!     "checks": int, "held": int, "failed": int, "not_applicable": int,
//!     "as_expected": bool,                 // every applicable check's held == expected_to_hold
//!     "unexpected_failures": [string],     // expected to hold, did not
//!     "unexpected_passes": [string]        // expected to fail, held
//!   },
//!   "settings": {                          // VerifierSettings
//!     "law": "Collocated" | "Paper" | "TipRate",
//!     "lambda", "lambda2", "k", "k2", "eps_e", "eps_s", "phi_b", "step",
//!     "decrease_tolerance", "rate_tolerance", "settle_time", "tracking_tolerance": number,
//!     "expectations": { check name: bool }
//!   },
//!   "checks": [ {
//!     "name": string,                      // lyapunov_decrease, finite_time_rate,
//!                                          // reaching_time, sliding_time, s_consistency,
//!                                          // tracking_bounded
//!     "description": string,               // the inequality and its tolerance
//!     "applicable": bool,                  // false: a variable it reads is absent
//!     "expected_to_hold": bool, "held": bool,
//!     "figures": { string: number|null },
//!     "violations": [ { "t": number, "values": { string: number|null },
//!                       "margin": number|null } ],   // the first 100; margin = lhs - rhs > 0
//!     "violation_count": int               // all of them
//!   } ],
//!   "figures": { string: number|null },    // summary figures (crate::verify docs)
//!   "provenance": {                        // what produced the files (report::provenance)
//!     "command_line": [string], "version": string, "git_revision": string,
//!     "date": string,                      // UTC, RFC 3339
//!     "plant", "controller": { "path": string, "model_name": string, "guid": string },
//!     "coupling": "gauss-seidel" | "jacobi",
//!     "step", "start", "stop", "output_interval": number,
//!     "changed_parameters": [ { "fmu": "plant" | "controller", "name": string,
//!                               "value": number|bool, "start": number|bool|null } ]
//!   }
//! }
//! ```
//!
//! Numbers are shortest round-trip decimals; a non-finite value (an
//! infinite bound, a phase never reached, a diverged run) is `null`.

use std::path::Path;

use serde::Serialize;

use super::atomic::write_atomically;
use super::error::ReportError;
use super::provenance::Provenance;
use crate::verify::{Check, Verification, VerifierSettings};

/// Identifier of the schema above.
pub const SCHEMA: &str = "cosim-runner/verification/1";

#[derive(Serialize)]
struct Summary<'a> {
    checks: usize,
    held: usize,
    failed: usize,
    not_applicable: usize,
    as_expected: bool,
    unexpected_failures: Vec<&'a str>,
    unexpected_passes: Vec<&'a str>,
}

#[derive(Serialize)]
struct Document<'a> {
    schema: &'static str,
    scenario: &'a str,
    summary: Summary<'a>,
    settings: &'a VerifierSettings,
    checks: &'a [Check],
    figures: &'a std::collections::BTreeMap<String, f64>,
    provenance: &'a Provenance,
}

fn names(list: Vec<&Check>) -> Vec<&str> {
    list.into_iter().map(|c| c.name.as_str()).collect()
}

/// The JSON document of `verification` and `provenance` (schema in the module docs).
pub fn verification_json(
    scenario_name: &str,
    verification: &Verification,
    provenance: &Provenance,
) -> Result<Vec<u8>, serde_json::Error> {
    let held = verification.checks.iter().filter(|c| c.held).count();
    let not_applicable = verification.not_applicable().len();
    let document = Document {
        schema: SCHEMA,
        scenario: scenario_name,
        summary: Summary {
            checks: verification.checks.len(),
            held,
            failed: verification.checks.len() - held - not_applicable,
            not_applicable,
            as_expected: verification.checks.iter().all(Check::as_expected),
            unexpected_failures: names(verification.unexpected_failures()),
            unexpected_passes: names(verification.unexpected_passes()),
        },
        settings: &verification.settings,
        checks: &verification.checks,
        figures: &verification.figures,
        provenance,
    };
    let mut bytes = serde_json::to_vec_pretty(&document)?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// Writes `verification.json` for `scenario_name` atomically to `path`.
pub fn write_verification_json(
    path: &Path,
    scenario_name: &str,
    verification: &Verification,
    provenance: &Provenance,
) -> Result<(), ReportError> {
    let bytes = verification_json(scenario_name, verification, provenance).map_err(|source| {
        ReportError::Json {
            path: path.to_path_buf(),
            source,
        }
    })?;
    write_atomically(path, &bytes)
}

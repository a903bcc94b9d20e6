//! Writing a [`System`] as an SSP 1.0 archive that fmpy's `simulate_ssp` loads: every FMU
//! under `resources/`, `SystemStructure.ssd` with one component per instance (connectors for
//! the connected variables and the parameters), the connections, a system-level parameter
//! binding to `resources/parameters.ssv` (names `instance.variable`), the `DefaultExperiment`
//! and the runner's settings in the annotation [`super::ANNOTATION_TYPE`].

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::os::unix::fs::PermissionsExt as _;
use std::path::Path;

use zip::write::SimpleFileOptions;

use crate::import::{BaseType, Causality, ModelDescription};
use crate::report::provenance::{model_description, VERSION};
use crate::scenario::ParameterValue;
use crate::system::{split_endpoint, System};

use super::xml::escape;
use super::{RunnerSettings, SspError, ANNOTATION_TYPE, SYSTEM_STRUCTURE};

/// The parameter file of an exported system.
pub const PARAMETERS_SSV: &str = "resources/parameters.ssv";

const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// `ssc:Real`, `ssc:Integer` or `ssc:Boolean` of a base type (`None` for the others).
fn type_name(base: BaseType) -> Option<&'static str> {
    match base {
        BaseType::Real => Some("Real"),
        BaseType::Integer | BaseType::Enumeration => Some("Integer"),
        BaseType::Boolean => Some("Boolean"),
        BaseType::String => None,
    }
}

/// A parameter value as an SSV value of `ty` (shortest round-trip decimal for Real).
fn ssv_value(ty: &str, value: ParameterValue) -> String {
    match (ty, value) {
        (_, ParameterValue::Bool(b)) => b.to_string(),
        ("Integer", ParameterValue::Number(x)) => format!("{x:.0}"),
        (_, ParameterValue::Number(x)) => format!("{x:?}"),
    }
}

/// The SSD and SSV texts of `system`, with `descriptions` one model description per instance.
fn documents(
    system: &System,
    descriptions: &[ModelDescription],
    sources: &[String],
) -> Result<(String, String), SspError> {
    let invalid = |message: String| SspError::Invalid {
        file: system.instances[0].fmu.clone(),
        message,
    };
    // Connector name -> kind and type, per instance.
    let mut connectors: Vec<BTreeMap<String, (&'static str, &'static str)>> =
        vec![BTreeMap::new(); system.instances.len()];
    let index = |name: &str| system.instances.iter().position(|i| i.name == name);
    for [from, to] in &system.connections {
        for (endpoint, kind) in [(from, "output"), (to, "input")] {
            let (instance, variable) = split_endpoint(endpoint)
                .and_then(|(i, v)| Some((index(i)?, v)))
                .ok_or_else(|| invalid(format!("connection {from} -> {to}: \"{endpoint}\" is not \"instance.variable\" of an instance")))?;
            let ty = descriptions[instance]
                .variable(variable)
                .and_then(|v| type_name(v.kind.base_type()))
                .ok_or_else(|| invalid(format!("connection {from} -> {to}: {endpoint} is not a Real, Integer or Boolean variable")))?;
            connectors[instance].insert(variable.to_string(), (kind, ty));
        }
    }
    let mut ssv_parameters = String::new();
    for (i, spec) in system.instances.iter().enumerate() {
        for (name, value) in &spec.parameters {
            let variable = descriptions[i].variable(name).ok_or_else(|| {
                invalid(format!(
                    "instance \"{}\": parameter \"{name}\" is not a variable of model \"{}\"",
                    spec.name, descriptions[i].model_name
                ))
            })?;
            let ty = type_name(variable.kind.base_type()).ok_or_else(|| {
                invalid(format!(
                    "instance \"{}\": parameter \"{name}\" is a String",
                    spec.name
                ))
            })?;
            let kind = if variable.causality == Causality::Input {
                "input"
            } else {
                "parameter"
            };
            connectors[i].entry(name.clone()).or_insert((kind, ty));
            let _ = writeln!(
                ssv_parameters,
                "    <ssv:Parameter name=\"{}\"><ssv:{ty} value=\"{}\"/></ssv:Parameter>",
                escape(&format!("{}.{name}", spec.name)),
                ssv_value(ty, *value)
            );
        }
    }
    let ssv = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet xmlns:ssv=\"{SSV_NS}\" \
         version=\"1.0\" name=\"{}\">\n  <ssv:Parameters>\n{ssv_parameters}  </ssv:Parameters>\n\
         </ssv:ParameterSet>\n",
        escape(&system.name)
    );
    let settings = RunnerSettings {
        step: system.step,
        coupling: system.coupling,
        output_interval: system.output_interval,
        order: system.order.clone(),
        record: system.record.clone(),
        reference: system.reference,
        bounds: system.bounds,
        checks: system.checks.clone(),
        settle_time: system.settle_time,
    };
    let json = serde_json::to_string(&settings).map_err(|e| invalid(format!("settings: {e}")))?;
    let mut ssd = String::new();
    let _ = write!(
        ssd,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription \
         xmlns:ssd=\"{SSD_NS}\" xmlns:ssc=\"{SSC_NS}\" version=\"1.0\" name=\"{name}\" \
         generationTool=\"cosim-runner {VERSION}\">\n  <ssd:System name=\"{name}\" \
         description=\"{description}\">\n",
        name = escape(&system.name),
        description = escape(&system.description)
    );
    if !ssv_parameters.is_empty() {
        let _ = writeln!(
            ssd,
            "    <ssd:ParameterBindings>\n      <ssd:ParameterBinding source=\"{PARAMETERS_SSV}\"/>\n    </ssd:ParameterBindings>"
        );
    }
    ssd.push_str("    <ssd:Elements>\n");
    for (i, spec) in system.instances.iter().enumerate() {
        let _ = writeln!(
            ssd,
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\" implementation=\"CoSimulation\">",
            escape(&spec.name),
            escape(&sources[i])
        );
        if !connectors[i].is_empty() {
            ssd.push_str("        <ssd:Connectors>\n");
            for (name, (kind, ty)) in &connectors[i] {
                let _ = writeln!(
                    ssd,
                    "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{ty}/></ssd:Connector>",
                    escape(name)
                );
            }
            ssd.push_str("        </ssd:Connectors>\n");
        }
        ssd.push_str("      </ssd:Component>\n");
    }
    ssd.push_str("    </ssd:Elements>\n");
    if !system.connections.is_empty() {
        ssd.push_str("    <ssd:Connections>\n");
        for [from, to] in &system.connections {
            // Both split above.
            if let (Some((a, y)), Some((b, u))) = (split_endpoint(from), split_endpoint(to)) {
                let _ = writeln!(
                    ssd,
                    "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
                    escape(a),
                    escape(y),
                    escape(b),
                    escape(u)
                );
            }
        }
        ssd.push_str("    </ssd:Connections>\n");
    }
    let _ = write!(
        ssd,
        "  </ssd:System>\n  <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\"/>\n  \
         <ssd:Annotations>\n    <ssc:Annotation type=\"{ANNOTATION_TYPE}\">\n      \
         <cr:Settings xmlns:cr=\"urn:cosim-runner\" json=\"{}\"/>\n    </ssc:Annotation>\n  \
         </ssd:Annotations>\n</ssd:SystemStructureDescription>\n",
        system.start,
        system.stop,
        escape(&json)
    );
    Ok((ssd, ssv))
}

/// Writes `system` as the SSP archive `out` (replaced atomically: written beside it, then
/// renamed).
pub fn write_ssp(system: &System, out: &Path) -> Result<(), SspError> {
    system
        .validate()
        .map_err(|(field, reason)| SspError::Invalid {
            file: out.to_path_buf(),
            message: format!("system \"{}\": {field}: {reason}", system.name),
        })?;
    let mut descriptions = Vec::with_capacity(system.instances.len());
    let mut sources = Vec::with_capacity(system.instances.len());
    for spec in &system.instances {
        let description = model_description(&spec.fmu).map_err(|e| SspError::Invalid {
            file: spec.fmu.clone(),
            message: e.to_string(),
        })?;
        descriptions.push(description);
        sources.push(format!("resources/{}.fmu", spec.name));
    }
    let (ssd, ssv) = documents(system, &descriptions, &sources)?;
    let io = |source| SspError::Io {
        file: out.to_path_buf(),
        source,
    };
    let zip_error = |e: zip::result::ZipError| SspError::Io {
        file: out.to_path_buf(),
        source: std::io::Error::other(e),
    };
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(io)?;
    let staging = tempfile::NamedTempFile::new_in(parent).map_err(io)?;
    let mut zip = zip::ZipWriter::new(staging.reopen().map_err(io)?);
    let options = SimpleFileOptions::default();
    zip.start_file(SYSTEM_STRUCTURE, options)
        .map_err(zip_error)?;
    zip.write_all(ssd.as_bytes()).map_err(io)?;
    if system.instances.iter().any(|i| !i.parameters.is_empty()) {
        zip.start_file(PARAMETERS_SSV, options).map_err(zip_error)?;
        zip.write_all(ssv.as_bytes()).map_err(io)?;
    }
    for (spec, source) in system.instances.iter().zip(&sources) {
        let bytes = fs::read(&spec.fmu).map_err(|source| SspError::Io {
            file: spec.fmu.clone(),
            source,
        })?;
        // An FMU is already compressed: stored as it is.
        let stored =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
        zip.start_file(source, stored).map_err(zip_error)?;
        zip.write_all(&bytes).map_err(io)?;
    }
    zip.finish().map_err(zip_error)?.sync_all().map_err(io)?;
    // Readable like any file written by the user (a temporary file is created 0600).
    fs::set_permissions(staging.path(), fs::Permissions::from_mode(0o644)).map_err(io)?;
    staging.persist(out).map_err(|e| io(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_as_text() {
        assert_eq!(ssv_value("Real", ParameterValue::Number(0.1)), "0.1");
        assert_eq!(ssv_value("Real", ParameterValue::Number(1.0)), "1.0");
        assert_eq!(ssv_value("Integer", ParameterValue::Number(3.0)), "3");
        assert_eq!(ssv_value("Boolean", ParameterValue::Bool(true)), "true");
        let x = 0.1 * 0.7597 * 0.22;
        assert_eq!(
            ssv_value("Real", ParameterValue::Number(x))
                .parse::<f64>()
                .unwrap(),
            x
        );
    }
}

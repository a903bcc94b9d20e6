//! Reading an SSP 1.0 archive into a [`System`] (what is read and refused: [`crate::ssp`]).

use std::collections::BTreeMap;
use std::fs;
use std::path::{Component as PathPart, Path, PathBuf};

use crate::import::archive::{extract_requiring, ExtractedArchive};
use crate::import::{ExtractLimits, Fmu};
use crate::scenario::{default_stop, ParameterValue};
use crate::system::{InstanceSpec, System};

use super::xml::{self, Node};
use super::{RunnerSettings, SspError, ANNOTATION_TYPE, SYSTEM_STRUCTURE};

/// Largest `.ssd` or `.ssv` file read (bytes).
const MAX_XML_BYTES: u64 = 64 << 20;

/// An SSP archive read into a system whose FMU paths point into the extracted archive, which
/// lives as long as this value; the FMUs are opened (and checked) once.
pub struct SspSystem {
    /// The system the archive describes, with each instance's `fmu` inside the extracted
    /// archive.
    pub system: System,
    /// The opened FMUs, one per instance, in order.
    pub fmus: Vec<Fmu>,
    _extracted: ExtractedArchive,
}

/// Names the file and line of an error.
struct Located<'a> {
    file: &'a str,
}

impl Located<'_> {
    fn at(&self, line: usize, message: String) -> SspError {
        SspError::At {
            file: self.file.to_string(),
            line,
            message,
        }
    }

    fn required<'n>(&self, node: &'n Node, key: &str) -> Result<&'n str, SspError> {
        node.attribute(key)
            .ok_or_else(|| self.at(node.line, format!("<{}> has no attribute {key}", node.name)))
    }
}

/// A relative path inside the archive (no `..`, not absolute, no URI scheme), or why not.
fn inside(source: &str) -> Result<PathBuf, String> {
    if source.contains("://") || source.starts_with("file:") {
        return Err(format!(
            "source \"{source}\" is a URI, only paths inside the archive are read"
        ));
    }
    let path = Path::new(source);
    for part in path.components() {
        match part {
            PathPart::Normal(_) | PathPart::CurDir => {}
            PathPart::ParentDir => {
                return Err(format!("source \"{source}\" escapes the archive with '..'"))
            }
            PathPart::RootDir | PathPart::Prefix(_) => {
                return Err(format!("source \"{source}\" is an absolute path"))
            }
        }
    }
    if source.contains('\\') || source.is_empty() {
        return Err(format!(
            "source \"{source}\" is not a relative path with '/'"
        ));
    }
    Ok(path.to_path_buf())
}

fn read_text(path: &Path) -> Result<String, SspError> {
    let size = fs::metadata(path)
        .map_err(|source| SspError::Io {
            file: path.to_path_buf(),
            source,
        })?
        .len();
    if size > MAX_XML_BYTES {
        return Err(SspError::Invalid {
            file: path.to_path_buf(),
            message: format!("is {size} bytes, more than the limit of {MAX_XML_BYTES}"),
        });
    }
    fs::read_to_string(path).map_err(|source| SspError::Io {
        file: path.to_path_buf(),
        source,
    })
}

fn parse_file(text: &str, loc: &Located<'_>) -> Result<Node, SspError> {
    xml::parse(text).map_err(|e| loc.at(e.line, e.message))
}

/// The parameters of an `ssv:ParameterSet` element, names with `prefix` removed.
fn parameter_set(
    set: &Node,
    prefix: &str,
    loc: &Located<'_>,
) -> Result<Vec<(String, ParameterValue, usize)>, SspError> {
    if set.name != "ParameterSet" {
        return Err(loc.at(
            set.line,
            format!("<{}> is not an ssv:ParameterSet", set.name),
        ));
    }
    let mut out = Vec::new();
    for parameters in set.children("Parameters") {
        for p in parameters.children("Parameter") {
            let name = loc.required(p, "name")?;
            let Some(name) = name.strip_prefix(prefix) else {
                return Err(loc.at(
                    p.line,
                    format!("parameter \"{name}\" does not start with the binding's prefix \"{prefix}\""),
                ));
            };
            let value = p
                .children
                .first()
                .ok_or_else(|| loc.at(p.line, format!("parameter \"{name}\" has no value")))?;
            let text = loc.required(value, "value")?;
            let bad = || {
                loc.at(
                    value.line,
                    format!(
                        "parameter \"{name}\": \"{text}\" is not a valid {}",
                        value.name
                    ),
                )
            };
            let parsed = match value.name.as_str() {
                "Real" => ParameterValue::Number(text.trim().parse::<f64>().map_err(|_| bad())?),
                "Integer" => ParameterValue::Number(f64::from(text.trim().parse::<i32>().map_err(|_| bad())?)),
                "Boolean" => match text.trim() {
                    "true" | "1" => ParameterValue::Bool(true),
                    "false" | "0" => ParameterValue::Bool(false),
                    _ => return Err(bad()),
                },
                other => {
                    return Err(loc.at(
                        value.line,
                        format!("parameter \"{name}\" is {other}, only Real, Integer and Boolean values are read"),
                    ))
                }
            };
            out.push((name.to_string(), parsed, p.line));
        }
    }
    Ok(out)
}

/// Every parameter of the `ssd:ParameterBindings` of `element` (names as written, prefix
/// removed), with the file and line each comes from.
fn bindings(
    element: &Node,
    root: &Path,
    archive: &str,
    loc: &Located<'_>,
) -> Result<Vec<(String, ParameterValue, String, usize)>, SspError> {
    let mut out = Vec::new();
    for list in element.children("ParameterBindings") {
        for binding in list.children("ParameterBinding") {
            if binding.child("ParameterMapping").is_some() {
                return Err(loc.at(binding.line, "parameter mappings are not supported".into()));
            }
            if binding.attribute("sourceBase") == Some("component") {
                return Err(loc.at(
                    binding.line,
                    "a parameter binding with sourceBase=\"component\" is not supported".into(),
                ));
            }
            let prefix = binding.attribute("prefix").unwrap_or("");
            if let Some(source) = binding.attribute("source") {
                let relative = inside(source).map_err(|m| loc.at(binding.line, m))?;
                let path = root.join(&relative);
                if !path.is_file() {
                    return Err(loc.at(
                        binding.line,
                        format!("parameter binding source \"{source}\" is not in the archive"),
                    ));
                }
                let file = format!("{archive}!{source}");
                let ssv = Located { file: &file };
                let set = parse_file(&read_text(&path)?, &ssv)?;
                for (name, value, line) in parameter_set(&set, prefix, &ssv)? {
                    out.push((name, value, file.clone(), line));
                }
            }
            for values in binding.children("ParameterValues") {
                for set in &values.children {
                    for (name, value, line) in parameter_set(set, prefix, loc)? {
                        out.push((name, value, loc.file.to_string(), line));
                    }
                }
            }
        }
    }
    Ok(out)
}

/// One `ssd:Component` as read.
struct ComponentSpec {
    name: String,
    fmu: PathBuf,
    /// Connector name -> kind.
    connectors: BTreeMap<String, String>,
    line: usize,
}

/// Reads `archive` (an `.ssp`): extracts it safely, reads `SystemStructure.ssd` and its
/// parameter files, opens every component's FMU and checks every name against the model
/// descriptions. The first problem is returned, naming the file, the line and the culprit.
pub fn read_ssp(archive: &Path) -> Result<SspSystem, SspError> {
    let extracted = extract_requiring(archive, None, &ExtractLimits::default(), SYSTEM_STRUCTURE)?;
    let root_dir = extracted.dir().to_path_buf();
    let archive_name = archive.display().to_string();
    let file = format!("{archive_name}!{SYSTEM_STRUCTURE}");
    let loc = Located { file: &file };
    let ssd = parse_file(&read_text(&root_dir.join(SYSTEM_STRUCTURE))?, &loc)?;
    if ssd.name != "SystemStructureDescription" {
        return Err(loc.at(
            ssd.line,
            format!(
                "the root element is <{}>, not <ssd:SystemStructureDescription>",
                ssd.name
            ),
        ));
    }
    let version = loc.required(&ssd, "version")?;
    if !version.starts_with("1.") {
        return Err(loc.at(ssd.line, format!("SSD version \"{version}\" is not 1.x")));
    }
    let system_node = ssd
        .child("System")
        .ok_or_else(|| loc.at(ssd.line, "there is no <ssd:System>".into()))?;
    let system_name = loc.required(system_node, "name")?.to_string();
    if let Some(dictionaries) = system_node.child("SignalDictionaries") {
        return Err(loc.at(
            dictionaries.line,
            "signal dictionaries are not supported".into(),
        ));
    }
    let mut components: Vec<ComponentSpec> = Vec::new();
    let mut parameters: Vec<(Option<usize>, String, ParameterValue, String, usize)> = Vec::new();
    for elements in system_node.children("Elements") {
        for element in &elements.children {
            match element.name.as_str() {
                "Component" => {}
                "System" => {
                    return Err(loc.at(element.line, "nested systems are not supported".into()))
                }
                other => {
                    return Err(loc.at(
                        element.line,
                        format!("<{other}> elements are not supported"),
                    ))
                }
            }
            let name = loc.required(element, "name")?.to_string();
            if components.iter().any(|c| c.name == name) {
                return Err(loc.at(element.line, format!("component \"{name}\" appears twice")));
            }
            let kind = element
                .attribute("type")
                .unwrap_or("application/x-fmu-sharedlibrary");
            if kind != "application/x-fmu-sharedlibrary" {
                return Err(loc.at(element.line, format!("component \"{name}\" has type \"{kind}\", only FMUs (application/x-fmu-sharedlibrary) are run")));
            }
            let source = loc.required(element, "source")?;
            let relative = inside(source)
                .map_err(|m| loc.at(element.line, format!("component \"{name}\": {m}")))?;
            let fmu = root_dir.join(&relative);
            if !fmu.is_file() {
                return Err(loc.at(
                    element.line,
                    format!("component \"{name}\": source \"{source}\" is not in the archive"),
                ));
            }
            let mut connectors = BTreeMap::new();
            for list in element.children("Connectors") {
                for c in list.children("Connector") {
                    let connector = loc.required(c, "name")?;
                    let kind = loc.required(c, "kind")?;
                    connectors.insert(connector.to_string(), kind.to_string());
                }
            }
            let index = components.len();
            for (pname, value, pfile, line) in bindings(element, &root_dir, &archive_name, &loc)? {
                parameters.push((Some(index), pname, value, pfile, line));
            }
            components.push(ComponentSpec {
                name,
                fmu,
                connectors,
                line: element.line,
            });
        }
    }
    if components.is_empty() {
        return Err(loc.at(
            system_node.line,
            format!("system \"{system_name}\" has no components"),
        ));
    }
    for (pname, value, pfile, line) in bindings(system_node, &root_dir, &archive_name, &loc)? {
        parameters.push((None, pname, value, pfile, line));
    }
    let mut connections = Vec::new();
    for list in system_node.children("Connections") {
        for c in list.children("Connection") {
            if let Some(t) = c
                .children
                .iter()
                .find(|t| t.name.ends_with("Transformation"))
            {
                return Err(loc.at(
                    t.line,
                    format!(
                        "connection transformations (<{}>) are not supported",
                        t.name
                    ),
                ));
            }
            let mut ends = Vec::with_capacity(2);
            for (element_key, connector_key) in [
                ("startElement", "startConnector"),
                ("endElement", "endConnector"),
            ] {
                let connector = loc.required(c, connector_key)?;
                let Some(element) = c.attribute(element_key) else {
                    return Err(loc.at(c.line, format!("connection to the system's own connector \"{connector}\" ({element_key} absent): only connections between components are run")));
                };
                let Some(component) = components.iter().find(|k| k.name == element) else {
                    return Err(loc.at(c.line, format!("dangling connection: {element_key} \"{element}\" is not a component of the system")));
                };
                if !component.connectors.contains_key(connector) {
                    return Err(loc.at(c.line, format!("dangling connection: component \"{element}\" has no connector \"{connector}\"")));
                }
                ends.push(format!("{element}.{connector}"));
            }
            let [from, to]: [String; 2] = ends
                .try_into()
                .map_err(|_| loc.at(c.line, "a connection has two ends".into()))?;
            connections.push([from, to]);
        }
    }
    let experiment = ssd.child("DefaultExperiment");
    let time = |key: &str, default: f64| -> Result<f64, SspError> {
        match experiment.and_then(|e| e.attribute(key).map(|v| (e, v))) {
            Some((e, v)) => v.trim().parse::<f64>().map_err(|_| {
                loc.at(
                    e.line,
                    format!("DefaultExperiment {key}=\"{v}\" is not a number"),
                )
            }),
            None => Ok(default),
        }
    };
    let start = time("startTime", 0.0)?;
    let stop = time("stopTime", default_stop())?;
    let mut settings = None;
    for list in ssd.children("Annotations") {
        for a in list.children("Annotation") {
            if a.attribute("type") != Some(ANNOTATION_TYPE) {
                continue;
            }
            let json = a
                .child("Settings")
                .and_then(|s| s.attribute("json"))
                .ok_or_else(|| {
                    loc.at(
                        a.line,
                        format!("annotation {ANNOTATION_TYPE} has no <Settings json=\"...\"/>"),
                    )
                })?;
            let parsed: RunnerSettings = serde_json::from_str(json)
                .map_err(|e| loc.at(a.line, format!("annotation {ANNOTATION_TYPE}: {e}")))?;
            settings = Some(parsed);
        }
    }
    let mut fmus = Vec::with_capacity(components.len());
    for component in &components {
        // An FMU that cannot be opened is named as the archive's entry and located at its
        // component, not by the temporary folder it was extracted into (gone once this returns).
        let fmu = Fmu::open(&component.fmu).map_err(|error| {
            let entry = component
                .fmu
                .strip_prefix(&root_dir)
                .unwrap_or(&component.fmu);
            let message = error.to_string().replace(
                &component.fmu.display().to_string(),
                &format!("{archive_name}!{}", entry.display()),
            );
            loc.at(
                component.line,
                format!("component \"{}\": {message}", component.name),
            )
        })?;
        for (connector, kind) in &component.connectors {
            if fmu.variable(connector).is_none() {
                return Err(loc.at(component.line, format!(
                    "component \"{}\": {kind} connector \"{connector}\" is not a variable of model \"{}\"",
                    component.name,
                    fmu.model_description().model_name
                )));
            }
        }
        fmus.push(fmu);
    }
    let mut instance_parameters: Vec<BTreeMap<String, ParameterValue>> =
        vec![BTreeMap::new(); components.len()];
    for (owner, name, value, pfile, line) in parameters {
        let (index, variable) = match owner {
            Some(index) => (index, name.as_str()),
            None => {
                let resolved = name.split_once('.').and_then(|(element, variable)| {
                    components
                        .iter()
                        .position(|c| c.name == element)
                        .map(|i| (i, variable))
                });
                resolved.ok_or_else(|| SspError::At {
                    file: pfile.clone(),
                    line,
                    message: format!("parameter binding \"{name}\" does not name a component (\"component.variable\")"),
                })?
            }
        };
        if fmus[index].variable(variable).is_none() {
            return Err(SspError::At {
                file: pfile,
                line,
                message: format!(
                    "parameter binding \"{name}\": component \"{}\" (model \"{}\") has no variable \"{variable}\"",
                    components[index].name,
                    fmus[index].model_description().model_name
                ),
            });
        }
        instance_parameters[index].insert(variable.to_string(), value);
    }
    let step = match &settings {
        Some(s) => s.step,
        None => fmus
            .iter()
            .find_map(|f| f.model_description().default_experiment.as_ref()?.step_size)
            .ok_or_else(|| SspError::Invalid {
                file: archive.to_path_buf(),
                message: format!("no communication step: neither the annotation {ANNOTATION_TYPE} nor a component's DefaultExperiment stepSize gives one"),
            })?,
    };
    let settings = settings.unwrap_or(RunnerSettings {
        step,
        coupling: Default::default(),
        output_interval: None,
        order: None,
        record: Vec::new(),
        reference: None,
        bounds: Default::default(),
        checks: Default::default(),
        settle_time: None,
    });
    let system = System {
        name: system_name,
        description: system_node
            .attribute("description")
            .unwrap_or("")
            .to_string(),
        instances: components
            .into_iter()
            .zip(instance_parameters)
            .map(|(c, parameters)| InstanceSpec {
                name: c.name,
                fmu: c.fmu,
                parameters,
            })
            .collect(),
        connections,
        order: settings.order,
        start,
        stop,
        step,
        coupling: settings.coupling,
        output_interval: settings.output_interval,
        record: settings.record,
        reference: settings.reference,
        bounds: settings.bounds,
        checks: settings.checks,
        settle_time: settings.settle_time,
    };
    system
        .validate()
        .map_err(|(field, reason)| SspError::Invalid {
            file: archive.to_path_buf(),
            message: format!("{field}: {reason}"),
        })?;
    Ok(SspSystem {
        system,
        fmus,
        _extracted: extracted,
    })
}

#[cfg(test)]
mod tests {
    use super::inside;

    #[test]
    fn sources_stay_inside_the_archive() {
        assert!(inside("resources/a.fmu").is_ok());
        assert!(inside("./resources/a.fmu").is_ok());
        assert!(inside("../a.fmu").unwrap_err().contains("escapes"));
        assert!(inside("resources/../../a.fmu")
            .unwrap_err()
            .contains("escapes"));
        assert!(inside("/tmp/a.fmu").unwrap_err().contains("absolute"));
        assert!(inside("http://x/a.fmu").unwrap_err().contains("URI"));
        assert!(inside("a\\b.fmu").is_err());
    }
}

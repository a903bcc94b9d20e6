//! `modelDescription.xml` generated from an [`FmuDefinition`], and the checks that keep a
//! definition within the rules of FMI 2.0.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::io;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

use crate::definition::{
    allowed_initials, is_legal_combination, Causality, FmuDefinition, Initial, ValueReference,
    Variability, Variable, VariableType,
};
use crate::logging::STANDARD_LOG_CATEGORIES;
use crate::units::base_unit;

/// `generationTool` of every generated model description.
pub const GENERATION_TOOL: &str = concat!("flexlink-fmi ", env!("CARGO_PKG_VERSION"));

/// An f64 in Rust's shortest round-trip form, so the XML parses back to the same bits.
fn real(value: f64) -> String {
    format!("{value:?}")
}

fn bool_text(value: bool) -> &'static str {
    if value {
        "true"
    } else {
        "false"
    }
}

/// The value references of the continuous states of `def`: what its state derivatives are the
/// derivatives of, in table order.
pub fn continuous_states(def: &FmuDefinition) -> Vec<ValueReference> {
    def.variables
        .iter()
        .filter_map(|v| v.derivative_of)
        .collect()
}

/// Whether `v` belongs into `<InitialUnknowns>` (FMI 2.0, section 2.2.8): outputs, continuous
/// states and state derivatives with initial approx or calculated, and calculated parameters;
/// `states` is [`continuous_states`].
pub fn is_initial_unknown(v: &Variable, states: &[ValueReference]) -> bool {
    let approx_or_calculated = matches!(
        v.effective_initial(),
        Some(Initial::Approx | Initial::Calculated)
    );
    match v.causality {
        Causality::CalculatedParameter => true,
        Causality::Output => approx_or_calculated,
        _ => {
            approx_or_calculated
                && (v.derivative_of.is_some() || states.contains(&v.value_reference))
        }
    }
}

/// The 1-based `index` of every value reference (the first one, should a table repeat one).
fn indices(def: &FmuDefinition) -> HashMap<ValueReference, usize> {
    let mut map = HashMap::new();
    for (i, v) in def.variables.iter().enumerate() {
        map.entry(v.value_reference).or_insert(i + 1);
    }
    map
}

/// `dependencies` as sorted, distinct indices (unknown value references are left out; the
/// validation reports them).
fn dependency_list(vrs: &[ValueReference], index: &HashMap<ValueReference, usize>) -> Vec<usize> {
    let set: BTreeSet<usize> = vrs.iter().filter_map(|vr| index.get(vr).copied()).collect();
    set.into_iter().collect()
}

struct Xml {
    writer: Writer<Vec<u8>>,
}

impl Xml {
    fn start(&mut self, name: &str, attributes: &[(&str, &str)]) -> io::Result<()> {
        let mut element = BytesStart::new(name);
        attributes.iter().for_each(|&a| element.push_attribute(a));
        self.writer.write_event(Event::Start(element))
    }

    fn empty(&mut self, name: &str, attributes: &[(&str, &str)]) -> io::Result<()> {
        let mut element = BytesStart::new(name);
        attributes.iter().for_each(|&a| element.push_attribute(a));
        self.writer.write_event(Event::Empty(element))
    }

    fn end(&mut self, name: &str) -> io::Result<()> {
        self.writer.write_event(Event::End(BytesEnd::new(name)))
    }
}

/// The `modelDescription.xml` of `def`. Units missing from [`crate::units::KNOWN_UNITS`] are
/// declared without a `<BaseUnit>`; [`validate_definition`] reports them.
pub fn model_description_xml(def: &FmuDefinition) -> String {
    let mut xml = Xml {
        writer: Writer::new_with_indent(Vec::new(), b' ', 2),
    };
    write_document(&mut xml, def).expect("writing XML into a Vec<u8> cannot fail");
    let mut text = String::from_utf8(xml.writer.into_inner())
        .expect("the XML writer only emits the UTF-8 it was given");
    text.push('\n');
    text
}

fn write_document(xml: &mut Xml, def: &FmuDefinition) -> io::Result<()> {
    xml.writer
        .write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut root = vec![
        ("fmiVersion", "2.0"),
        ("modelName", def.model_name),
        ("guid", def.guid),
    ];
    if !def.description.is_empty() {
        root.push(("description", def.description));
    }
    if !def.version.is_empty() {
        root.push(("version", def.version));
    }
    root.extend([
        ("generationTool", GENERATION_TOOL),
        ("variableNamingConvention", "structured"),
        ("numberOfEventIndicators", "0"),
    ]);
    xml.start("fmiModelDescription", &root)?;
    let model_exchange = !continuous_states(def).is_empty();
    let directional = bool_text(model_exchange);
    if model_exchange {
        xml.empty(
            "ModelExchange",
            &[
                ("modelIdentifier", def.model_identifier),
                ("needsExecutionTool", "false"),
                ("completedIntegratorStepNotNeeded", "true"),
                ("canBeInstantiatedOnlyOncePerProcess", "false"),
                ("canNotUseMemoryManagementFunctions", "true"),
                ("canGetAndSetFMUstate", "true"),
                ("canSerializeFMUstate", "true"),
                ("providesDirectionalDerivative", directional),
            ],
        )?;
    }
    xml.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", def.model_identifier),
            ("needsExecutionTool", "false"),
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canInterpolateInputs", "false"),
            ("maxOutputDerivativeOrder", "0"),
            ("canBeInstantiatedOnlyOncePerProcess", "false"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("providesDirectionalDerivative", directional),
        ],
    )?;
    write_units(xml, def)?;
    if !def.log_categories.is_empty() {
        xml.start("LogCategories", &[])?;
        for c in def.log_categories {
            xml.empty(
                "Category",
                &[("name", c.name), ("description", c.description)],
            )?;
        }
        xml.end("LogCategories")?;
    }
    let e = &def.default_experiment;
    let (start, stop, tol, step) = (
        real(e.start_time),
        real(e.stop_time),
        real(e.tolerance),
        real(e.step_size),
    );
    xml.empty(
        "DefaultExperiment",
        &[
            ("startTime", &start),
            ("stopTime", &stop),
            ("tolerance", &tol),
            ("stepSize", &step),
        ],
    )?;
    xml.start("ModelVariables", &[])?;
    let index = indices(def);
    for v in def.variables {
        write_variable(xml, v, &index)?;
    }
    xml.end("ModelVariables")?;
    write_structure(xml, def)?;
    xml.end("fmiModelDescription")
}

fn write_units(xml: &mut Xml, def: &FmuDefinition) -> io::Result<()> {
    let used: BTreeSet<&str> = def
        .variables
        .iter()
        .filter_map(|v| match v.kind {
            VariableType::Real { unit, .. } => unit,
            _ => None,
        })
        .collect();
    if used.is_empty() {
        return Ok(());
    }
    xml.start("UnitDefinitions", &[])?;
    for name in used {
        let Some(b) = base_unit(name) else {
            xml.empty("Unit", &[("name", name)])?;
            continue;
        };
        xml.start("Unit", &[("name", name)])?;
        let exponents = [
            ("kg", b.kg),
            ("m", b.m),
            ("s", b.s),
            ("A", b.a),
            ("K", b.k),
            ("mol", b.mol),
            ("cd", b.cd),
            ("rad", b.rad),
        ];
        let texts: Vec<(&str, String)> = exponents
            .iter()
            .filter(|(_, e)| *e != 0)
            .map(|&(n, e)| (n, e.to_string()))
            .chain((b.factor != 1.0).then(|| ("factor", real(b.factor))))
            .collect();
        let attributes: Vec<(&str, &str)> = texts.iter().map(|(n, t)| (*n, t.as_str())).collect();
        xml.empty("BaseUnit", &attributes)?;
        xml.end("Unit")?;
    }
    xml.end("UnitDefinitions")
}

fn write_variable(
    xml: &mut Xml,
    v: &Variable,
    index: &HashMap<ValueReference, usize>,
) -> io::Result<()> {
    let vr = v.value_reference.to_string();
    let mut attributes = vec![("name", v.name), ("valueReference", vr.as_str())];
    if !v.description.is_empty() {
        attributes.push(("description", v.description));
    }
    attributes.push(("causality", v.causality.name()));
    attributes.push(("variability", v.variability.name()));
    if let Some(i) = v.initial {
        attributes.push(("initial", i.name()));
    }
    xml.start("ScalarVariable", &attributes)?;
    let (element, texts): (&str, Vec<(&str, String)>) = match v.kind {
        VariableType::Real {
            start,
            unit,
            min,
            max,
        } => (
            "Real",
            [
                unit.map(|u| ("unit", u.to_string())),
                min.map(|m| ("min", real(m))),
                max.map(|m| ("max", real(m))),
                v.nominal.map(|n| ("nominal", real(n))),
                start.map(|s| ("start", real(s))),
                v.derivative_of
                    .and_then(|state| index.get(&state))
                    .map(|i| ("derivative", i.to_string())),
            ]
            .into_iter()
            .flatten()
            .collect(),
        ),
        VariableType::Integer { start, min, max } => (
            "Integer",
            [
                min.map(|m| ("min", m.to_string())),
                max.map(|m| ("max", m.to_string())),
                start.map(|s| ("start", s.to_string())),
            ]
            .into_iter()
            .flatten()
            .collect(),
        ),
        VariableType::Boolean { start } => (
            "Boolean",
            start
                .map(|s| ("start", bool_text(s).to_string()))
                .into_iter()
                .collect(),
        ),
    };
    let attributes: Vec<(&str, &str)> = texts.iter().map(|(n, t)| (*n, t.as_str())).collect();
    xml.empty(element, &attributes)?;
    xml.end("ScalarVariable")
}

/// One `<Unknown>`; `dependencies` of `None` omits the attribute (depends on everything).
fn write_unknown(xml: &mut Xml, index: usize, dependencies: Option<&[usize]>) -> io::Result<()> {
    let index = index.to_string();
    let mut attributes = vec![("index", index.as_str())];
    let deps;
    let kinds;
    if let Some(list) = dependencies {
        deps = list
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(" ");
        attributes.push(("dependencies", deps.as_str()));
        if !list.is_empty() {
            kinds = vec!["dependent"; list.len()].join(" ");
            attributes.push(("dependenciesKind", kinds.as_str()));
        }
    }
    xml.empty("Unknown", &attributes)
}

/// `<Outputs>` or `<Derivatives>`: one `<Unknown>` per (1-based index, variable) with the
/// variable's declared dependencies; nothing when `unknowns` is empty.
fn write_unknowns_with_dependencies(
    xml: &mut Xml,
    element: &str,
    unknowns: &[(usize, &Variable)],
    index: &HashMap<ValueReference, usize>,
) -> io::Result<()> {
    if unknowns.is_empty() {
        return Ok(());
    }
    xml.start(element, &[])?;
    for &(i, v) in unknowns {
        write_unknown(xml, i, Some(&dependency_list(v.output_dependencies, index)))?;
    }
    xml.end(element)
}

fn write_structure(xml: &mut Xml, def: &FmuDefinition) -> io::Result<()> {
    let index = indices(def);
    let numbered = || def.variables.iter().enumerate().map(|(i, v)| (i + 1, v));
    let outputs: Vec<_> = numbered()
        .filter(|(_, v)| v.causality == Causality::Output)
        .collect();
    let states = continuous_states(def);
    let derivatives: Vec<_> = numbered()
        .filter(|(_, v)| v.derivative_of.is_some())
        .collect();
    let initial: Vec<_> = numbered()
        .filter(|(_, v)| is_initial_unknown(v, &states))
        .collect();
    if outputs.is_empty() && initial.is_empty() {
        return xml.empty("ModelStructure", &[]);
    }
    xml.start("ModelStructure", &[])?;
    write_unknowns_with_dependencies(xml, "Outputs", &outputs, &index)?;
    write_unknowns_with_dependencies(xml, "Derivatives", &derivatives, &index)?;
    if !initial.is_empty() {
        xml.start("InitialUnknowns", &[])?;
        for (i, v) in initial {
            let deps = v.initial_dependencies.map(|d| dependency_list(d, &index));
            write_unknown(xml, i, deps.as_deref())?;
        }
        xml.end("InitialUnknowns")?;
    }
    xml.end("ModelStructure")
}

fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Everything in `def` that breaks FMI 2.0 or this layer's assumptions, one sentence each;
/// empty when the definition is sound. FMU crates assert this is empty in a test.
pub fn validate_definition(def: &FmuDefinition) -> Vec<String> {
    let mut problems = Vec::new();
    if !is_c_identifier(def.model_identifier) {
        problems.push(format!(
            "modelIdentifier {:?} is not a C identifier",
            def.model_identifier
        ));
    }
    if def.guid.trim().is_empty() {
        problems.push("guid is empty".to_string());
    }
    if def.variables.is_empty() {
        problems.push("the variable table is empty (the schema requires a ScalarVariable)".into());
    }
    check_experiment(def, &mut problems);
    check_log_categories(def, &mut problems);

    let mut vrs = HashSet::new();
    let mut names = HashSet::new();
    for v in def.variables {
        if !vrs.insert(v.value_reference) {
            problems.push(format!(
                "value reference {} is used twice",
                v.value_reference
            ));
        }
        if !names.insert(v.name) {
            problems.push(format!("variable name {:?} is used twice", v.name));
        }
        check_variable(v, &mut problems);
    }
    let independent = def
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Independent);
    if independent.count() > 1 {
        problems.push("more than one variable is independent".to_string());
    }
    check_dependencies(def, &mut problems);
    problems
}

fn check_experiment(def: &FmuDefinition, problems: &mut Vec<String>) {
    let e = &def.default_experiment;
    let finite = [e.start_time, e.stop_time, e.tolerance, e.step_size]
        .iter()
        .all(|x| x.is_finite());
    if !finite || e.stop_time <= e.start_time || e.tolerance <= 0.0 || e.step_size <= 0.0 {
        problems.push(format!(
            "DefaultExperiment {e:?} needs finite values, stopTime > startTime, tolerance > 0 and stepSize > 0"
        ));
    }
}

fn check_log_categories(def: &FmuDefinition, problems: &mut Vec<String>) {
    let mut seen = HashSet::new();
    for c in def.log_categories {
        if !seen.insert(c.name) {
            problems.push(format!("log category {:?} is declared twice", c.name));
        }
    }
    for standard in STANDARD_LOG_CATEGORIES {
        if !seen.contains(standard.name) {
            problems.push(format!(
                "log category {:?}, which the export layer logs under, is not declared",
                standard.name
            ));
        }
    }
}

fn check_variable(v: &Variable, problems: &mut Vec<String>) {
    let name = v.name;
    if name.is_empty() || name.trim() != name || name.chars().any(char::is_control) {
        problems.push(format!(
            "variable name {name:?} is empty, padded or has control characters"
        ));
    }
    if !is_legal_combination(v.causality, v.variability) {
        problems.push(format!(
            "{name}: causality {} with variability {} is not allowed",
            v.causality.name(),
            v.variability.name()
        ));
    }
    if v.variability == Variability::Continuous && !matches!(v.kind, VariableType::Real { .. }) {
        problems.push(format!("{name}: only Real variables can be continuous"));
    }
    let allowed = allowed_initials(v.causality, v.variability);
    if let Some(i) = v.initial {
        if !allowed.contains(&i) {
            problems.push(format!(
                "{name}: initial {} is not allowed for causality {} and variability {}",
                i.name(),
                v.causality.name(),
                v.variability.name()
            ));
        }
    }
    let has_start = match v.kind {
        VariableType::Real { start, .. } => start.is_some(),
        VariableType::Integer { start, .. } => start.is_some(),
        VariableType::Boolean { start } => start.is_some(),
    };
    match (v.causality, v.effective_initial()) {
        (Causality::Input, _) if !has_start => {
            problems.push(format!("{name}: an input needs a start value"))
        }
        (Causality::Independent, _) if has_start => problems.push(format!(
            "{name}: the independent variable must not have a start value"
        )),
        (Causality::Independent, _) if !matches!(v.kind, VariableType::Real { .. }) => {
            problems.push(format!("{name}: the independent variable must be Real"))
        }
        (_, Some(Initial::Exact | Initial::Approx)) if !has_start => problems.push(format!(
            "{name}: initial exact or approx needs a start value"
        )),
        (_, Some(Initial::Calculated)) if has_start => problems.push(format!(
            "{name}: a calculated variable must not have a start value"
        )),
        _ => {}
    }
    if let Some(nominal) = v.nominal {
        if !(nominal.is_finite() && nominal > 0.0) {
            problems.push(format!(
                "{name}: nominal {nominal:?} must be finite and > 0"
            ));
        }
        if !matches!(v.kind, VariableType::Real { .. }) {
            problems.push(format!("{name}: only a Real has a nominal"));
        }
    }
    check_range(v, problems);
}

fn check_range(v: &Variable, problems: &mut Vec<String>) {
    let name = v.name;
    match v.kind {
        VariableType::Real {
            start,
            unit,
            min,
            max,
        } => {
            let values = [start, min, max];
            if values.iter().flatten().any(|x| !x.is_finite()) {
                problems.push(format!("{name}: start, min and max must be finite"));
            }
            if let (Some(lo), Some(hi)) = (min, max) {
                if lo > hi {
                    problems.push(format!("{name}: min {lo:?} exceeds max {hi:?}"));
                }
            }
            if let Some(s) = start {
                if min.is_some_and(|m| s < m) || max.is_some_and(|m| s > m) {
                    problems.push(format!(
                        "{name}: start {s:?} lies outside [{min:?}, {max:?}]"
                    ));
                }
            }
            if let Some(u) = unit {
                if base_unit(u).is_none() {
                    problems.push(format!(
                        "{name}: unit {u:?} is not in the unit table (units.rs)"
                    ));
                }
            }
        }
        VariableType::Integer { start, min, max } => {
            if let (Some(lo), Some(hi)) = (min, max) {
                if lo > hi {
                    problems.push(format!("{name}: min {lo} exceeds max {hi}"));
                }
            }
            if let Some(s) = start {
                if min.is_some_and(|m| s < m) || max.is_some_and(|m| s > m) {
                    problems.push(format!("{name}: start {s} lies outside [{min:?}, {max:?}]"));
                }
            }
        }
        VariableType::Boolean { .. } => {}
    }
}

fn check_dependencies(def: &FmuDefinition, problems: &mut Vec<String>) {
    let by_vr: HashMap<ValueReference, &Variable> = def
        .variables
        .iter()
        .map(|v| (v.value_reference, v))
        .collect();
    let states = continuous_states(def);
    for v in def.variables {
        let has_dependencies = v.causality == Causality::Output || v.derivative_of.is_some();
        if !v.output_dependencies.is_empty() && !has_dependencies {
            problems.push(format!(
                "{}: only outputs and state derivatives have output dependencies",
                v.name
            ));
        }
        if let Some(state) = v.derivative_of {
            check_state_derivative(v, state, &by_vr, problems);
        }
        for vr in v.output_dependencies {
            match by_vr.get(vr) {
                Some(d) if d.causality == Causality::Input || states.contains(vr) => {}
                Some(d) => problems.push(format!(
                    "{}: output dependency {} is neither an input nor a continuous state",
                    v.name, d.name
                )),
                None => problems.push(format!(
                    "{}: output dependency on unknown value reference {vr}",
                    v.name
                )),
            }
        }
        let Some(initial) = v.initial_dependencies else {
            continue;
        };
        if !is_initial_unknown(v, &states) {
            problems.push(format!(
                "{}: initial dependencies given, but it is no initial unknown",
                v.name
            ));
        }
        for vr in initial {
            match by_vr.get(vr) {
                Some(d) if is_known_in_initialization(d) => {}
                Some(d) => problems.push(format!(
                    "{}: initial dependency {} is no input, exact parameter or independent variable",
                    v.name, d.name
                )),
                None => problems.push(format!(
                    "{}: initial dependency on unknown value reference {vr}",
                    v.name
                )),
            }
        }
    }
}

/// A state derivative must be a continuous Real whose state is a continuous Real of the table
/// (not itself a state derivative), each state differentiated once; a `nominal` must be finite
/// and > 0.
fn check_state_derivative(
    v: &Variable,
    state: ValueReference,
    by_vr: &HashMap<ValueReference, &Variable>,
    problems: &mut Vec<String>,
) {
    let continuous_real = |v: &Variable| {
        v.variability == Variability::Continuous && matches!(v.kind, VariableType::Real { .. })
    };
    if !continuous_real(v) {
        problems.push(format!(
            "{}: a state derivative must be a continuous Real",
            v.name
        ));
    }
    match by_vr.get(&state) {
        Some(s) if continuous_real(s) && s.derivative_of.is_none() => {}
        Some(s) => problems.push(format!(
            "{}: its state {} is no continuous Real or is itself a state derivative",
            v.name, s.name
        )),
        None => problems.push(format!(
            "{}: derivative of unknown value reference {state}",
            v.name
        )),
    }
    let twice = by_vr
        .values()
        .filter(|other| other.derivative_of == Some(state))
        .count();
    if twice > 1 {
        problems.push(format!(
            "{}: value reference {state} has {twice} state derivatives",
            v.name
        ));
    }
}

/// The knowns of initialization mode an initial unknown may depend on.
fn is_known_in_initialization(v: &Variable) -> bool {
    match v.causality {
        Causality::Input | Causality::Independent => true,
        Causality::Parameter => v.effective_initial() == Some(Initial::Exact),
        _ => v.variability == Variability::Constant,
    }
}

//! Typed view of an FMI 2.0 `modelDescription.xml`, parsed with quick-xml.
//!
//! The file is untrusted input: every error names the file, the line and,
//! where one is to blame, the attribute and its element. Elements and
//! attributes this importer does not know (vendor annotations, model-exchange
//! details) are skipped.

use std::collections::HashMap;
use std::str::FromStr;

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// The parsed model description.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    /// `fmiVersion` of `<fmiModelDescription>` (always `"2.0"`: other versions are refused).
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid`: the fingerprint `fmi2Instantiate` must be given.
    pub guid: String,
    /// `description`, if present.
    pub description: Option<String>,
    /// `generationTool`, if present.
    pub generation_tool: Option<String>,
    /// The `<CoSimulation>` element, if the FMU supports Co-Simulation.
    pub co_simulation: Option<CoSimulation>,
    /// Whether a `<ModelExchange>` element is present (its attributes are not read).
    pub has_model_exchange: bool,
    /// The `<DefaultExperiment>` element, if present.
    pub default_experiment: Option<DefaultExperiment>,
    /// The `name` of each `<Unit>` of `<UnitDefinitions>`, in file order.
    pub unit_definitions: Vec<String>,
    /// The `<Category>` elements of `<LogCategories>`, in file order.
    pub log_categories: Vec<LogCategory>,
    /// The `<ScalarVariable>` elements of `<ModelVariables>`, in file order (the one-based
    /// indices of the model structure count in this list).
    pub model_variables: Vec<ScalarVariable>,
    /// The `<ModelStructure>` element.
    pub model_structure: ModelStructure,
}

/// The `<CoSimulation>` element: identifier and capability flags.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CoSimulation {
    /// `modelIdentifier`: the file name of the shared library under `binaries/<platform>/`
    /// (without extension) and the prefix of its functions.
    pub model_identifier: String,
    /// `needsExecutionTool`: the FMU needs its simulation tool to run.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`: the step size may change between steps.
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs`: the FMU can interpolate inputs from their derivatives
    /// (`fmi2SetRealInputDerivatives`).
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`: the highest order `fmi2GetRealOutputDerivatives` serves
    /// (0 when absent).
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (the standard's spelling): `fmi2DoStep` may return
    /// `fmi2Pending`.
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`: a second instance in one process is not allowed.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions`: the FMU does not use the allocation callbacks.
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`: `fmi2GetFMUstate`, `fmi2SetFMUstate` and `fmi2FreeFMUstate`
    /// are served.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`: the `fmi2Serialize*` functions are served.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`: `fmi2GetDirectionalDerivative` is served.
    pub provides_directional_derivative: bool,
}

impl CoSimulation {
    /// The Boolean capability flags, by their attribute names, in the standard's order.
    pub fn capabilities(&self) -> [(&'static str, bool); 8] {
        [
            (
                "canHandleVariableCommunicationStepSize",
                self.can_handle_variable_communication_step_size,
            ),
            ("canInterpolateInputs", self.can_interpolate_inputs),
            ("canGetAndSetFMUstate", self.can_get_and_set_fmu_state),
            ("canSerializeFMUstate", self.can_serialize_fmu_state),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                self.can_be_instantiated_only_once_per_process,
            ),
            ("canRunAsynchronuously", self.can_run_asynchronuously),
            ("needsExecutionTool", self.needs_execution_tool),
            (
                "providesDirectionalDerivative",
                self.provides_directional_derivative,
            ),
        ]
    }
}

/// The `<DefaultExperiment>` element: the run the FMU's author suggests; each attribute is
/// `None` when absent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    /// `startTime` \[s\].
    pub start_time: Option<f64>,
    /// `stopTime` \[s\].
    pub stop_time: Option<f64>,
    /// `tolerance`: the relative tolerance of the FMU's solver (dimensionless).
    pub tolerance: Option<f64>,
    /// `stepSize`: the suggested communication step size \[s\].
    pub step_size: Option<f64>,
}

/// A `<Category>` of `<LogCategories>`: a category the FMU may log under, which
/// `fmi2SetDebugLogging` can select.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogCategory {
    /// `name`, for example `logStatusError`.
    pub name: String,
    /// `description`, if present.
    pub description: Option<String>,
}

pub use fmi2_sys::{BaseType, Causality, Initial, Variability};

/// The type element of a variable with its type-specific attributes.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableKind {
    /// `<Real>`.
    Real {
        /// `start`, in the variable's `unit`.
        start: Option<f64>,
        /// `unit`, the name of a unit of `<UnitDefinitions>` (for example `rad/s`).
        unit: Option<String>,
        /// `min`, in the variable's `unit`.
        min: Option<f64>,
        /// `max`, in the variable's `unit`.
        max: Option<f64>,
        /// `declaredType`: the name of a `<SimpleType>` the variable takes defaults from.
        declared_type: Option<String>,
        /// `derivative`: the one-based index (into `model_variables`) of the state this
        /// variable is the time derivative of.
        derivative: Option<usize>,
    },
    /// `<Integer>`.
    Integer {
        /// `start`.
        start: Option<i32>,
        /// `min`.
        min: Option<i32>,
        /// `max`.
        max: Option<i32>,
        /// `declaredType`: the name of a `<SimpleType>` the variable takes defaults from.
        declared_type: Option<String>,
    },
    /// `<Boolean>`.
    Boolean {
        /// `start`.
        start: Option<bool>,
        /// `declaredType`: the name of a `<SimpleType>`.
        declared_type: Option<String>,
    },
    /// `<String>`.
    String {
        /// `start`.
        start: Option<String>,
        /// `declaredType`: the name of a `<SimpleType>`.
        declared_type: Option<String>,
    },
    /// `<Enumeration>`, served as an Integer.
    Enumeration {
        /// `start`: the value of an item of the declared type.
        start: Option<i32>,
        /// `min`.
        min: Option<i32>,
        /// `max`.
        max: Option<i32>,
        /// `declaredType` (required): the `<SimpleType>` that lists the items.
        declared_type: String,
    },
}

impl VariableKind {
    /// The base type of this type element.
    pub fn base_type(&self) -> BaseType {
        match self {
            Self::Real { .. } => BaseType::Real,
            Self::Integer { .. } => BaseType::Integer,
            Self::Boolean { .. } => BaseType::Boolean,
            Self::String { .. } => BaseType::String,
            Self::Enumeration { .. } => BaseType::Enumeration,
        }
    }
}

/// A `<ScalarVariable>` of `<ModelVariables>` with its type element.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    /// `name`, unique in the model description.
    pub name: String,
    /// `valueReference`: the handle of the `fmi2Get*`/`fmi2Set*` functions.
    pub value_reference: u32,
    /// `description`, if present.
    pub description: Option<String>,
    /// `causality` (`local` when absent, as the standard defaults it).
    pub causality: Causality,
    /// `variability` (`continuous` when absent, as the standard defaults it).
    pub variability: Variability,
    /// `initial`, if present.
    pub initial: Option<Initial>,
    /// The type element and its attributes.
    pub kind: VariableKind,
    /// Line of the `<ScalarVariable>` element in the file.
    pub line: usize,
}

/// An entry of `dependenciesKind` of an `<Unknown>`: how the unknown depends on the
/// corresponding entry of `dependencies`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DependencyKind {
    /// `dependent`: a functional dependency of no restricted kind.
    Dependent,
    /// `constant`: a linear dependency with a constant factor.
    Constant,
    /// `fixed`: a linear dependency with a factor fixed after initialization.
    Fixed,
    /// `tunable`: a linear dependency with a factor that changes only when tunable
    /// parameters do.
    Tunable,
    /// `discrete`: a linear dependency with a factor that changes only at events.
    Discrete,
}

/// An `<Unknown>` of the model structure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unknown {
    /// One-based index into `model_variables`.
    pub index: usize,
    /// One-based indices; `None` when the attribute is absent (depends on all).
    pub dependencies: Option<Vec<usize>>,
    /// One kind per entry of `dependencies`; `None` when the attribute is absent.
    pub dependencies_kind: Option<Vec<DependencyKind>>,
    /// Line of the `<Unknown>` element in the file (one-based).
    pub line: usize,
}

/// The `<ModelStructure>` element.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ModelStructure {
    /// `<Outputs>`: one unknown per variable of causality output.
    pub outputs: Vec<Unknown>,
    /// `<Derivatives>`: one unknown per state derivative.
    pub derivatives: Vec<Unknown>,
    /// `<InitialUnknowns>`: the unknowns of initialization mode.
    pub initial_unknowns: Vec<Unknown>,
}

/// What went wrong, without the location.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ErrorKind {
    /// The text is not well-formed XML (or an attribute value cannot be unescaped); holds
    /// quick-xml's message, with the element where known.
    #[error("malformed XML: {0}")]
    Xml(String),
    /// The root element is not `<fmiModelDescription>`; holds its name.
    #[error("root element is <{0}>, expected <fmiModelDescription>")]
    WrongRoot(String),
    /// The text has no root element.
    #[error("no root element <fmiModelDescription>")]
    NoRoot,
    /// `fmiVersion` is not `2.0`; holds the value found.
    #[error("fmiVersion=\"{0}\" is not supported, expected \"2.0\"")]
    WrongVersion(String),
    /// An attribute the standard requires is absent.
    #[error("missing attribute {attribute} of {element}")]
    MissingAttribute {
        /// The attribute's name, for example `valueReference`.
        attribute: &'static str,
        /// The element that lacks it, for example `ScalarVariable "theta"`.
        element: String,
    },
    /// An attribute's value does not parse as its type or is not one of its allowed values.
    #[error("attribute {attribute}=\"{value}\" of {element} is not {expected}")]
    BadAttribute {
        /// The attribute's name.
        attribute: &'static str,
        /// Its value as written.
        value: String,
        /// The element that carries it, for example `Real of ScalarVariable "theta"`.
        element: String,
        /// What the value must be, for example `an unsigned integer`.
        expected: &'static str,
    },
    /// A `<ScalarVariable>` has none of the five type elements.
    #[error("{element} has no type element (Real, Integer, Boolean, String or Enumeration)")]
    MissingType {
        /// The variable, as `ScalarVariable "NAME"`.
        element: String,
    },
    /// A `<ScalarVariable>` has two or more type elements.
    #[error("{element} has more than one type element")]
    DuplicateType {
        /// The variable, as `ScalarVariable "NAME"`.
        element: String,
    },
    /// Two `<ScalarVariable>`s have the same name.
    #[error("variable name \"{name}\" is already used at line {first_line}")]
    DuplicateName {
        /// The repeated name.
        name: String,
        /// The line (one-based) of the first variable with that name.
        first_line: usize,
    },
    /// An `index` or `dependencies` entry of an `<Unknown>` is 0 or larger than the number of
    /// variables.
    #[error("index {index} of {element} does not refer to one of the {count} variables")]
    IndexOutOfRange {
        /// The one-based index found.
        index: usize,
        /// The element, as `Unknown in Outputs` (or `Derivatives`, `InitialUnknowns`).
        element: String,
        /// The number of variables of `<ModelVariables>`.
        count: usize,
    },
    /// An `<Unknown>` has `dependencies` and `dependenciesKind` of different lengths.
    #[error("{element} has {dependencies} dependencies but {kinds} dependenciesKind entries")]
    DependencyKindCount {
        /// The element, as `Unknown index="I"`.
        element: String,
        /// The number of entries of `dependencies`.
        dependencies: usize,
        /// The number of entries of `dependenciesKind`.
        kinds: usize,
    },
    /// Elements are nested deeper than [`MAX_DEPTH`].
    #[error(
        "<{element}> is nested deeper than {limit} elements, the limit (a model description needs 4)"
    )]
    TooDeep {
        /// The element that went past the limit.
        element: String,
        /// [`MAX_DEPTH`].
        limit: usize,
    },
}

/// The deepest nesting of elements accepted: FMI 2.0 needs 4 levels
/// (`fmiModelDescription/ModelVariables/ScalarVariable/Real`); the rest is room for vendor
/// annotations. Deeper input is refused before it costs time or memory.
pub const MAX_DEPTH: usize = 256;

/// A model description error with its location.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {kind}")]
pub struct ModelDescriptionError {
    /// The name the caller gave the text (normally `modelDescription.xml`).
    pub file: String,
    /// The line (one-based) of the element or attribute at fault.
    pub line: usize,
    /// What is wrong there.
    pub kind: ErrorKind,
}

impl ModelDescription {
    /// Parses `text`; `file` names it in error messages.
    pub fn parse(text: &str, file: &str) -> Result<Self, ModelDescriptionError> {
        Parser::new(text, file).run()
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables.iter().find(|v| v.name == name)
    }

    /// Whether value reference `vr` is served by an output that ModelStructure/Outputs lists
    /// with `dependencies` that name no input (none, or only continuous states): no input
    /// reaches it without a step, so setting inputs leaves its value unchanged. An output
    /// without the attribute depends on every input.
    pub fn output_without_feedthrough(&self, vr: u32) -> bool {
        let is_input = |index: &usize| {
            index
                .checked_sub(1)
                .and_then(|i| self.model_variables.get(i))
                .is_none_or(|v| v.causality == Causality::Input)
        };
        self.model_structure.outputs.iter().any(|unknown| {
            unknown
                .dependencies
                .as_ref()
                .is_some_and(|d| !d.iter().any(is_input))
                && unknown
                    .index
                    .checked_sub(1)
                    .and_then(|i| self.model_variables.get(i))
                    .is_some_and(|v| v.value_reference == vr && v.causality == Causality::Output)
        })
    }
}

/// An attribute value type with the words used when it does not parse.
trait AttrValue: Sized {
    const EXPECTED: &'static str;
    fn parse_attr(text: &str) -> Option<Self>;
}

macro_rules! from_str_attr {
    ($($ty:ty => $expected:literal),* $(,)?) => {$(
        impl AttrValue for $ty {
            const EXPECTED: &'static str = $expected;
            fn parse_attr(text: &str) -> Option<Self> {
                <$ty as FromStr>::from_str(text.trim()).ok()
            }
        }
    )*};
}

from_str_attr! {
    u32 => "an unsigned integer",
    i32 => "an integer",
    usize => "an unsigned integer",
}

impl AttrValue for f64 {
    const EXPECTED: &'static str = "a real number";
    fn parse_attr(text: &str) -> Option<Self> {
        match text.trim() {
            "INF" => Some(f64::INFINITY),
            "-INF" => Some(f64::NEG_INFINITY),
            "NaN" => Some(f64::NAN),
            t if t.contains(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E') => None,
            t => t.parse().ok(),
        }
    }
}

impl AttrValue for bool {
    const EXPECTED: &'static str = "a boolean (true, false, 1 or 0)";
    fn parse_attr(text: &str) -> Option<Self> {
        match text.trim() {
            "true" | "1" => Some(true),
            "false" | "0" => Some(false),
            _ => None,
        }
    }
}

/// An attribute whose values are the names of an enum of `fmi2-sys`.
macro_rules! enum_attr {
    ($ty:ty, $expected:literal) => {
        impl AttrValue for $ty {
            const EXPECTED: &'static str = $expected;
            fn parse_attr(text: &str) -> Option<Self> {
                <$ty>::ALL.into_iter().find(|value| value.name() == text)
            }
        }
    };
}

enum_attr!(
    Causality,
    "a causality (parameter, calculatedParameter, input, output, local, independent)"
);
enum_attr!(
    Variability,
    "a variability (constant, fixed, tunable, discrete, continuous)"
);
enum_attr!(Initial, "an initial (exact, approx, calculated)");

/// A whitespace-separated list of values.
struct List<T>(Vec<T>);

impl AttrValue for List<usize> {
    const EXPECTED: &'static str = "a list of unsigned integers";
    fn parse_attr(text: &str) -> Option<Self> {
        text.split_ascii_whitespace()
            .map(|t| t.parse().ok())
            .collect::<Option<Vec<_>>>()
            .map(List)
    }
}

impl AttrValue for List<DependencyKind> {
    const EXPECTED: &'static str =
        "a list of dependency kinds (dependent, constant, fixed, tunable, discrete)";
    fn parse_attr(text: &str) -> Option<Self> {
        text.split_ascii_whitespace()
            .map(|t| match t {
                "dependent" => Some(DependencyKind::Dependent),
                "constant" => Some(DependencyKind::Constant),
                "fixed" => Some(DependencyKind::Fixed),
                "tunable" => Some(DependencyKind::Tunable),
                "discrete" => Some(DependencyKind::Discrete),
                _ => None,
            })
            .collect::<Option<Vec<_>>>()
            .map(List)
    }
}

/// One start tag with its attributes and where it is in the file.
struct Element<'p> {
    parser: &'p Parser<'p>,
    /// Byte range of the tag in the file.
    start: usize,
    end: usize,
    attrs: Vec<(String, String)>,
    /// How errors name this element, e.g. `ScalarVariable "theta"`.
    label: String,
}

impl Element<'_> {
    fn raw(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Line of `key="` inside the tag (tags often span lines), else of the tag.
    fn line_of(&self, key: &str) -> usize {
        let tag = &self.parser.text[self.start..self.end];
        let mut from = 0;
        while let Some(found) = tag[from..].find(key) {
            let at = from + found;
            let before_ok = tag[..at]
                .chars()
                .next_back()
                .is_some_and(char::is_whitespace);
            let after_ok = tag[at + key.len()..].trim_start().starts_with('=');
            if before_ok && after_ok {
                return self.parser.line(self.start + at);
            }
            from = at + key.len();
        }
        self.parser.line(self.start)
    }

    fn string(&self, key: &str) -> Option<String> {
        self.raw(key).map(str::to_owned)
    }

    fn required_string(&self, key: &'static str) -> Result<String, ModelDescriptionError> {
        self.string(key).ok_or_else(|| self.missing(key))
    }

    fn missing(&self, key: &'static str) -> ModelDescriptionError {
        self.parser.error_at_line(
            self.parser.line(self.start),
            ErrorKind::MissingAttribute {
                attribute: key,
                element: self.label.clone(),
            },
        )
    }

    fn optional<T: AttrValue>(
        &self,
        key: &'static str,
    ) -> Result<Option<T>, ModelDescriptionError> {
        match self.raw(key) {
            None => Ok(None),
            Some(text) => T::parse_attr(text).map(Some).ok_or_else(|| {
                self.parser.error_at_line(
                    self.line_of(key),
                    ErrorKind::BadAttribute {
                        attribute: key,
                        value: text.to_owned(),
                        element: self.label.clone(),
                        expected: T::EXPECTED,
                    },
                )
            }),
        }
    }

    fn required<T: AttrValue>(&self, key: &'static str) -> Result<T, ModelDescriptionError> {
        self.optional(key)?.ok_or_else(|| self.missing(key))
    }

    fn flag(&self, key: &'static str) -> Result<bool, ModelDescriptionError> {
        Ok(self.optional(key)?.unwrap_or(false))
    }
}

/// A `<ScalarVariable>` whose type element is still being read.
struct PendingVariable {
    name: String,
    value_reference: u32,
    description: Option<String>,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    kind: Option<VariableKind>,
    label: String,
    line: usize,
}

struct Parser<'a> {
    text: &'a str,
    file: &'a str,
    /// Byte offsets of the line starts.
    line_starts: Vec<usize>,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, file: &'a str) -> Self {
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Self {
            text,
            file,
            line_starts,
        }
    }

    fn line(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&start| start <= offset)
    }

    fn error_at_line(&self, line: usize, kind: ErrorKind) -> ModelDescriptionError {
        ModelDescriptionError {
            file: self.file.to_owned(),
            line,
            kind,
        }
    }

    fn element(
        &self,
        tag: &BytesStart<'_>,
        start: usize,
        end: usize,
    ) -> Result<Element<'_>, ModelDescriptionError> {
        let local = tag.local_name().as_ref().to_owned();
        let mut attrs = Vec::new();
        for attr in tag.attributes() {
            let attr = attr.map_err(|e| {
                self.error_at_line(
                    self.line(start),
                    ErrorKind::Xml(format!("in <{local}>: {e}")),
                )
            })?;
            let key = attr.key.local_name().as_ref().to_owned();
            let value = attr
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|e| {
                    self.error_at_line(
                        self.line(start),
                        ErrorKind::Xml(format!("attribute {key} of <{local}>: {e}")),
                    )
                })?;
            attrs.push((key, value.into_owned()));
        }
        let label = match attrs.iter().find(|(k, _)| k == "name") {
            Some((_, name)) if local == "ScalarVariable" => format!("{local} \"{name}\""),
            _ => local,
        };
        Ok(Element {
            parser: self,
            start,
            end,
            attrs,
            label,
        })
    }

    fn run(&self) -> Result<ModelDescription, ModelDescriptionError> {
        let mut reader = Reader::from_str(self.text);
        reader.config_mut().check_end_names = true;
        let mut path: Vec<String> = Vec::new();
        let mut description: Option<ModelDescription> = None;
        let mut pending: Option<PendingVariable> = None;

        loop {
            let start = to_usize(reader.buffer_position());
            let event = reader.read_event().map_err(|e| {
                let at = to_usize(reader.error_position());
                self.error_at_line(self.line(at), ErrorKind::Xml(e.to_string()))
            })?;
            let end = to_usize(reader.buffer_position()).min(self.text.len());
            let (tag, is_empty) = match &event {
                Event::Start(tag) => (tag, false),
                Event::Empty(tag) => (tag, true),
                Event::End(_) => {
                    if path.last().map(String::as_str) == Some("ScalarVariable") && path.len() == 3
                    {
                        self.finish_variable(pending.take(), description.as_mut())?;
                    }
                    path.pop();
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let name = tag.local_name().as_ref().to_owned();
            if path.len() >= MAX_DEPTH {
                return Err(self.error_at_line(
                    self.line(start),
                    ErrorKind::TooDeep {
                        element: name,
                        limit: MAX_DEPTH,
                    },
                ));
            }
            let mut element = self.element(tag, start, end)?;
            // Only the first levels are interpreted: deeper elements (vendor annotations) match
            // no pattern below, so the parents are looked at without copying the path, and each
            // element costs the same whatever its depth.
            let deep = path.len() > 3;
            let mut top = [""; 3];
            for (slot, parent) in top.iter_mut().zip(&path) {
                *slot = parent.as_str();
            }
            let parents = &top[..path.len().min(3)];
            match (parents, name.as_str()) {
                _ if deep => {}
                ([], "fmiModelDescription") => description = Some(self.root(&element)?),
                ([], other) => {
                    return Err(self
                        .error_at_line(self.line(start), ErrorKind::WrongRoot(other.to_owned())))
                }
                ([_], _) => {
                    if let Some(md) = description.as_mut() {
                        self.top_level(&name, &element, md)?;
                    }
                }
                ([_, "UnitDefinitions"], "Unit") => {
                    if let Some(md) = description.as_mut() {
                        md.unit_definitions.push(element.required_string("name")?);
                    }
                }
                ([_, "LogCategories"], "Category") => {
                    if let Some(md) = description.as_mut() {
                        md.log_categories.push(LogCategory {
                            name: element.required_string("name")?,
                            description: element.string("description"),
                        });
                    }
                }
                ([_, "ModelVariables"], "ScalarVariable") => {
                    pending = Some(self.scalar_variable(&element)?);
                    if is_empty {
                        self.finish_variable(pending.take(), description.as_mut())?;
                    }
                }
                ([_, "ModelVariables", "ScalarVariable"], _) => {
                    if let Some(var) = pending.as_mut() {
                        element.label = format!("{name} of {}", var.label);
                        self.variable_type(&name, &element, var)?;
                    }
                }
                ([_, "ModelStructure", list], "Unknown") => {
                    if let Some(md) = description.as_mut() {
                        let target = match *list {
                            "Outputs" => Some(&mut md.model_structure.outputs),
                            "Derivatives" => Some(&mut md.model_structure.derivatives),
                            "InitialUnknowns" => Some(&mut md.model_structure.initial_unknowns),
                            _ => None,
                        };
                        if let Some(target) = target {
                            target.push(self.unknown(&element)?);
                        }
                    }
                }
                _ => {}
            }
            if !is_empty {
                path.push(name);
            }
        }
        let md = description.ok_or_else(|| self.error_at_line(1, ErrorKind::NoRoot))?;
        self.check_structure(&md)?;
        Ok(md)
    }

    fn root(&self, element: &Element<'_>) -> Result<ModelDescription, ModelDescriptionError> {
        let fmi_version = element.required_string("fmiVersion")?;
        if fmi_version.trim() != "2.0" {
            return Err(self.error_at_line(
                element.line_of("fmiVersion"),
                ErrorKind::WrongVersion(fmi_version),
            ));
        }
        Ok(ModelDescription {
            fmi_version,
            model_name: element.required_string("modelName")?,
            guid: element.required_string("guid")?,
            description: element.string("description"),
            generation_tool: element.string("generationTool"),
            co_simulation: None,
            has_model_exchange: false,
            default_experiment: None,
            unit_definitions: Vec::new(),
            log_categories: Vec::new(),
            model_variables: Vec::new(),
            model_structure: ModelStructure::default(),
        })
    }

    fn top_level(
        &self,
        name: &str,
        element: &Element<'_>,
        md: &mut ModelDescription,
    ) -> Result<(), ModelDescriptionError> {
        match name {
            "CoSimulation" => {
                md.co_simulation = Some(CoSimulation {
                    model_identifier: element.required_string("modelIdentifier")?,
                    needs_execution_tool: element.flag("needsExecutionTool")?,
                    can_handle_variable_communication_step_size: element
                        .flag("canHandleVariableCommunicationStepSize")?,
                    can_interpolate_inputs: element.flag("canInterpolateInputs")?,
                    max_output_derivative_order: element
                        .optional("maxOutputDerivativeOrder")?
                        .unwrap_or(0),
                    can_run_asynchronuously: element.flag("canRunAsynchronuously")?,
                    can_be_instantiated_only_once_per_process: element
                        .flag("canBeInstantiatedOnlyOncePerProcess")?,
                    can_not_use_memory_management_functions: element
                        .flag("canNotUseMemoryManagementFunctions")?,
                    can_get_and_set_fmu_state: element.flag("canGetAndSetFMUstate")?,
                    can_serialize_fmu_state: element.flag("canSerializeFMUstate")?,
                    provides_directional_derivative: element
                        .flag("providesDirectionalDerivative")?,
                })
            }
            "ModelExchange" => md.has_model_exchange = true,
            "DefaultExperiment" => {
                md.default_experiment = Some(DefaultExperiment {
                    start_time: element.optional("startTime")?,
                    stop_time: element.optional("stopTime")?,
                    tolerance: element.optional("tolerance")?,
                    step_size: element.optional("stepSize")?,
                })
            }
            _ => {}
        }
        Ok(())
    }

    fn scalar_variable(
        &self,
        element: &Element<'_>,
    ) -> Result<PendingVariable, ModelDescriptionError> {
        Ok(PendingVariable {
            name: element.required_string("name")?,
            value_reference: element.required("valueReference")?,
            description: element.string("description"),
            causality: element.optional("causality")?.unwrap_or(Causality::Local),
            variability: element
                .optional("variability")?
                .unwrap_or(Variability::Continuous),
            initial: element.optional("initial")?,
            kind: None,
            label: element.label.clone(),
            line: self.line(element.start),
        })
    }

    fn variable_type(
        &self,
        name: &str,
        element: &Element<'_>,
        var: &mut PendingVariable,
    ) -> Result<(), ModelDescriptionError> {
        let typed = element;
        let kind = match name {
            "Real" => VariableKind::Real {
                start: typed.optional("start")?,
                unit: typed.string("unit"),
                min: typed.optional("min")?,
                max: typed.optional("max")?,
                declared_type: typed.string("declaredType"),
                derivative: typed.optional("derivative")?,
            },
            "Integer" => VariableKind::Integer {
                start: typed.optional("start")?,
                min: typed.optional("min")?,
                max: typed.optional("max")?,
                declared_type: typed.string("declaredType"),
            },
            "Boolean" => VariableKind::Boolean {
                start: typed.optional("start")?,
                declared_type: typed.string("declaredType"),
            },
            "String" => VariableKind::String {
                start: typed.string("start"),
                declared_type: typed.string("declaredType"),
            },
            "Enumeration" => VariableKind::Enumeration {
                start: typed.optional("start")?,
                min: typed.optional("min")?,
                max: typed.optional("max")?,
                declared_type: typed.required_string("declaredType")?,
            },
            _ => return Ok(()),
        };
        if var.kind.is_some() {
            return Err(self.error_at_line(
                self.line(element.start),
                ErrorKind::DuplicateType {
                    element: var.label.clone(),
                },
            ));
        }
        var.kind = Some(kind);
        Ok(())
    }

    fn finish_variable(
        &self,
        pending: Option<PendingVariable>,
        md: Option<&mut ModelDescription>,
    ) -> Result<(), ModelDescriptionError> {
        let (Some(var), Some(md)) = (pending, md) else {
            return Ok(());
        };
        let kind = var.kind.ok_or_else(|| {
            self.error_at_line(var.line, ErrorKind::MissingType { element: var.label })
        })?;
        md.model_variables.push(ScalarVariable {
            name: var.name,
            value_reference: var.value_reference,
            description: var.description,
            causality: var.causality,
            variability: var.variability,
            initial: var.initial,
            kind,
            line: var.line,
        });
        Ok(())
    }

    fn unknown(&self, element: &Element<'_>) -> Result<Unknown, ModelDescriptionError> {
        let index: usize = element.required("index")?;
        let dependencies = element
            .optional::<List<usize>>("dependencies")?
            .map(|l| l.0);
        let dependencies_kind = element
            .optional::<List<DependencyKind>>("dependenciesKind")?
            .map(|l| l.0);
        let line = self.line(element.start);
        if let (Some(deps), Some(kinds)) = (&dependencies, &dependencies_kind) {
            if deps.len() != kinds.len() {
                return Err(self.error_at_line(
                    line,
                    ErrorKind::DependencyKindCount {
                        element: format!("Unknown index=\"{index}\""),
                        dependencies: deps.len(),
                        kinds: kinds.len(),
                    },
                ));
            }
        }
        Ok(Unknown {
            index,
            dependencies,
            dependencies_kind,
            line,
        })
    }

    /// Checks what needs the whole file: unique names, indices in range.
    fn check_structure(&self, md: &ModelDescription) -> Result<(), ModelDescriptionError> {
        let mut first_line: HashMap<&str, usize> = HashMap::new();
        for var in &md.model_variables {
            if let Some(&line) = first_line.get(var.name.as_str()) {
                return Err(self.error_at_line(
                    var.line,
                    ErrorKind::DuplicateName {
                        name: var.name.clone(),
                        first_line: line,
                    },
                ));
            }
            first_line.insert(&var.name, var.line);
        }
        let count = md.model_variables.len();
        let structure = &md.model_structure;
        let lists = [
            ("Outputs", &structure.outputs),
            ("Derivatives", &structure.derivatives),
            ("InitialUnknowns", &structure.initial_unknowns),
        ];
        for (list, unknowns) in lists {
            for unknown in unknowns {
                let deps = unknown.dependencies.iter().flatten();
                for &index in std::iter::once(&unknown.index).chain(deps) {
                    if index == 0 || index > count {
                        return Err(self.error_at_line(
                            unknown.line,
                            ErrorKind::IndexOutOfRange {
                                index,
                                element: format!("Unknown in {list}"),
                                count,
                            },
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

fn to_usize(offset: u64) -> usize {
    usize::try_from(offset).unwrap_or(usize::MAX)
}

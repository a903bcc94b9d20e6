//! modelDescription.xml parsing: fields of a valid file, and located errors
//! (file, line, attribute) for broken ones.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

use cosim_runner::import::model_description::{
    DependencyKind, ErrorKind, Initial, ModelDescription, ModelDescriptionError, Unknown,
};
use cosim_runner::import::{BaseType, Causality, Variability, VariableKind};

const VALID: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FlexArm"
  guid="{0b9a6f3e-1111-2222-3333-444455556666}"
  description="one &amp; only"
  generationTool="hand">
  <CoSimulation modelIdentifier="FlexArm" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="1" canSerializeFMUstate="false" maxOutputDerivativeOrder="0">
    <SourceFiles><File name="x.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="a" value="1"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logAll" description="everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" tolerance="1e-6" stepSize="0.001"/>
  <VendorAnnotations><Tool name="x"><Anything goes="here"/></Tool></VendorAnnotations>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent"><Real unit="s"/></ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="tau" valueReference="1" causality="input" description="torque"
        vendorAttribute="ignored">
      <Real start="0" unit="N.m" min="-INF" max="5.5"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="theta" valueReference="2" causality="output" initial="exact">
      <Real start="0.1" unit="rad"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="n" valueReference="3" causality="parameter" variability="fixed">
      <Integer start="-3" min="-10" max="10"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="on" valueReference="4" causality="parameter" variability="tunable">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="tag" valueReference="5" causality="parameter" variability="fixed">
      <String start="a&lt;b"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="mode" valueReference="6" causality="parameter" variability="fixed">
      <Enumeration declaredType="Mode" start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="2" dependenciesKind="dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

fn parse(text: &str) -> Result<ModelDescription, ModelDescriptionError> {
    ModelDescription::parse(text, "modelDescription.xml")
}

/// `VALID` with `from` replaced by `to` (which must occur exactly once).
fn broken(from: &str, to: &str) -> String {
    assert_eq!(VALID.matches(from).count(), 1, "{from}");
    VALID.replace(from, to)
}

fn line_of(text: &str, needle: &str) -> usize {
    let at = text.find(needle).unwrap();
    text[..at].matches('\n').count() + 1
}

#[test]
fn valid_description_fields() {
    let md = parse(VALID).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "FlexArm");
    assert_eq!(md.guid, "{0b9a6f3e-1111-2222-3333-444455556666}");
    assert_eq!(md.description.as_deref(), Some("one & only"));
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "FlexArm");
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(cs.can_get_and_set_fmu_state);
    assert!(!cs.can_serialize_fmu_state);
    assert!(!cs.can_be_instantiated_only_once_per_process);
    assert!(!md.has_model_exchange);
    let de = md.default_experiment.unwrap();
    assert_eq!((de.start_time, de.stop_time), (Some(0.0), Some(10.0)));
    assert_eq!((de.tolerance, de.step_size), (Some(1e-6), Some(0.001)));
    assert_eq!(md.unit_definitions, ["rad", "rad/s"]);
    assert_eq!(md.log_categories.len(), 1);
    assert_eq!(md.log_categories[0].name, "logAll");
    assert_eq!(
        md.log_categories[0].description.as_deref(),
        Some("everything")
    );

    assert_eq!(md.model_variables.len(), 7);
    let time = &md.model_variables[0];
    assert_eq!(time.causality, Causality::Independent);
    assert_eq!(time.variability, Variability::Continuous);
    let tau = md.variable("tau").unwrap();
    assert_eq!(tau.value_reference, 1);
    assert_eq!(tau.description.as_deref(), Some("torque"));
    assert_eq!(tau.causality, Causality::Input);
    assert_eq!(tau.line, line_of(VALID, "name=\"tau\""));
    match &tau.kind {
        VariableKind::Real {
            start,
            unit,
            min,
            max,
            ..
        } => {
            assert_eq!(*start, Some(0.0));
            assert_eq!(unit.as_deref(), Some("N.m"));
            assert_eq!(*min, Some(f64::NEG_INFINITY));
            assert_eq!(*max, Some(5.5));
        }
        other => panic!("{other:?}"),
    }
    let theta = md.variable("theta").unwrap();
    assert_eq!(theta.initial, Some(Initial::Exact));
    assert_eq!(theta.kind.base_type(), BaseType::Real);
    let n = md.variable("n").unwrap();
    assert_eq!(n.variability, Variability::Fixed);
    assert!(matches!(
        n.kind,
        VariableKind::Integer {
            start: Some(-3),
            min: Some(-10),
            max: Some(10),
            ..
        }
    ));
    assert!(matches!(
        md.variable("on").unwrap().kind,
        VariableKind::Boolean {
            start: Some(true),
            ..
        }
    ));
    assert!(
        matches!(&md.variable("tag").unwrap().kind, VariableKind::String { start: Some(s), .. } if s == "a<b")
    );
    assert!(
        matches!(&md.variable("mode").unwrap().kind, VariableKind::Enumeration { declared_type, start: Some(1), .. } if declared_type == "Mode")
    );

    let outputs = &md.model_structure.outputs;
    assert_eq!(
        outputs,
        &[Unknown {
            index: 3,
            dependencies: Some(vec![2]),
            dependencies_kind: Some(vec![DependencyKind::Dependent]),
            line: line_of(VALID, "<Unknown index=\"3\" dependencies"),
        }]
    );
    assert_eq!(md.model_structure.initial_unknowns[0].dependencies, None);
}

fn assert_error(text: &str, line_needle: &str, expected: ErrorKind) -> ModelDescriptionError {
    let err = parse(text).unwrap_err();
    assert_eq!(err.file, "modelDescription.xml");
    assert_eq!(err.line, line_of(text, line_needle), "{err}");
    assert_eq!(err.kind, expected, "{err}");
    err
}

#[test]
fn bad_value_reference_names_line_attribute_and_variable() {
    let text = broken(
        r#"name="theta" valueReference="2""#,
        r#"name="theta" valueReference="abc""#,
    );
    let err = assert_error(
        &text,
        "valueReference=\"abc\"",
        ErrorKind::BadAttribute {
            attribute: "valueReference",
            value: "abc".into(),
            element: "ScalarVariable \"theta\"".into(),
            expected: "an unsigned integer",
        },
    );
    let line = line_of(&text, "valueReference=\"abc\"");
    assert_eq!(
        err.to_string(),
        format!(
            "modelDescription.xml:{line}: attribute valueReference=\"abc\" of ScalarVariable \"theta\" is not an unsigned integer"
        )
    );
}

#[test]
fn attribute_on_a_continuation_line_gets_that_line() {
    // `description` of "tau" is on the tag's first line, `vendorAttribute`
    // on the next; a bad causality placed there is reported on its own line.
    let text = broken(r#"vendorAttribute="ignored""#, r#"causality="foo""#).replace(
        r#"causality="input" description="torque""#,
        r#"description="torque""#,
    );
    assert_error(
        &text,
        "causality=\"foo\"",
        ErrorKind::BadAttribute {
            attribute: "causality",
            value: "foo".into(),
            element: "ScalarVariable \"tau\"".into(),
            expected:
                "a causality (parameter, calculatedParameter, input, output, local, independent)",
        },
    );
}

#[test]
fn illegal_enumerations_and_numbers_are_errors() {
    let text = broken(r#"variability="tunable""#, r#"variability="sometimes""#);
    let err = parse(&text).unwrap_err();
    assert_eq!(err.line, line_of(&text, "sometimes"));
    assert!(
        matches!(
            err.kind,
            ErrorKind::BadAttribute {
                attribute: "variability",
                ..
            }
        ),
        "{err}"
    );

    let text = broken(r#"initial="exact""#, r#"initial="guess""#);
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(
            err.kind,
            ErrorKind::BadAttribute {
                attribute: "initial",
                ..
            }
        ),
        "{err}"
    );

    let text = broken(r#"max="5.5""#, r#"max="five""#);
    assert_error(
        &text,
        "max=\"five\"",
        ErrorKind::BadAttribute {
            attribute: "max",
            value: "five".into(),
            element: "Real of ScalarVariable \"tau\"".into(),
            expected: "a real number",
        },
    );

    let text = broken(r#"<Boolean start="true"/>"#, r#"<Boolean start="yes"/>"#);
    let err = parse(&text).unwrap_err();
    assert_eq!(err.line, line_of(&text, "start=\"yes\""));
    assert!(
        err.to_string()
            .contains("attribute start=\"yes\" of Boolean of ScalarVariable \"on\""),
        "{err}"
    );

    let text = broken(r#"stopTime="10""#, r#"stopTime="ten""#);
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(
            err.kind,
            ErrorKind::BadAttribute {
                attribute: "stopTime",
                ..
            }
        ),
        "{err}"
    );

    let text = broken(
        r#"canGetAndSetFMUstate="1""#,
        r#"canGetAndSetFMUstate="maybe""#,
    );
    let err = parse(&text).unwrap_err();
    assert_eq!(err.line, line_of(&text, "maybe"));
    assert!(
        matches!(
            err.kind,
            ErrorKind::BadAttribute {
                attribute: "canGetAndSetFMUstate",
                ..
            }
        ),
        "{err}"
    );

    let text = broken(
        r#"dependenciesKind="dependent""#,
        r#"dependenciesKind="sometimes""#,
    );
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(
            err.kind,
            ErrorKind::BadAttribute {
                attribute: "dependenciesKind",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn wrong_fmi_version_is_an_error_on_its_line() {
    let text = broken(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#);
    assert_error(&text, "fmiVersion", ErrorKind::WrongVersion("3.0".into()));
    let text = broken(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#);
    let err = parse(&text).unwrap_err();
    assert_eq!(
        err.to_string(),
        "modelDescription.xml:3: fmiVersion=\"1.0\" is not supported, expected \"2.0\""
    );
}

#[test]
fn malformed_xml_is_an_error_with_its_line() {
    let text = broken(
        "</ScalarVariable>\n    <!-- 4 -->",
        "</ScalarVar>\n    <!-- 4 -->",
    );
    let err = parse(&text).unwrap_err();
    assert!(matches!(err.kind, ErrorKind::Xml(_)), "{err}");
    assert_eq!(err.line, line_of(&text, "</ScalarVar>"), "{err}");

    let text = broken(r#"<Unit name="rad/s"/>"#, r#"<Unit name="rad/s/>"#);
    let err = parse(&text).unwrap_err();
    assert!(matches!(err.kind, ErrorKind::Xml(_)), "{err}");

    let err = parse("").unwrap_err();
    assert_eq!(err.kind, ErrorKind::NoRoot);
    let err = parse("<?xml version=\"1.0\"?>\n<fmiModel fmiVersion=\"2.0\"/>").unwrap_err();
    assert_eq!(
        (err.line, err.kind),
        (2, ErrorKind::WrongRoot("fmiModel".into()))
    );
}

#[test]
fn structural_errors_are_located() {
    let text = broken(
        r#"name="n" valueReference="3""#,
        r#"name="tau" valueReference="3""#,
    );
    let err = assert_error(
        &text,
        "<ScalarVariable name=\"tau\" valueReference=\"3\"",
        ErrorKind::DuplicateName {
            name: "tau".into(),
            first_line: line_of(&text, "name=\"tau\""),
        },
    );
    assert!(err.to_string().contains("already used"), "{err}");

    let text = broken(r#"<Unknown index="3"/>"#, r#"<Unknown index="8"/>"#);
    let err = assert_error(
        &text,
        "<Unknown index=\"8\"/>",
        ErrorKind::IndexOutOfRange {
            index: 8,
            element: "Unknown in InitialUnknowns".into(),
            count: 7,
        },
    );
    assert!(err.to_string().contains("index 8"), "{err}");

    let text = broken(r#"<Boolean start="true"/>"#, "");
    assert_error(
        &text,
        "name=\"on\"",
        ErrorKind::MissingType {
            element: "ScalarVariable \"on\"".into(),
        },
    );

    let text = broken(r#" valueReference="4""#, "");
    assert_error(
        &text,
        "name=\"on\"",
        ErrorKind::MissingAttribute {
            attribute: "valueReference",
            element: "ScalarVariable \"on\"".into(),
        },
    );

    let text = broken(
        r#"dependencies="2" dependenciesKind="dependent""#,
        r#"dependencies="2 1" dependenciesKind="dependent""#,
    );
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(
            err.kind,
            ErrorKind::DependencyKindCount {
                dependencies: 2,
                kinds: 1,
                ..
            }
        ),
        "{err}"
    );
}

/// The master reuses an output read before an input was set only when the output declares it
/// depends on no input.
#[test]
fn only_outputs_declaring_no_dependencies_are_without_feedthrough() {
    let theta = 2;
    let md = parse(VALID).unwrap();
    assert!(!md.output_without_feedthrough(theta), "depends on tau");
    let md = parse(&broken(
        r#"dependencies="2" dependenciesKind="dependent""#,
        r#"dependencies="""#,
    ))
    .unwrap();
    assert!(md.output_without_feedthrough(theta));
    assert!(!md.output_without_feedthrough(1), "tau is an input");
    assert!(
        !md.output_without_feedthrough(99),
        "no such value reference"
    );
    let md = parse(&broken(
        r#" dependencies="2" dependenciesKind="dependent""#,
        "",
    ))
    .unwrap();
    assert!(
        !md.output_without_feedthrough(theta),
        "no attribute: depends on every input"
    );
}

/// VALID with vendor annotations nested `levels` deep in all (root included).
fn nested(levels: usize) -> String {
    let inner = levels - 3; // fmiModelDescription, VendorAnnotations, Tool
    let annotations = format!(
        "<VendorAnnotations><Tool name=\"deep\">{}{}</Tool></VendorAnnotations>\n  <ModelVariables>",
        "<a>".repeat(inner),
        "</a>".repeat(inner)
    );
    VALID.replacen("<ModelVariables>", &annotations, 1)
}

#[test]
fn nesting_up_to_the_depth_limit_parses_and_one_level_more_is_refused() {
    use cosim_runner::import::model_description::MAX_DEPTH;
    let md = ModelDescription::parse(&nested(MAX_DEPTH), "deep.xml").expect("at the limit");
    assert_eq!(md.model_name, "FlexArm");
    let err = ModelDescription::parse(&nested(MAX_DEPTH + 1), "deep.xml").unwrap_err();
    assert_eq!(
        err.kind,
        ErrorKind::TooDeep {
            element: "a".into(),
            limit: MAX_DEPTH
        },
        "{err}"
    );
    assert!(err.to_string().starts_with("deep.xml:"), "{err}");
}

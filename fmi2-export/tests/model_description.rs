//! The generated modelDescription.xml of the test model, and the definition checks.

// Test code: an unwrap that fails is the test failing (clippy.toml allows it in #[test]
// functions; this covers the helpers).
#![allow(clippy::unwrap_used)]

mod common;

use std::collections::HashMap;

use common::*;
use fmi2_export::{
    model_description_xml, validate_definition, Causality, FmuDefinition, Initial, LogCategory,
    Variability, Variable, VariableType,
};
use quick_xml::events::Event;
use quick_xml::Reader;
use quick_xml::XmlVersion;

/// Every element (start or empty) with its attributes, in document order.
fn elements(xml: &str) -> Vec<(String, HashMap<String, String>)> {
    let mut reader = Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = AsRef::<str>::as_ref(&e.name()).to_string();
                let attributes = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        let key = AsRef::<str>::as_ref(&a.key).to_string();
                        (
                            key,
                            a.normalized_value(XmlVersion::Implicit1_0)
                                .unwrap()
                                .into_owned(),
                        )
                    })
                    .collect();
                out.push((name, attributes));
            }
            Event::Eof => return out,
            _ => {}
        }
    }
}

fn first<'a>(
    all: &'a [(String, HashMap<String, String>)],
    name: &str,
) -> &'a HashMap<String, String> {
    &all.iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .1
}

fn attr<'a>(element: &'a HashMap<String, String>, key: &str) -> Option<&'a str> {
    element.get(key).map(String::as_str)
}

#[test]
fn the_test_model_is_valid() {
    assert_eq!(validate_definition(&DEFINITION), Vec::<String>::new());
}

#[test]
fn model_description_declares_identity_capabilities_and_units() {
    let xml = model_description_xml(&DEFINITION);
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"));
    let all = elements(&xml);
    let root = first(&all, "fmiModelDescription");
    assert_eq!(attr(root, "fmiVersion"), Some("2.0"));
    assert_eq!(attr(root, "guid"), Some(GUID));
    assert_eq!(
        attr(root, "description"),
        Some("Damped oscillator <test> & \"friends\"")
    );
    assert_eq!(
        attr(root, "generationTool"),
        Some(concat!("flexlink-fmi ", env!("CARGO_PKG_VERSION")))
    );
    assert_eq!(attr(root, "variableNamingConvention"), Some("structured"));
    assert_eq!(attr(root, "numberOfEventIndicators"), Some("0"));
    let cs = first(&all, "CoSimulation");
    for (key, value) in [
        ("modelIdentifier", "oscillator"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("needsExecutionTool", "false"),
        ("providesDirectionalDerivative", "false"),
    ] {
        assert_eq!(attr(cs, key), Some(value), "{key}");
    }
    let order: Vec<&str> = all
        .iter()
        .map(|(n, _)| n.as_str())
        .filter(|n| {
            [
                "CoSimulation",
                "UnitDefinitions",
                "LogCategories",
                "DefaultExperiment",
                "ModelVariables",
                "ModelStructure",
            ]
            .contains(n)
        })
        .collect();
    assert_eq!(
        order,
        [
            "CoSimulation",
            "UnitDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure"
        ]
    );

    let units: Vec<&str> = all
        .iter()
        .filter(|(n, _)| n == "Unit")
        .map(|(_, a)| a["name"].as_str())
        .collect();
    assert_eq!(
        units,
        ["J", "N", "N.s/m", "N/m", "kg", "m", "m/s", "m/s2", "rad/s", "s"]
    );
    let position = all
        .iter()
        .position(|(n, a)| n == "Unit" && a["name"] == "N/m")
        .unwrap();
    let base = &all[position + 1].1;
    assert_eq!(
        (attr(base, "kg"), attr(base, "s"), attr(base, "m")),
        (Some("1"), Some("-2"), None)
    );
    let categories = all.iter().filter(|(n, _)| n == "Category").count();
    assert_eq!(categories, 6);
    let experiment = first(&all, "DefaultExperiment");
    assert_eq!(attr(experiment, "stopTime"), Some("10.0"));
    assert_eq!(attr(experiment, "stepSize"), Some("0.01"));
}

#[test]
fn model_variables_follow_the_table_and_round_trip_start_values() {
    let all = elements(&model_description_xml(&DEFINITION));
    let variables: Vec<usize> = all
        .iter()
        .enumerate()
        .filter(|(_, (n, _))| n == "ScalarVariable")
        .map(|(i, _)| i)
        .collect();
    assert_eq!(variables.len(), VARIABLES.len());
    for (&i, v) in variables.iter().zip(VARIABLES.iter()) {
        let (element, typed) = (&all[i].1, &all[i + 1]);
        assert_eq!(attr(element, "name"), Some(v.name));
        assert_eq!(
            attr(element, "valueReference"),
            Some(v.value_reference.to_string().as_str())
        );
        assert_eq!(
            attr(element, "initial").is_some(),
            v.initial.is_some(),
            "{}",
            v.name
        );
        match v.kind {
            VariableType::Real { start, unit, .. } => {
                assert_eq!(typed.0, "Real");
                let parsed = attr(&typed.1, "start").map(|s| s.parse::<f64>().unwrap().to_bits());
                assert_eq!(parsed, start.map(f64::to_bits), "{}", v.name);
                assert_eq!(attr(&typed.1, "unit"), unit);
            }
            VariableType::Integer { start, .. } => {
                assert_eq!(typed.0, "Integer");
                assert_eq!(
                    attr(&typed.1, "start").map(|s| s.parse::<i32>().unwrap()),
                    start
                );
            }
            VariableType::Boolean { start } => {
                assert_eq!(typed.0, "Boolean");
                assert_eq!(
                    attr(&typed.1, "start"),
                    start.map(|b| if b { "true" } else { "false" })
                );
            }
        }
    }
    let time = &all[variables[0]].1;
    assert_eq!(
        (attr(time, "causality"), attr(time, "variability")),
        (Some("independent"), Some("continuous"))
    );
    let x0 = &all[variables[4] + 1].1;
    assert_eq!(attr(x0, "start"), Some("0.30000000000000004"));
    let m = &all[variables[1] + 1].1;
    assert_eq!(
        (attr(m, "min"), attr(m, "max")),
        (Some("0.001"), Some("1000.0"))
    );
}

#[test]
fn model_structure_lists_outputs_and_initial_unknowns() {
    let xml = model_description_xml(&DEFINITION);
    let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    let initial =
        &xml[xml.find("<InitialUnknowns>").unwrap()..xml.find("</InitialUnknowns>").unwrap()];
    let unknowns = |section: &str| -> Vec<(String, Option<String>, Option<String>)> {
        elements(&format!(
            "<r>{}</r>",
            &section[section.find('>').unwrap() + 1..]
        ))
        .into_iter()
        .filter(|(n, _)| n == "Unknown")
        .map(|(_, a)| {
            (
                a["index"].clone(),
                a.get("dependencies").cloned(),
                a.get("dependenciesKind").cloned(),
            )
        })
        .collect()
    };
    let s = |x: &str| Some(x.to_string());
    assert_eq!(
        unknowns(outputs),
        [
            ("7".into(), s(""), None),
            ("8".into(), s(""), None),
            ("9".into(), s("6"), s("dependent")),
            ("11".into(), s(""), None),
        ]
    );
    assert_eq!(
        unknowns(initial),
        [
            ("7".into(), None, None),
            ("8".into(), None, None),
            (
                "9".into(),
                s("2 3 5 6"),
                s("dependent dependent dependent dependent")
            ),
            ("10".into(), s("2 3"), s("dependent dependent")),
            ("11".into(), None, None),
        ]
    );
}

const fn real(
    vr: u32,
    name: &'static str,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    start: Option<f64>,
    unit: Option<&'static str>,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        description: "",
        causality,
        variability,
        initial,
        kind: VariableType::Real {
            start,
            unit,
            min: None,
            max: None,
        },
        output_dependencies: &[],
        initial_dependencies: None,
        derivative_of: None,
        nominal: None,
    }
}

static BAD_VARIABLES: [Variable; 14] = [
    Variable::real_parameter(1, "p", 1.0, Some("kg"), ""),
    Variable::real_parameter(1, "p", 1.0, Some("furlong"), ""),
    real(
        3,
        "in_with_initial",
        Causality::Input,
        Variability::Continuous,
        Some(Initial::Exact),
        Some(0.0),
        None,
    ),
    real(
        4,
        "in_without_start",
        Causality::Input,
        Variability::Continuous,
        None,
        None,
        None,
    ),
    real(
        5,
        "calc_with_start",
        Causality::Output,
        Variability::Continuous,
        Some(Initial::Calculated),
        Some(1.0),
        None,
    ),
    real(
        6,
        "continuous_parameter",
        Causality::Parameter,
        Variability::Continuous,
        None,
        Some(1.0),
        None,
    ),
    Variable {
        name: "int_continuous",
        value_reference: 7,
        description: "",
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        kind: VariableType::Integer {
            start: None,
            min: None,
            max: None,
        },
        output_dependencies: &[],
        initial_dependencies: None,
        derivative_of: None,
        nominal: None,
    },
    Variable::real_output(8, "depends_on_parameter", None, "").output_depends_on(&[1]),
    Variable::real_output(9, "depends_on_nothing_known", None, "").output_depends_on(&[99]),
    Variable::real_parameter(10, "initial_deps_on_parameter", 0.0, None, "")
        .initially_depends_on(&[1]),
    Variable::real_output(11, "initial_dep_on_output", None, "").initially_depends_on(&[8]),
    real(
        12,
        "exact_without_start",
        Causality::Local,
        Variability::Continuous,
        Some(Initial::Exact),
        None,
        None,
    ),
    real(
        13,
        "time",
        Causality::Independent,
        Variability::Continuous,
        None,
        Some(0.0),
        None,
    ),
    Variable::real_parameter(14, "out_of_range", 5.0, None, "").with_range(0.0, 1.0),
];

static BAD_DEFINITION: FmuDefinition = FmuDefinition {
    model_identifier: "9lives",
    guid: " ",
    variables: &BAD_VARIABLES,
    log_categories: &[LogCategory {
        name: "logEvents",
        description: "",
    }],
    default_experiment: fmi2_export::DefaultExperiment {
        start_time: 1.0,
        stop_time: 0.0,
        tolerance: 1e-6,
        step_size: 0.1,
    },
    ..DEFINITION
};

#[test]
fn validation_names_every_violation() {
    let problems = validate_definition(&BAD_DEFINITION);
    let expected = [
        "modelIdentifier \"9lives\" is not a C identifier",
        "guid is empty",
        "DefaultExperiment",
        "log category \"logStatusError\"",
        "value reference 1 is used twice",
        "variable name \"p\" is used twice",
        "p: unit \"furlong\" is not in the unit table",
        "in_with_initial: initial exact is not allowed",
        "in_without_start: an input needs a start value",
        "calc_with_start: a calculated variable must not have a start value",
        "continuous_parameter: causality parameter with variability continuous is not allowed",
        "int_continuous: only Real variables can be continuous",
        "depends_on_parameter: output dependency p is neither an input nor a continuous state",
        "depends_on_nothing_known: output dependency on unknown value reference 99",
        "initial_deps_on_parameter: initial dependencies given, but it is no initial unknown",
        "initial_dep_on_output: initial dependency depends_on_parameter is no input",
        "exact_without_start: initial exact or approx needs a start value",
        "time: the independent variable must not have a start value",
        "out_of_range: start 5.0 lies outside",
    ];
    for needle in expected {
        assert!(
            problems.iter().any(|p| p.contains(needle)),
            "missing {needle:?} in {problems:#?}"
        );
    }
    // An unknown unit still yields a well-formed description.
    let xml = model_description_xml(&BAD_DEFINITION);
    assert!(elements(&xml)
        .iter()
        .any(|(n, a)| n == "Unit" && a["name"] == "furlong"));
}

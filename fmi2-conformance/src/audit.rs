//! An independent audit of a generated `modelDescription.xml` for the ModelStructure rules that
//! fmpy's validation does not check: unique value references per base type,
//! no `initial` on inputs, every output listed once in `<Outputs>` in index order, every state
//! derivative (a Real with `derivative`) once in `<Derivatives>` in index order, its state a
//! Real that is no derivative itself and has no other derivative, `<InitialUnknowns>` exactly
//! the outputs, states and state derivatives with `initial` approx/calculated (plus calculated
//! parameters), sorted, no duplicates, dependencies ascending and pointing at knowns (inputs,
//! the independent variable and, for `<Outputs>` and `<Derivatives>`, the continuous states).
//!
//! It parses the XML text itself rather than trusting the table it was generated from, so a bug
//! in the writer shows up here. [`committed_model_description_problems`] adds the comparison
//! of a committed file with the generated one and the table's own rules.

use std::collections::{BTreeMap, BTreeSet};

use fmi2_export::FmuDefinition;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

#[derive(Clone, Debug, Default)]
struct ParsedVariable {
    name: String,
    value_reference: String,
    causality: String,
    initial: Option<String>,
    base_type: String,
    /// The `derivative` attribute of a Real: the index of its state.
    derivative: Option<String>,
}

#[derive(Clone, Debug)]
struct Unknown {
    index: usize,
    dependencies: Option<Vec<usize>>,
    kinds: Option<usize>,
}

fn attribute(element: &BytesStart<'_>, name: &str) -> Option<String> {
    element
        .try_get_attribute(name)
        .ok()
        .flatten()
        .map(|a| a.value.into_owned())
}

fn unknown(element: &BytesStart<'_>, problems: &mut Vec<String>) -> Option<Unknown> {
    let index = attribute(element, "index").and_then(|i| i.parse().ok());
    let Some(index) = index else {
        problems.push("an <Unknown> has no valid index".into());
        return None;
    };
    let dependencies = attribute(element, "dependencies").map(|list| {
        list.split_whitespace()
            .filter_map(|d| match d.parse() {
                Ok(d) => Some(d),
                Err(_) => {
                    problems.push(format!(
                        "<Unknown index=\"{index}\">: dependency {d:?} is not an index"
                    ));
                    None
                }
            })
            .collect()
    });
    let kinds = attribute(element, "dependenciesKind").map(|k| k.split_whitespace().count());
    Some(Unknown {
        index,
        dependencies,
        kinds,
    })
}

/// Problems found in `xml`; empty when it follows the rules.
pub fn audit_model_description_xml(xml: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let mut variables: Vec<ParsedVariable> = Vec::new();
    let mut outputs: Vec<Unknown> = Vec::new();
    let mut derivatives: Vec<Unknown> = Vec::new();
    let mut initial_unknowns: Vec<Unknown> = Vec::new();
    let mut section = "";
    let mut current: Option<ParsedVariable> = None;
    let mut reader = Reader::from_str(xml);
    loop {
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(error) => {
                problems.push(format!(
                    "XML error at byte {}: {error}",
                    reader.buffer_position()
                ));
                break;
            }
        };
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_empty = matches!(event, Event::Empty(_));
                match e.name().as_ref() {
                    "ScalarVariable" => {
                        let variable = ParsedVariable {
                            name: attribute(e, "name").unwrap_or_default(),
                            value_reference: attribute(e, "valueReference").unwrap_or_default(),
                            causality: attribute(e, "causality").unwrap_or_else(|| "local".into()),
                            initial: attribute(e, "initial"),
                            base_type: String::new(),
                            derivative: None,
                        };
                        if is_empty {
                            problems
                                .push(format!("variable {:?} has no type element", variable.name));
                            variables.push(variable);
                        } else {
                            current = Some(variable);
                        }
                    }
                    "Real" | "Integer" | "Boolean" | "String" | "Enumeration" => {
                        if let Some(variable) = current.as_mut() {
                            variable.base_type = e.name().as_ref().to_string();
                            variable.derivative = attribute(e, "derivative");
                        }
                    }
                    "Outputs" => section = "Outputs",
                    "Derivatives" => section = "Derivatives",
                    "InitialUnknowns" => section = "InitialUnknowns",
                    "Unknown" => {
                        if let Some(u) = unknown(e, &mut problems) {
                            match section {
                                "Outputs" => outputs.push(u),
                                "Derivatives" => derivatives.push(u),
                                "InitialUnknowns" => initial_unknowns.push(u),
                                _ => {}
                            }
                        }
                    }
                    _ => {}
                }
            }
            Event::End(ref e) if e.name().as_ref() == "ScalarVariable" => {
                if let Some(variable) = current.take() {
                    variables.push(variable);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }

    let mut seen: BTreeMap<(String, String), &str> = BTreeMap::new();
    let mut names = BTreeSet::new();
    for v in &variables {
        if let Some(other) = seen.insert((v.base_type.clone(), v.value_reference.clone()), &v.name)
        {
            problems.push(format!(
                "{} value reference {} is used by both {other:?} and {:?}",
                v.base_type, v.value_reference, v.name
            ));
        }
        if !names.insert(v.name.as_str()) {
            problems.push(format!("variable name {:?} appears twice", v.name));
        }
        if v.causality == "input" && v.initial.is_some() {
            problems.push(format!("input {:?} has an initial attribute", v.name));
        }
    }

    let variable_at = |index: usize| variables.get(index.wrapping_sub(1));
    let expected_outputs: Vec<usize> = (1..=variables.len())
        .filter(|&i| variables[i - 1].causality == "output")
        .collect();
    let listed_outputs: Vec<usize> = outputs.iter().map(|u| u.index).collect();
    if listed_outputs != expected_outputs {
        problems.push(format!(
            "<Outputs> lists {listed_outputs:?}, the outputs in index order are {expected_outputs:?}"
        ));
    }
    // State derivatives: every variable with a `derivative` attribute, listed once in
    // <Derivatives> in index order, pointing at a Real that is no state derivative itself.
    let mut states = BTreeSet::new();
    let mut expected_derivatives = Vec::new();
    for (i, v) in variables.iter().enumerate() {
        let Some(text) = &v.derivative else { continue };
        expected_derivatives.push(i + 1);
        match text.parse::<usize>().ok().and_then(|s| Some((s, variable_at(s)?))) {
            Some((s, state)) if state.base_type == "Real" && state.derivative.is_none() => {
                if !states.insert(s) {
                    problems.push(format!("state index {s} has more than one derivative"));
                }
            }
            _ => problems.push(format!(
                "{:?}: derivative=\"{text}\" is no index of a Real that is not itself a state derivative",
                v.name
            )),
        }
    }
    let listed_derivatives: Vec<usize> = derivatives.iter().map(|u| u.index).collect();
    if listed_derivatives != expected_derivatives {
        problems.push(format!(
            "<Derivatives> lists {listed_derivatives:?}, the state derivatives in index order are {expected_derivatives:?}"
        ));
    }
    let expected_initial: Vec<usize> = (1..=variables.len())
        .filter(|&i| {
            let v = &variables[i - 1];
            let approx_or_calculated = matches!(
                v.initial.as_deref(),
                Some("approx") | Some("calculated") | None
            );
            (v.causality == "output" && approx_or_calculated)
                || v.causality == "calculatedParameter"
                || ((v.derivative.is_some() || states.contains(&i))
                    && approx_or_calculated
                    && v.causality != "parameter")
        })
        .collect();
    let listed_initial: Vec<usize> = initial_unknowns.iter().map(|u| u.index).collect();
    if listed_initial != expected_initial {
        problems.push(format!(
            "<InitialUnknowns> lists {listed_initial:?}, expected exactly {expected_initial:?} in ascending order"
        ));
    }

    let state_names: BTreeSet<&str> = states
        .iter()
        .filter_map(|&s| variable_at(s).map(|v| v.name.as_str()))
        .collect();
    let is_output_known = |v: &ParsedVariable| {
        v.causality == "input"
            || v.causality == "independent"
            || state_names.contains(v.name.as_str())
    };
    let is_initial_known = |v: &ParsedVariable| {
        is_output_known(v)
            || matches!(v.initial.as_deref(), Some("exact") | Some("approx"))
                && v.causality != "output"
    };
    let mut check_dependencies =
        |section: &str, list: &[Unknown], is_known: &dyn Fn(&ParsedVariable) -> bool| {
            for u in list {
                let Some(dependencies) = &u.dependencies else {
                    if u.kinds.is_some() {
                        problems.push(format!(
                            "{section} index {}: dependenciesKind without dependencies",
                            u.index
                        ));
                    }
                    continue;
                };
                if dependencies.windows(2).any(|w| w[0] >= w[1]) {
                    problems.push(format!("{section} index {}: dependencies {dependencies:?} are not strictly ascending", u.index));
                }
                if let Some(kinds) = u.kinds {
                    if kinds != dependencies.len() {
                        problems.push(format!(
                            "{section} index {}: {kinds} dependenciesKind for {} dependencies",
                            u.index,
                            dependencies.len()
                        ));
                    }
                }
                for &d in dependencies {
                    match variable_at(d) {
                        Some(v) if is_known(v) => {}
                        Some(v) => problems.push(format!(
                        "{section} index {}: dependency {d} ({:?}, causality {}) is not a known",
                        u.index, v.name, v.causality
                    )),
                        None => problems.push(format!(
                            "{section} index {}: dependency {d} does not exist",
                            u.index
                        )),
                    }
                }
            }
        };
    check_dependencies("<Outputs>", &outputs, &is_output_known);
    check_dependencies("<Derivatives>", &derivatives, &is_output_known);
    check_dependencies("<InitialUnknowns>", &initial_unknowns, &is_initial_known);
    problems
}

/// Problems with the committed model description at `committed`: it must equal the one
/// generated from the table (regenerate with `make model-descriptions`), the table must pass
/// [`fmi2_export::validate_definition`] and the XML must pass
/// [`audit_model_description_xml`].
pub fn committed_model_description_problems(
    definition: &FmuDefinition,
    committed: &std::path::Path,
) -> Vec<String> {
    let generated = fmi2_export::model_description_xml(definition);
    let mut problems = fmi2_export::validate_definition(definition);
    match std::fs::read_to_string(committed) {
        Ok(text) if text == generated => {}
        Ok(_) => problems.push(format!(
            "{} differs from the description generated from the variable table: run `make model-descriptions`",
            committed.display()
        )),
        Err(error) => problems.push(format!("{}: {error}", committed.display())),
    }
    problems.extend(audit_model_description_xml(&generated));
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    fn description(variables: &str, structure: &str) -> String {
        format!(
            "<fmiModelDescription><ModelVariables>{variables}</ModelVariables>\
             <ModelStructure>{structure}</ModelStructure></fmiModelDescription>"
        )
    }

    const INPUT: &str = r#"<ScalarVariable name="u" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>"#;
    const PARAMETER: &str = r#"<ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>"#;
    const OUTPUT: &str = r#"<ScalarVariable name="y" valueReference="3" causality="output" initial="calculated"><Real/></ScalarVariable>"#;

    #[test]
    fn a_correct_structure_has_no_problem() {
        let xml = description(
            &format!("{INPUT}{PARAMETER}{OUTPUT}"),
            r#"<Outputs><Unknown index="3" dependencies="1" dependenciesKind="dependent"/></Outputs>
               <InitialUnknowns><Unknown index="3" dependencies="1 2"/></InitialUnknowns>"#,
        );
        assert_eq!(audit_model_description_xml(&xml), Vec::<String>::new());
    }

    #[test]
    fn finds_each_rule_violation() {
        let input_with_initial = INPUT.replace(
            "causality=\"input\"",
            "causality=\"input\" initial=\"exact\"",
        );
        let duplicate = OUTPUT
            .replace("name=\"y\"", "name=\"z\"")
            .replace("valueReference=\"3\"", "valueReference=\"2\"");
        let xml = description(
            &format!("{input_with_initial}{PARAMETER}{OUTPUT}{duplicate}"),
            r#"<Outputs><Unknown index="4"/><Unknown index="3" dependencies="2"/></Outputs>
               <InitialUnknowns><Unknown index="4"/><Unknown index="3" dependencies="2 1"/></InitialUnknowns>"#,
        );
        let problems = audit_model_description_xml(&xml);
        let expect = [
            "input \"u\" has an initial attribute",
            "Real value reference 2 is used by both \"k\" and \"z\"",
            "<Outputs> lists [4, 3]",
            "<InitialUnknowns> lists [4, 3]",
            "<Outputs> index 3: dependency 2 (\"k\", causality parameter) is not a known",
            "<InitialUnknowns> index 3: dependencies [2, 1] are not strictly ascending",
        ];
        for e in expect {
            assert!(
                problems.iter().any(|p| p.starts_with(e)),
                "missing {e:?} in {problems:#?}"
            );
        }
    }

    #[test]
    fn checks_the_state_derivatives_and_their_structure() {
        let state = r#"<ScalarVariable name="x" valueReference="4" causality="output" initial="calculated"><Real/></ScalarVariable>"#;
        let derivative = r#"<ScalarVariable name="der(x)" valueReference="5" causality="local" initial="calculated"><Real derivative="4"/></ScalarVariable>"#;
        let variables = format!("{INPUT}{PARAMETER}{OUTPUT}{state}{derivative}");
        let good = description(
            &variables,
            r#"<Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies="4"/></Outputs>
               <Derivatives><Unknown index="5" dependencies="1 4"/></Derivatives>
               <InitialUnknowns><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/></InitialUnknowns>"#,
        );
        assert_eq!(audit_model_description_xml(&good), Vec::<String>::new());
        // No <Derivatives>, the derivative missing among the initial unknowns, a dependency on
        // a parameter, a derivative of a derivative.
        let bad = description(
            &variables.replace("derivative=\"4\"", "derivative=\"5\""),
            r#"<Outputs><Unknown index="3" dependencies="2"/><Unknown index="4" dependencies="4"/></Outputs>
               <InitialUnknowns><Unknown index="3"/><Unknown index="4"/></InitialUnknowns>"#,
        );
        let problems = audit_model_description_xml(&bad);
        for expected in [
            "<Derivatives> lists [], the state derivatives in index order are [5]",
            "\"der(x)\": derivative=\"5\" is no index of a Real that is not itself a state derivative",
            "<Outputs> index 3: dependency 2 (\"k\", causality parameter) is not a known",
            "<InitialUnknowns> lists [3, 4]",
        ] {
            assert!(
                problems.iter().any(|p| p.starts_with(expected)),
                "missing {expected:?} in {problems:#?}"
            );
        }
    }
}

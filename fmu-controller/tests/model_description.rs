//! The variable table is the single source of truth: the committed model description is the
//! one generated from it, it follows the ModelStructure rules, and the model serves exactly it.

use std::path::Path;

use fmi2_conformance::{committed_model_description_problems, table_and_model_agree};

#[test]
fn committed_model_description_is_generated_and_well_formed() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/FuzzyTSMC.xml");
    assert_eq!(
        committed_model_description_problems(&fuzzy_tsmc::DEFINITION, &committed),
        Vec::<String>::new()
    );
}

#[test]
fn variable_table_and_value_reference_switches_agree() {
    assert_eq!(
        table_and_model_agree(&fuzzy_tsmc::DEFINITION, 0.0),
        Vec::<String>::new()
    );
}

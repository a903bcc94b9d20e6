//! Prints the FuzzyTSMC model description generated from the variable table
//! (`make model-descriptions` writes it to `modelDescription/FuzzyTSMC.xml`).

fn main() {
    print!(
        "{}",
        fmi2_export::model_description_xml(&fuzzy_tsmc::DEFINITION)
    );
}

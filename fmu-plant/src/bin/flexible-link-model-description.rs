//! Prints the FlexibleLink model description generated from the variable table
//! (`make model-descriptions` writes it to `modelDescription/FlexibleLink.xml`).

fn main() {
    print!(
        "{}",
        fmi2_export::model_description_xml(&flexible_link::DEFINITION)
    );
}

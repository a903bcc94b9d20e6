//! `fmu-pack`: packs a built FMU shared library and its model description into an `.fmu`
//! archive laid out as FMI 2.0 requires (`modelDescription.xml` at the root,
//! `binaries/linux64/<modelIdentifier>.so`, optional `documentation/`), written atomically.

#![deny(missing_docs, clippy::undocumented_unsafe_blocks)]

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use quick_xml::events::Event;
use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

/// Pack an FMI 2.0 Co-Simulation FMU.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// The model description to put at the archive's root.
    #[arg(long)]
    model_description: PathBuf,
    /// The shared library built for linux64.
    #[arg(long)]
    library: PathBuf,
    /// Files to put under `documentation/` (the first one becomes `index.html` if it is HTML).
    #[arg(long)]
    documentation: Vec<PathBuf>,
    /// The `.fmu` file to write.
    #[arg(long)]
    output: PathBuf,
}

#[derive(Debug, thiserror::Error)]
enum PackError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: no modelIdentifier attribute found in the <CoSimulation> element")]
    NoModelIdentifier { path: PathBuf },
    #[error("{path}: modelIdentifier {identifier:?} is not a C identifier")]
    BadModelIdentifier { path: PathBuf, identifier: String },
    #[error("{path}: {source}")]
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> PackError + '_ {
    move |source| PackError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The `modelIdentifier` of the `<CoSimulation>` element, which names the library in the archive.
fn model_identifier(xml: &str, path: &Path) -> Result<String, PackError> {
    let missing = || PackError::NoModelIdentifier {
        path: path.to_path_buf(),
    };
    let mut reader = quick_xml::Reader::from_str(xml);
    let identifier = loop {
        match reader.read_event() {
            Ok(Event::Start(element) | Event::Empty(element))
                if element.name().as_ref() == "CoSimulation" =>
            {
                let attribute = element
                    .try_get_attribute("modelIdentifier")
                    .ok()
                    .flatten()
                    .ok_or_else(missing)?;
                break attribute.value.into_owned();
            }
            Ok(Event::Eof) | Err(_) => return Err(missing()),
            Ok(_) => {}
        }
    };
    let is_c_identifier = identifier
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && identifier
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !is_c_identifier {
        return Err(PackError::BadModelIdentifier {
            path: path.to_path_buf(),
            identifier,
        });
    }
    Ok(identifier)
}

fn pack(args: &Args) -> Result<(), PackError> {
    let xml =
        fs::read_to_string(&args.model_description).map_err(io_error(&args.model_description))?;
    let identifier = model_identifier(&xml, &args.model_description)?;
    let library = fs::read(&args.library).map_err(io_error(&args.library))?;

    let mut entries: Vec<(String, Vec<u8>, u32)> = vec![
        ("modelDescription.xml".to_string(), xml.into_bytes(), 0o644),
        (format!("binaries/linux64/{identifier}.so"), library, 0o755),
    ];
    for doc in &args.documentation {
        let name = doc
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| PackError::Io {
                path: doc.clone(),
                source: std::io::Error::other("not a file name"),
            })?;
        entries.push((
            format!("documentation/{name}"),
            fs::read(doc).map_err(io_error(doc))?,
            0o644,
        ));
    }

    let parent = args
        .output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(io_error(parent))?;
    let temporary = args.output.with_extension("fmu.partial");
    let zip_error = |source| PackError::Zip {
        path: temporary.clone(),
        source,
    };
    let file = fs::File::create(&temporary).map_err(io_error(&temporary))?;
    let mut archive = zip::ZipWriter::new(file);
    for (name, bytes, mode) in &entries {
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .unix_permissions(*mode);
        archive
            .start_file(name.as_str(), options)
            .map_err(zip_error)?;
        archive.write_all(bytes).map_err(io_error(&temporary))?;
    }
    let file = archive.finish().map_err(zip_error)?;
    file.sync_all().map_err(io_error(&temporary))?;
    fs::rename(&temporary, &args.output).map_err(io_error(&args.output))?;
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match pack(&args) {
        Ok(()) => {
            println!("wrote {}", args.output.display());
            ExitCode::SUCCESS
        }
        Err(error) => {
            let _ = fs::remove_file(args.output.with_extension("fmu.partial"));
            eprintln!("fmu-pack: {error}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_model_identifier_of_the_cosimulation_element() {
        let xml = r#"<fmiModelDescription><CoSimulation modelIdentifier="FlexibleLink" canHandleVariableCommunicationStepSize="true"/></fmiModelDescription>"#;
        assert_eq!(
            model_identifier(xml, Path::new("m.xml")).ok().as_deref(),
            Some("FlexibleLink")
        );
    }

    #[test]
    fn rejects_a_missing_or_non_c_model_identifier() {
        let missing =
            "<fmiModelDescription><ModelExchange modelIdentifier=\"X\"/></fmiModelDescription>";
        assert!(matches!(
            model_identifier(missing, Path::new("m.xml")),
            Err(PackError::NoModelIdentifier { .. })
        ));
        let bad = "<CoSimulation modelIdentifier=\"../evil\"/>";
        let error = model_identifier(bad, Path::new("m.xml"))
            .err()
            .map(|e| e.to_string());
        assert_eq!(
            error.as_deref(),
            Some("m.xml: modelIdentifier \"../evil\" is not a C identifier")
        );
    }

    #[test]
    fn packs_the_fmi2_layout_and_leaves_no_partial_file() {
        let dir = tempfile::tempdir().expect("temporary directory");
        let md = dir.path().join("modelDescription.xml");
        fs::write(
            &md,
            "<fmiModelDescription><CoSimulation modelIdentifier=\"Demo\"/></fmiModelDescription>",
        )
        .expect("write model description");
        let so = dir.path().join("libdemo.so");
        fs::write(&so, b"\x7fELF-not-really").expect("write library");
        let output = dir.path().join("out/Demo.fmu");
        let args = Args {
            model_description: md,
            library: so,
            documentation: vec![],
            output: output.clone(),
        };
        pack(&args).expect("pack");
        let mut archive =
            zip::ZipArchive::new(fs::File::open(&output).expect("open")).expect("zip");
        let names: Vec<String> = archive
            .file_names()
            .filter_map(|n| n.ok())
            .map(|n| n.into_owned())
            .collect();
        assert_eq!(names, ["modelDescription.xml", "binaries/linux64/Demo.so"]);
        let library = archive
            .by_name("binaries/linux64/Demo.so")
            .expect("library entry");
        assert_eq!(library.unix_mode().map(|m| m & 0o777), Some(0o755));
        assert!(!output.with_extension("fmu.partial").exists());
    }

    #[test]
    fn a_missing_library_is_an_error_naming_it_and_writes_nothing() {
        let dir = tempfile::tempdir().expect("temporary directory");
        let md = dir.path().join("modelDescription.xml");
        fs::write(&md, "<CoSimulation modelIdentifier=\"Demo\"/>").expect("write");
        let output = dir.path().join("Demo.fmu");
        let args = Args {
            model_description: md,
            library: dir.path().join("missing.so"),
            documentation: vec![],
            output: output.clone(),
        };
        let error = pack(&args).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(error.contains("missing.so"), "{error}");
        assert!(!output.exists());
    }
}

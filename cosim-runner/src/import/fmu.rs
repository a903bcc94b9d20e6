//! [`Fmu`]: an opened `.fmu` archive, extracted into a temporary folder, its
//! `modelDescription.xml` parsed and its library loaded; and [`FmuError`], why
//! opening one failed. Instances are made by [`super::Instance::new`].

use std::ffi::CString;
use std::fmt;
use std::fs;
use std::io;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use percent_encoding::{percent_encode, AsciiSet, NON_ALPHANUMERIC};

use super::archive::{self, ArchiveError, ExtractLimits, ExtractedArchive, MODEL_DESCRIPTION};
use super::binding::{Binding, BindingError};
use super::lookup::{VariableIndex, VariableInfo};
use super::model_description::{ModelDescription, ModelDescriptionError};

#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
const PLATFORM: &str = "linux64";
#[cfg(all(target_os = "linux", target_pointer_width = "32"))]
const PLATFORM: &str = "linux32";
#[cfg(target_os = "macos")]
const PLATFORM: &str = "darwin64";

#[cfg(target_os = "macos")]
const LIBRARY_EXTENSION: &str = "dylib";
#[cfg(not(target_os = "macos"))]
const LIBRARY_EXTENSION: &str = "so";

/// How an `.fmu` is opened.
#[derive(Debug, Clone, Default)]
pub struct OpenOptions {
    /// What the extraction accepts.
    pub limits: ExtractLimits,
    /// Folder in which the temporary extraction folder is created; the
    /// system temporary folder when `None`.
    pub temp_parent: Option<PathBuf>,
}

/// Errors of opening an `.fmu`; each names the archive.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The archive could not be opened or extracted safely.
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    /// The extracted `modelDescription.xml` could not be read (or is not UTF-8).
    #[error("{}: cannot read {MODEL_DESCRIPTION}: {source}", archive.display())]
    ReadDescription {
        /// The `.fmu` file being opened.
        archive: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// `modelDescription.xml` is not a valid FMI 2.0 model description.
    #[error("{}: {source}", archive.display())]
    ModelDescription {
        /// The `.fmu` file being opened.
        archive: PathBuf,
        /// The line and fault in the model description.
        source: Box<ModelDescriptionError>,
    },
    /// The model description has no `<CoSimulation>` element.
    #[error("{}: not a Co-Simulation FMU ({MODEL_DESCRIPTION} has no <CoSimulation> element)", archive.display())]
    NotCoSimulation {
        /// The `.fmu` file being opened.
        archive: PathBuf,
    },
    /// `modelIdentifier` is not a C identifier, so it names neither a library file nor the
    /// prefix of its functions.
    #[error("{}: modelIdentifier \"{identifier}\" is not a C identifier", archive.display())]
    BadModelIdentifier {
        /// The `.fmu` file being opened.
        archive: PathBuf,
        /// The `modelIdentifier` of `<CoSimulation>` as written.
        identifier: String,
    },
    /// The archive has no shared library for this platform.
    #[error("{}: no binary for {PLATFORM}: {} is missing", archive.display(), expected.display())]
    MissingBinary {
        /// The `.fmu` file being opened.
        archive: PathBuf,
        /// The library's path inside the archive, `binaries/<platform>/<modelIdentifier>.<ext>`.
        expected: PathBuf,
    },
    /// The library could not be loaded or does not export every function the importer binds.
    #[error("{}: {source}", archive.display())]
    Binding {
        /// The `.fmu` file being opened.
        archive: PathBuf,
        /// Why loading or binding failed.
        source: BindingError,
    },
    /// The library's `fmi2GetVersion` does not return `"2.0"`.
    #[error("{}: fmi2GetVersion returns \"{found}\", expected \"2.0\"", archive.display())]
    WrongVersion {
        /// The `.fmu` file being opened.
        archive: PathBuf,
        /// What `fmi2GetVersion` returned.
        found: String,
    },
    /// The library's `fmi2GetTypesPlatform` does not return `"default"`.
    #[error("{}: fmi2GetTypesPlatform returns \"{found}\", expected \"default\"", archive.display())]
    WrongTypesPlatform {
        /// The `.fmu` file being opened.
        archive: PathBuf,
        /// What `fmi2GetTypesPlatform` returned.
        found: String,
    },
}

/// Everything an instance needs from its FMU. Field order is drop order:
/// the library is closed before the temporary folder is removed.
pub(super) struct Shared {
    pub(super) binding: Binding,
    pub(super) description: ModelDescription,
    pub(super) index: VariableIndex,
    pub(super) resource_uri: CString,
    pub(super) extracted: ExtractedArchive,
}

/// An opened FMU: extracted, described and loaded. Cheap to clone.
#[derive(Clone)]
pub struct Fmu {
    shared: Arc<Shared>,
}

impl fmt::Debug for Fmu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Fmu")
            .field("archive", &self.archive())
            .field("model", &self.shared.description.model_name)
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// Opens an `.fmu` with default limits in the system temporary folder.
    pub fn open(archive: impl AsRef<Path>) -> Result<Self, FmuError> {
        Self::open_with(archive, &OpenOptions::default())
    }

    /// Extracts, parses and loads an `.fmu`. On any error the temporary
    /// folder is removed again.
    pub fn open_with(archive: impl AsRef<Path>, options: &OpenOptions) -> Result<Self, FmuError> {
        let archive = archive.as_ref();
        let extracted = archive::extract(archive, options.temp_parent.as_deref(), &options.limits)?;
        let owned = || archive.to_path_buf();
        let text =
            fs::read_to_string(extracted.dir().join(MODEL_DESCRIPTION)).map_err(|source| {
                FmuError::ReadDescription {
                    archive: owned(),
                    source,
                }
            })?;
        let description = ModelDescription::parse(&text, MODEL_DESCRIPTION).map_err(|source| {
            FmuError::ModelDescription {
                archive: owned(),
                source: Box::new(source),
            }
        })?;
        let identifier = description
            .co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.clone())
            .ok_or_else(|| FmuError::NotCoSimulation { archive: owned() })?;
        if !is_c_identifier(&identifier) {
            return Err(FmuError::BadModelIdentifier {
                archive: owned(),
                identifier,
            });
        }
        let relative = Path::new("binaries")
            .join(PLATFORM)
            .join(format!("{identifier}.{LIBRARY_EXTENSION}"));
        let library = extracted.dir().join(&relative);
        if !library.is_file() {
            return Err(FmuError::MissingBinary {
                archive: owned(),
                expected: relative,
            });
        }
        let resource_uri = file_uri(&extracted.dir().join("resources"));
        // SAFETY: opening an FMU means running its native code; the archive
        // was validated and the library is the one its description names.
        // Conformance of that code to FMI 2.0 is the trust every importer
        // places in the FMUs it loads.
        let binding = unsafe { Binding::load(&library) }.map_err(|source| FmuError::Binding {
            archive: owned(),
            source,
        })?;
        let version = binding.version();
        if version != "2.0" {
            return Err(FmuError::WrongVersion {
                archive: owned(),
                found: version,
            });
        }
        let platform = binding.types_platform();
        if platform != "default" {
            return Err(FmuError::WrongTypesPlatform {
                archive: owned(),
                found: platform,
            });
        }
        Ok(Self {
            shared: Arc::new(Shared {
                binding,
                index: VariableIndex::new(&description),
                description,
                resource_uri,
                extracted,
            }),
        })
    }

    /// The parsed `modelDescription.xml`.
    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.description
    }

    /// The `.fmu` file this was opened from.
    pub fn archive(&self) -> &Path {
        self.shared.extracted.archive()
    }

    /// The temporary folder the archive was extracted to.
    pub fn extracted_dir(&self) -> &Path {
        self.shared.extracted.dir()
    }

    /// The `file:` URI of the extracted `resources` folder.
    pub fn resource_uri(&self) -> &str {
        // The URI is built from ASCII only (everything else is escaped).
        self.shared.resource_uri.to_str().unwrap_or_default()
    }

    /// Lookup by name: value reference, base type, causality, variability.
    pub fn variable(&self, name: &str) -> Option<VariableInfo> {
        self.shared.index.get(name)
    }

    /// Every variable by name.
    pub fn variables(&self) -> &VariableIndex {
        &self.shared.index
    }

    /// What instances of this FMU share with it.
    pub(super) fn shared(&self) -> &Arc<Shared> {
        &self.shared
    }
}

fn is_c_identifier(text: &str) -> bool {
    let mut chars = text.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The bytes of a path that a `file:` URI percent-encodes: all but the RFC 3986 unreserved
/// set and `/`.
const URI_PATH: &AsciiSet = &NON_ALPHANUMERIC
    .remove(b'-')
    .remove(b'.')
    .remove(b'_')
    .remove(b'~')
    .remove(b'/');

/// `file:///abs/path` with every byte outside the RFC 3986 unreserved set
/// (and `/`) percent-encoded.
fn file_uri(path: &Path) -> CString {
    let absolute = fs::canonicalize(path)
        .or_else(|_| {
            let parent = path.parent().map(fs::canonicalize).transpose()?;
            Ok::<_, io::Error>(match (parent, path.file_name()) {
                (Some(parent), Some(name)) => parent.join(name),
                _ => path.to_path_buf(),
            })
        })
        .unwrap_or_else(|_| path.to_path_buf());
    let path = percent_encode(absolute.as_os_str().as_bytes(), URI_PATH);
    let uri = format!("file://{path}");
    // Escaping removed every NUL byte, so this cannot fail.
    CString::new(uri).unwrap_or_default()
}

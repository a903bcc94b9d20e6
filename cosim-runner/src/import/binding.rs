//! The C ABI of FMI 2.0 as the importer calls it: the table of all 34 functions resolved from
//! the FMU's shared library (loaded with `libloading`), and the trampoline that feeds the C
//! logger shim's output into a Rust [`LogSink`].
//!
//! The C types come from `fmi2-sys`. The functions' `fmi2Status` results, and the enum values
//! an FMU writes back, are received as C `int`s and checked ([`Status::from_raw`]), never
//! transmuted into Rust enums.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::fmt;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

use fmi2_sys::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Integer, fmi2Real,
    fmi2Status, fmi2StatusKind, fmi2String, fmi2Type, fmi2ValueReference, formatting_logger,
    LogTarget,
};
use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};

use super::logger::{LogLine, LogSink};

/// An `fmi2Status` as returned by an FMU: one of the enum, or a value outside it, which is
/// kept as `Invalid` and treated as fatal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// A value of the enum.
    Known(fmi2Status),
    /// A value outside the enum.
    Invalid(i32),
}

impl Status {
    /// The status of a raw return value.
    pub fn from_raw(raw: c_int) -> Self {
        fmi2Status::from_raw(raw).map_or(Self::Invalid(raw), Self::Known)
    }

    /// Orders statuses by how bad they are (Ok lowest, Fatal/Invalid highest).
    pub fn severity(self) -> u8 {
        match self {
            Self::Known(fmi2Status::fmi2OK) => 0,
            Self::Known(fmi2Status::fmi2Pending | fmi2Status::fmi2Warning) => 1,
            Self::Known(fmi2Status::fmi2Discard) => 2,
            Self::Known(fmi2Status::fmi2Error) => 3,
            Self::Known(fmi2Status::fmi2Fatal) | Self::Invalid(_) => 4,
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Known(status) => fmt::Display::fmt(status, f),
            Self::Invalid(raw) => write!(f, "invalid fmi2Status {raw}"),
        }
    }
}

/// The component environment handed to the FMU. The logger of
/// [`fmi2_sys::formatting_logger`] reads only `target` (the first field, hence `repr(C)`) and
/// calls it with the environment pointer and the formatted message.
#[repr(C)]
pub struct LogEnv {
    target: LogTarget,
    sink: LogSink,
}

impl LogEnv {
    /// An environment that delivers every message into `sink`.
    pub fn new(sink: LogSink) -> Box<Self> {
        Box::new(Self {
            target: LogTarget {
                deliver: deliver_log_line,
            },
            sink,
        })
    }

    /// Where the messages go.
    pub fn sink(&self) -> &LogSink {
        &self.sink
    }

    /// The callbacks struct for `fmi2Instantiate`, pointing at this
    /// environment. The caller keeps both alive as long as the instance.
    pub fn callbacks(self: &mut Box<Self>) -> Box<fmi2CallbackFunctions> {
        let env: *mut LogEnv = &mut **self;
        Box::new(fmi2CallbackFunctions {
            logger: formatting_logger(),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: env.cast(),
        })
    }
}

/// Converts a possibly-NULL C string from the FMU.
///
/// # Safety
/// `text` is NULL or points to a NUL-terminated string valid for the call.
unsafe fn lossy(text: *const c_char) -> String {
    if text.is_null() {
        String::new()
    } else {
        // SAFETY: non-NULL and NUL-terminated per the caller's contract.
        unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned()
    }
}

/// Called by the formatting logger with a formatted message (the format is not kept).
///
/// # Safety
/// `env` is the pointer given to the FMU as component environment, i.e. a
/// live `LogEnv`; the strings are NULL or NUL-terminated.
unsafe extern "C" fn deliver_log_line(
    env: *mut c_void,
    instance: fmi2String,
    status: c_int,
    category: fmi2String,
    _format: fmi2String,
    message: fmi2String,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the environment is the boxed `LogEnv` owned by the instance,
    // which outlives every call into the FMU; only shared access is used.
    let env = unsafe { &*env.cast::<LogEnv>() };
    // SAFETY: the FMU passes C strings; a NULL message (NULL format) reads as empty.
    let line = unsafe {
        LogLine {
            instance: lossy(instance),
            status: Status::from_raw(status),
            category: lossy(category),
            message: lossy(message),
        }
    };
    env.sink.push(line);
}

// The signatures of `fmi2FunctionTypes.h`, with the `fmi2Status` results and the enum values
// written back as C `int` (see the module documentation).
/// The signature of fmi2GetTypesPlatform.
pub type GetTypesPlatformFn = unsafe extern "C" fn() -> *const c_char;
/// The signature of fmi2GetVersion.
pub type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
/// The signature of fmi2SetDebugLogging.
pub type SetDebugLoggingFn =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> c_int;
/// The signature of fmi2Instantiate.
pub type InstantiateFn = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
/// The signature of fmi2FreeInstance.
pub type FreeInstanceFn = unsafe extern "C" fn(fmi2Component);
/// The signature of fmi2SetupExperiment.
pub type SetupExperimentFn = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> c_int;
/// The signature of fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2Terminate, fmi2Reset and fmi2CancelStep.
pub type ComponentFn = unsafe extern "C" fn(fmi2Component) -> c_int;
/// The signature of fmi2GetReal.
pub type GetRealFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> c_int;
/// The signature of fmi2GetInteger.
pub type GetIntegerFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Integer,
) -> c_int;
/// The signature of fmi2GetBoolean.
pub type GetBooleanFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Boolean,
) -> c_int;
/// The signature of fmi2GetString.
pub type GetStringFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> c_int;
/// The signature of fmi2SetReal.
pub type SetRealFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> c_int;
/// The signature of fmi2SetInteger.
pub type SetIntegerFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
) -> c_int;
/// The signature of fmi2SetBoolean.
pub type SetBooleanFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Boolean,
) -> c_int;
/// The signature of fmi2SetString.
pub type SetStringFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2String,
) -> c_int;
/// The signature of fmi2GetFMUstate.
pub type GetFmuStateFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> c_int;
/// The signature of fmi2SetFMUstate.
pub type SetFmuStateFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> c_int;
/// The signature of fmi2FreeFMUstate.
pub type FreeFmuStateFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> c_int;
/// The signature of fmi2SerializedFMUstateSize.
pub type SerializedFmuStateSizeFn =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> c_int;
/// The signature of fmi2SerializeFMUstate.
pub type SerializeFmuStateFn =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut c_char, usize) -> c_int;
/// The signature of fmi2DeSerializeFMUstate.
pub type DeSerializeFmuStateFn =
    unsafe extern "C" fn(fmi2Component, *const c_char, usize, *mut fmi2FMUstate) -> c_int;
/// The signature of fmi2GetDirectionalDerivative.
pub type GetDirectionalDerivativeFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> c_int;
/// The signature of fmi2SetRealInputDerivatives.
pub type RealInputDerivativesFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *const fmi2Real,
) -> c_int;
/// The signature of fmi2GetRealOutputDerivatives.
pub type RealOutputDerivativesFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *mut fmi2Real,
) -> c_int;
/// The signature of fmi2DoStep.
pub type DoStepFn = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> c_int;
/// The signature of fmi2GetStatus.
pub type GetStatusFn = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut c_int) -> c_int;
/// The signature of fmi2GetRealStatus.
pub type GetRealStatusFn =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> c_int;
/// The signature of fmi2GetIntegerStatus.
pub type GetIntegerStatusFn =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> c_int;
/// The signature of fmi2GetBooleanStatus.
pub type GetBooleanStatusFn =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> c_int;
/// The signature of fmi2GetStringStatus.
pub type GetStringStatusFn =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> c_int;

macro_rules! fmi2_functions {
    ($($field:ident: $symbol:literal => $ty:ty),* $(,)?) => {
        /// Every FMI 2.0 Co-Simulation function, resolved up front.
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(
                #[doc = concat!("The library's `", $symbol, "`.")]
                pub $field: $ty,
            )*
        }

        /// The names of the functions an FMI 2.0 CS library must export.
        pub const SYMBOLS: &[&str] = &[$($symbol),*];

        impl Functions {
            /// # Safety
            /// Each symbol `library` exports under an FMI 2.0 name has the
            /// signature of that name.
            unsafe fn resolve(library: &Library) -> Result<Self, Vec<&'static str>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: forwarded from this function's contract.
                    let $field = unsafe { library.get::<$ty>(concat!($symbol, "\0").as_bytes()) }
                        .ok()
                        .map(|symbol| *symbol);
                    if $field.is_none() {
                        missing.push($symbol);
                    }
                )*
                match ($($field,)*) {
                    ($(Some($field),)*) => Ok(Self { $($field,)* }),
                    _ => Err(missing),
                }
            }
        }
    };
}

fmi2_functions! {
    get_types_platform: "fmi2GetTypesPlatform" => GetTypesPlatformFn,
    get_version: "fmi2GetVersion" => GetVersionFn,
    set_debug_logging: "fmi2SetDebugLogging" => SetDebugLoggingFn,
    instantiate: "fmi2Instantiate" => InstantiateFn,
    free_instance: "fmi2FreeInstance" => FreeInstanceFn,
    setup_experiment: "fmi2SetupExperiment" => SetupExperimentFn,
    enter_initialization_mode: "fmi2EnterInitializationMode" => ComponentFn,
    exit_initialization_mode: "fmi2ExitInitializationMode" => ComponentFn,
    terminate: "fmi2Terminate" => ComponentFn,
    reset: "fmi2Reset" => ComponentFn,
    get_real: "fmi2GetReal" => GetRealFn,
    get_integer: "fmi2GetInteger" => GetIntegerFn,
    get_boolean: "fmi2GetBoolean" => GetBooleanFn,
    get_string: "fmi2GetString" => GetStringFn,
    set_real: "fmi2SetReal" => SetRealFn,
    set_integer: "fmi2SetInteger" => SetIntegerFn,
    set_boolean: "fmi2SetBoolean" => SetBooleanFn,
    set_string: "fmi2SetString" => SetStringFn,
    get_fmu_state: "fmi2GetFMUstate" => GetFmuStateFn,
    set_fmu_state: "fmi2SetFMUstate" => SetFmuStateFn,
    free_fmu_state: "fmi2FreeFMUstate" => FreeFmuStateFn,
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => SerializedFmuStateSizeFn,
    serialize_fmu_state: "fmi2SerializeFMUstate" => SerializeFmuStateFn,
    de_serialize_fmu_state: "fmi2DeSerializeFMUstate" => DeSerializeFmuStateFn,
    get_directional_derivative: "fmi2GetDirectionalDerivative" => GetDirectionalDerivativeFn,
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => RealInputDerivativesFn,
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => RealOutputDerivativesFn,
    do_step: "fmi2DoStep" => DoStepFn,
    cancel_step: "fmi2CancelStep" => ComponentFn,
    get_status: "fmi2GetStatus" => GetStatusFn,
    get_real_status: "fmi2GetRealStatus" => GetRealStatusFn,
    get_integer_status: "fmi2GetIntegerStatus" => GetIntegerStatusFn,
    get_boolean_status: "fmi2GetBooleanStatus" => GetBooleanStatusFn,
    get_string_status: "fmi2GetStringStatus" => GetStringStatusFn,
}

/// Why an FMU library could not be bound.
#[derive(Debug, thiserror::Error)]
pub enum BindingError {
    /// The dynamic loader refused the library.
    #[error("cannot load {}: {reason}", library.display())]
    Open {
        /// The FMU's shared library, extracted from its archive.
        library: PathBuf,
        /// What the dynamic loader said.
        reason: String,
    },
    /// The library lacks FMI 2.0 Co-Simulation functions.
    #[error("{} does not export {}", library.display(), missing.join(", "))]
    MissingSymbols {
        /// The FMU's shared library, extracted from its archive.
        library: PathBuf,
        /// The names of the functions it does not export.
        missing: Vec<&'static str>,
    },
}

/// A loaded FMU library with its function table; unloaded on drop. Owners
/// must drop every instance created through it first (the importer ties
/// this with `Arc`).
pub struct Binding {
    functions: Functions,
    library_path: PathBuf,
    // Dropped last: unloading the library invalidates the function pointers.
    _library: Library,
}

impl fmt::Debug for Binding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Binding")
            .field("library", &self.library_path)
            .finish_non_exhaustive()
    }
}

impl Binding {
    /// Loads `library` with `RTLD_NOW | RTLD_LOCAL` and resolves all 34
    /// functions; a missing one is an error naming it.
    ///
    /// # Safety
    /// Loading runs the library's initialisers, and every later call runs its
    /// code: the library must be an FMI 2.0 binary whose exports have the
    /// standard signatures.
    pub unsafe fn load(library: &Path) -> Result<Self, BindingError> {
        let open_error = |reason: String| BindingError::Open {
            library: library.to_path_buf(),
            reason,
        };
        if library.as_os_str().as_bytes().contains(&0) {
            return Err(open_error("the path contains a NUL byte".into()));
        }
        // SAFETY: the library's initialisers are trusted per this function's contract.
        let loaded = unsafe { Library::open(Some(library), RTLD_NOW | RTLD_LOCAL) }
            .map_err(|error| open_error(error.to_string()))?;
        // SAFETY: the signatures are trusted per the contract.
        match unsafe { Functions::resolve(&loaded) } {
            Ok(functions) => Ok(Self {
                functions,
                library_path: library.to_path_buf(),
                _library: loaded,
            }),
            Err(missing) => Err(BindingError::MissingSymbols {
                library: library.to_path_buf(),
                missing,
            }),
        }
    }

    /// The resolved function table.
    pub fn functions(&self) -> &Functions {
        &self.functions
    }

    /// The path the library was loaded from.
    pub fn library(&self) -> &Path {
        &self.library_path
    }

    /// `fmi2GetVersion()`.
    pub fn version(&self) -> String {
        // SAFETY: takes no arguments and returns a static string or NULL.
        unsafe { lossy((self.functions.get_version)()) }
    }

    /// `fmi2GetTypesPlatform()`.
    pub fn types_platform(&self) -> String {
        // SAFETY: takes no arguments and returns a static string or NULL.
        unsafe { lossy((self.functions.get_types_platform)()) }
    }
}

//! The C ABI of FMI 2.0: types, the table of all 34 functions resolved from
//! the FMU's shared library, and the trampoline that feeds the C logger shim's
//! output into a Rust [`LogSink`].
//!
//! The types are written from `fmi2TypesPlatform.h` / `fmi2FunctionTypes.h`
//! (platform "default"): `fmi2Component`, `fmi2ComponentEnvironment` and
//! `fmi2FMUstate` are opaque pointers, `fmi2Real` is `double`, `fmi2Integer`
//! and `fmi2Boolean` are `int`, `fmi2ValueReference` is `unsigned int`, and
//! the enums are C `int`s. Enum values coming back from the FMU are received
//! as `c_int` and checked, never transmuted into Rust enums.

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::fmt;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

use super::logger::{LogLine, LogSink};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FmuStatePtr = *mut c_void;
pub type ValueReference = c_uint;
pub type Fmi2Boolean = c_int;
pub type Fmi2String = *const c_char;

pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2Type`.
pub const FMI2_CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind`.
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
pub const FMI2_TERMINATED: c_int = 3;

/// `fmi2Status`, as returned by an FMU. A value outside the enum is kept as
/// `Invalid` and treated as fatal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    Invalid(i32),
}

impl Status {
    pub fn from_raw(raw: c_int) -> Self {
        match raw {
            0 => Self::Ok,
            1 => Self::Warning,
            2 => Self::Discard,
            3 => Self::Error,
            4 => Self::Fatal,
            5 => Self::Pending,
            other => Self::Invalid(other),
        }
    }

    /// Orders statuses by how bad they are (Ok lowest, Fatal/Invalid highest).
    pub fn severity(self) -> u8 {
        match self {
            Self::Ok => 0,
            Self::Pending | Self::Warning => 1,
            Self::Discard => 2,
            Self::Error => 3,
            Self::Fatal | Self::Invalid(_) => 4,
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Ok => f.write_str("fmi2OK"),
            Self::Warning => f.write_str("fmi2Warning"),
            Self::Discard => f.write_str("fmi2Discard"),
            Self::Error => f.write_str("fmi2Error"),
            Self::Fatal => f.write_str("fmi2Fatal"),
            Self::Pending => f.write_str("fmi2Pending"),
            Self::Invalid(raw) => write!(f, "invalid fmi2Status {raw}"),
        }
    }
}

pub type CallbackLogger =
    unsafe extern "C" fn(ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String, ...);
pub type CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type StepFinished = unsafe extern "C" fn(ComponentEnvironment, c_int);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<CallbackLogger>,
    pub allocate_memory: Option<CallbackAllocateMemory>,
    pub free_memory: Option<CallbackFreeMemory>,
    pub step_finished: Option<StepFinished>,
    pub component_environment: ComponentEnvironment,
}

extern "C" {
    /// The variadic logger of `csrc/logger_shim.c`.
    fn cosim_fmi2_logger(
        env: ComponentEnvironment,
        instance_name: Fmi2String,
        status: c_int,
        category: Fmi2String,
        message: Fmi2String,
        ...
    );
}

type LogDeliver = unsafe extern "C" fn(*mut c_void, Fmi2String, c_int, Fmi2String, Fmi2String);

/// The component environment handed to the FMU. The C shim reads only
/// `deliver` (the first field, hence `repr(C)`) and calls it with the
/// environment pointer and the formatted message.
#[repr(C)]
pub struct LogEnv {
    deliver: LogDeliver,
    sink: LogSink,
}

impl LogEnv {
    pub fn new(sink: LogSink) -> Box<Self> {
        Box::new(Self {
            deliver: deliver_log_line,
            sink,
        })
    }

    pub fn sink(&self) -> &LogSink {
        &self.sink
    }

    /// The callbacks struct for `fmi2Instantiate`, pointing at this
    /// environment. The caller keeps both alive as long as the instance.
    pub fn callbacks(self: &mut Box<Self>) -> Box<CallbackFunctions> {
        let env: *mut LogEnv = &mut **self;
        Box::new(CallbackFunctions {
            logger: Some(cosim_fmi2_logger),
            allocate_memory: Some(libc::calloc),
            free_memory: Some(libc::free),
            step_finished: None,
            component_environment: env.cast(),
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

/// Called by the C shim with a formatted message.
///
/// # Safety
/// `env` is the pointer given to the FMU as component environment, i.e. a
/// live `LogEnv`; the strings are NULL or NUL-terminated.
unsafe extern "C" fn deliver_log_line(
    env: *mut c_void,
    instance: Fmi2String,
    status: c_int,
    category: Fmi2String,
    message: Fmi2String,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the environment is the boxed `LogEnv` owned by the instance,
    // which outlives every call into the FMU; only shared access is used.
    let env = unsafe { &*env.cast::<LogEnv>() };
    // SAFETY: the FMU passes C strings (the shim replaces a NULL message).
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

pub type GetTypesPlatformFn = unsafe extern "C" fn() -> *const c_char;
pub type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
pub type SetDebugLoggingFn =
    unsafe extern "C" fn(Component, Fmi2Boolean, usize, *const Fmi2String) -> c_int;
pub type InstantiateFn = unsafe extern "C" fn(
    Fmi2String,
    c_int,
    Fmi2String,
    Fmi2String,
    *const CallbackFunctions,
    Fmi2Boolean,
    Fmi2Boolean,
) -> Component;
pub type FreeInstanceFn = unsafe extern "C" fn(Component);
pub type SetupExperimentFn =
    unsafe extern "C" fn(Component, Fmi2Boolean, f64, f64, Fmi2Boolean, f64) -> c_int;
pub type ComponentFn = unsafe extern "C" fn(Component) -> c_int;
pub type GetRealFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut f64) -> c_int;
pub type GetIntegerFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut c_int) -> c_int;
pub type GetBooleanFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut Fmi2Boolean) -> c_int;
pub type GetStringFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut Fmi2String) -> c_int;
pub type SetRealFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const f64) -> c_int;
pub type SetIntegerFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const c_int) -> c_int;
pub type SetBooleanFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const Fmi2Boolean) -> c_int;
pub type SetStringFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const Fmi2String) -> c_int;
pub type GetFmuStateFn = unsafe extern "C" fn(Component, *mut FmuStatePtr) -> c_int;
pub type SetFmuStateFn = unsafe extern "C" fn(Component, FmuStatePtr) -> c_int;
pub type FreeFmuStateFn = unsafe extern "C" fn(Component, *mut FmuStatePtr) -> c_int;
pub type SerializedFmuStateSizeFn =
    unsafe extern "C" fn(Component, FmuStatePtr, *mut usize) -> c_int;
pub type SerializeFmuStateFn =
    unsafe extern "C" fn(Component, FmuStatePtr, *mut c_char, usize) -> c_int;
pub type DeSerializeFmuStateFn =
    unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuStatePtr) -> c_int;
pub type GetDirectionalDerivativeFn = unsafe extern "C" fn(
    Component,
    *const ValueReference,
    usize,
    *const ValueReference,
    usize,
    *const f64,
    *mut f64,
) -> c_int;
pub type RealInputDerivativesFn = unsafe extern "C" fn(
    Component,
    *const ValueReference,
    usize,
    *const c_int,
    *const f64,
) -> c_int;
pub type RealOutputDerivativesFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const c_int, *mut f64) -> c_int;
pub type DoStepFn = unsafe extern "C" fn(Component, f64, f64, Fmi2Boolean) -> c_int;
pub type GetStatusFn = unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int;
pub type GetRealStatusFn = unsafe extern "C" fn(Component, c_int, *mut f64) -> c_int;
pub type GetIntegerStatusFn = unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int;
pub type GetBooleanStatusFn = unsafe extern "C" fn(Component, c_int, *mut Fmi2Boolean) -> c_int;
pub type GetStringStatusFn = unsafe extern "C" fn(Component, c_int, *mut Fmi2String) -> c_int;

macro_rules! fmi2_functions {
    ($($field:ident: $symbol:literal => $ty:ty),* $(,)?) => {
        /// Every FMI 2.0 Co-Simulation function, resolved up front.
        #[derive(Clone, Copy)]
        pub struct Functions {
            $(pub $field: $ty,)*
        }

        /// The names of the functions an FMI 2.0 CS library must export.
        pub const SYMBOLS: &[&str] = &[$($symbol),*];

        impl Functions {
            /// # Safety
            /// `handle` is a live handle from `dlopen`, and each exported
            /// symbol has the FMI 2.0 signature of its name.
            unsafe fn resolve(handle: *mut c_void) -> Result<Self, Vec<&'static str>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: forwarded from this function's contract.
                    let $field = unsafe { lookup(handle, concat!($symbol, "\0")) };
                    if $field.is_null() {
                        missing.push($symbol);
                    }
                )*
                if !missing.is_empty() {
                    return Err(missing);
                }
                Ok(Self {
                    $(
                        // SAFETY: non-NULL symbol address; the FMI standard
                        // fixes its signature to `$ty`, and data and function
                        // pointers have the same size on supported platforms.
                        $field: unsafe { std::mem::transmute::<*mut c_void, $ty>($field) },
                    )*
                })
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

/// # Safety
/// `handle` is live and `name` ends with a NUL byte.
unsafe fn lookup(handle: *mut c_void, name: &str) -> *mut c_void {
    // SAFETY: per the contract; dlsym only reads the name.
    unsafe { libc::dlsym(handle, name.as_ptr().cast()) }
}

#[derive(Debug, thiserror::Error)]
pub enum BindingError {
    #[error("cannot load {}: {reason}", library.display())]
    Open { library: PathBuf, reason: String },
    #[error("{} does not export {}", library.display(), missing.join(", "))]
    MissingSymbols {
        library: PathBuf,
        missing: Vec<&'static str>,
    },
}

/// A loaded FMU library with its function table; unloaded on drop. Owners
/// must drop every instance created through it first (the importer ties
/// this with `Arc`).
pub struct Binding {
    handle: *mut c_void,
    library: PathBuf,
    functions: Functions,
}

// SAFETY: the handle and function pointers are plain addresses that any
// thread may use; the FMI standard lets functions of different instances be
// called from different threads, and per-instance exclusivity is enforced by
// `Instance` (`&mut self`).
unsafe impl Send for Binding {}
// SAFETY: see `Send`; `Binding` has no interior mutability.
unsafe impl Sync for Binding {}

impl fmt::Debug for Binding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Binding")
            .field("library", &self.library)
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
        let c_path = CString::new(library.as_os_str().as_bytes())
            .map_err(|_| open_error("the path contains a NUL byte".into()))?;
        // SAFETY: c_path is a valid C string; the library's initialisers are
        // trusted per this function's contract.
        let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if handle.is_null() {
            return Err(open_error(last_dl_error()));
        }
        // SAFETY: handle is live; the signatures are trusted per the contract.
        match unsafe { Functions::resolve(handle) } {
            Ok(functions) => Ok(Self {
                handle,
                library: library.to_path_buf(),
                functions,
            }),
            Err(missing) => {
                // SAFETY: nothing from the library is in use yet.
                unsafe { libc::dlclose(handle) };
                Err(BindingError::MissingSymbols {
                    library: library.to_path_buf(),
                    missing,
                })
            }
        }
    }

    pub fn functions(&self) -> &Functions {
        &self.functions
    }

    pub fn library(&self) -> &Path {
        &self.library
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

impl Drop for Binding {
    fn drop(&mut self) {
        // SAFETY: every instance holds an Arc to this binding, so none is
        // alive any more; no pointer into the library survives.
        unsafe { libc::dlclose(self.handle) };
    }
}

fn last_dl_error() -> String {
    // SAFETY: dlerror returns NULL or a NUL-terminated message that stays
    // valid until the next dl* call on this thread.
    let message = unsafe { libc::dlerror() };
    if message.is_null() {
        "unknown dlopen error".into()
    } else {
        // SAFETY: non-NULL and NUL-terminated, copied before any other dl call.
        unsafe { lossy(message) }
    }
}

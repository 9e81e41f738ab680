//! The FMI 2.0 C functions (§2.1, §3.2, §4.2), every one the standard names:
//! importers such as FMPy look all of them up when they load the library.
//! The model-exchange functions and the optional co-simulation ones this FMU
//! does not offer (FMU state, directional derivatives, input derivatives,
//! asynchronous steps) log why and return fmi2Error.
//!
//! No panic crosses the C boundary: every body runs under `catch_unwind`, and
//! a panic becomes fmi2Fatal with a message. Null pointers where the
//! standard requires values, and counts with null arrays, are fmi2Error
//! naming the argument.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use arm_dynamics::fmu::{START_FILE, Settings, guid};

use crate::instance::Instance;

/// fmi2Status.
pub type Status = c_int;
/// fmi2OK.
pub const OK: Status = 0;
/// fmi2Warning.
pub const WARNING: Status = 1;
/// fmi2Discard.
pub const DISCARD: Status = 2;
/// fmi2Error.
pub const ERROR: Status = 3;
/// fmi2Fatal.
pub const FATAL: Status = 4;
/// fmi2Boolean.
pub type Boolean = c_int;
/// fmi2ValueReference.
pub type ValueReference = c_uint;
/// fmi2Component.
pub type Component = *mut c_void;
/// fmi2CoSimulation of fmi2Type.
pub const CO_SIMULATION: c_int = 1;

/// fmi2CallbackLogger: variadic, with a printf format (§2.1.5). The FMU
/// passes "%s" and the message, so no `%` in a message is ever read as a format.
pub type Logger =
    unsafe extern "C" fn(env: *mut c_void, instance: *const c_char, status: Status, category: *const c_char, message: *const c_char, ...);

/// fmi2CallbackFunctions (§2.1.5).
#[repr(C)]
pub struct CallbackFunctions {
    /// The logger.
    pub logger: Option<Logger>,
    /// allocateMemory (not used: canNotUseMemoryManagementFunctions is true).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (not used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (not used: fmi2DoStep is synchronous).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    /// The importer's pointer, handed back to the logger.
    pub component_environment: *mut c_void,
}

/// What an fmi2Component points to.
pub struct Slave {
    /// The model and its state machine.
    pub instance: Instance,
    name: CString,
    logger: Option<Logger>,
    env: *mut c_void,
    logging_on: bool,
    /// The last error message (for the Rust tests, which cannot define a variadic logger).
    pub last_error: Option<String>,
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Slave {
    fn log(&mut self, status: Status, message: &str) {
        if status >= ERROR {
            self.last_error = Some(message.to_owned());
        }
        if status == OK && !self.logging_on {
            return;
        }
        let category = if status >= WARNING { c"logStatusError" } else { c"logInfo" };
        if let Some(logger) = self.logger {
            let m = c_string(message);
            // SAFETY: the importer's logger, called as §2.1.5 specifies, with a "%s" format and one C string.
            unsafe { logger(self.env, self.name.as_ptr(), status, category.as_ptr(), c"%s".as_ptr(), m.as_ptr()) };
        }
    }
}

/// The last error of an instance, for tests through the Rust API.
///
/// # Safety
/// `c` is null or a component from [`fmi2Instantiate`] not yet freed.
pub unsafe fn last_error(c: Component) -> Option<String> {
    // SAFETY: per the contract.
    unsafe { (c as *mut Slave).as_ref() }.and_then(|s| s.last_error.clone())
}

/// Runs `body` on the slave behind `c` with panics caught: Err is logged as fmi2Error.
fn with(c: Component, call: &str, body: impl FnOnce(&mut Slave) -> Result<Status, String>) -> Status {
    // SAFETY: the importer passes the component fmi2Instantiate returned (§2.1.3); null is refused here.
    let Some(slave) = (unsafe { (c as *mut Slave).as_mut() }) else {
        return ERROR;
    };
    match catch_unwind(AssertUnwindSafe(|| body(slave))) {
        Ok(Ok(status)) => status,
        Ok(Err(message)) => {
            slave.log(ERROR, &format!("{call}: {message}"));
            ERROR
        }
        Err(panic) => {
            let what =
                panic.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| panic.downcast_ref::<String>().cloned()).unwrap_or_default();
            slave.log(FATAL, &format!("{call}: internal error (a panic, please report it): {what}"));
            FATAL
        }
    }
}

/// A slice from a C array of `n`, Err naming the argument if null with n > 0.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is a null pointer with {n} values asked"));
    }
    // SAFETY: the importer passes an array of n values (§2.1.7).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{what} is a null pointer with {n} values asked"));
    }
    // SAFETY: the importer passes an array of n values (§2.1.7).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

fn unsupported(c: Component, call: &str, why: &str) -> Status {
    with(c, call, |_| Err(why.to_owned()))
}

const CS_ONLY: &str = "this FMU is for co-simulation only (modelDescription.xml has no ModelExchange element)";

/// The file path of a `file:` URI (§2.1.5: fmuResourceLocation), percent-decoded.
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri.strip_prefix("file://localhost").or_else(|| uri.strip_prefix("file://")).or_else(|| uri.strip_prefix("file:"));
    let Some(rest) = rest else {
        return Err(format!("the resource location `{uri}` is not a file: URI"));
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(b) = hex {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    let path = String::from_utf8(out).map_err(|_| format!("the resource location `{uri}` is not UTF-8 once decoded"))?;
    Ok(PathBuf::from(path))
}

/// The settings the FMU was exported with: `resources/start.json`, or the
/// defaults of `driver-arm fmu` when the importer gives no resource location.
fn exported_settings(resources: *const c_char, fmu_guid: &str) -> Result<Settings, String> {
    let (settings, expected) = if resources.is_null() {
        let s = Settings::default();
        let g = guid(&s);
        (s, g)
    } else {
        // SAFETY: a C string from the importer (§2.1.5).
        let uri = unsafe { CStr::from_ptr(resources) }.to_string_lossy().into_owned();
        let path = resource_path(&uri)?.join(START_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read the FMU's start values `{}`: {e}", path.display()))?;
        Settings::from_start_json(&text)?
    };
    if fmu_guid != expected {
        return Err(format!(
            "the GUID {fmu_guid} is not this FMU's {expected}: the modelDescription.xml and the binary come from different exports; unzip one FMU whole"
        ));
    }
    Ok(settings)
}

/// fmi2GetTypesPlatform (§2.1.4).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion (§2.1.4).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2SetDebugLogging (§2.1.5): turns the informational messages on or off; errors are always logged.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(c: Component, logging_on: Boolean, n: usize, categories: *const *const c_char) -> Status {
    with(c, "fmi2SetDebugLogging", |s| {
        // SAFETY: an array of n C strings (§2.1.5).
        unsafe { slice(categories, n, "categories") }?;
        s.logging_on = logging_on != 0;
        Ok(OK)
    })
}

/// fmi2Instantiate (§2.1.5): reads the start values from the resources,
/// checks the GUID; null on any error, logged when a logger was given.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or the importer's callback struct (§2.1.5).
        let functions = unsafe { functions.as_ref() };
        let (logger, env) = functions.map(|f| (f.logger, f.component_environment)).unwrap_or((None, std::ptr::null_mut()));
        let name = if instance_name.is_null() {
            None
        } else {
            // SAFETY: a C string (§2.1.5).
            Some(unsafe { CStr::from_ptr(instance_name) }.to_string_lossy().into_owned())
        };
        let mut slave = Slave {
            instance: Instance::new(Settings::default()),
            name: c_string(name.as_deref().unwrap_or("(no name)")),
            logger,
            env,
            logging_on: logging_on != 0,
            last_error: None,
        };
        let checked = (|| {
            if functions.is_none() {
                return Err("functions is a null pointer: give the fmi2CallbackFunctions".to_owned());
            }
            if name.as_deref().is_none_or(str::is_empty) {
                return Err("instanceName is null or empty: give the instance a name".to_owned());
            }
            if fmu_type != CO_SIMULATION {
                return Err(format!("fmuType is {fmu_type}: {CS_ONLY}; instantiate it as fmi2CoSimulation (1)"));
            }
            if fmu_guid.is_null() {
                return Err("fmuGUID is a null pointer: give the guid of modelDescription.xml".to_owned());
            }
            // SAFETY: a C string (§2.1.5).
            let g = unsafe { CStr::from_ptr(fmu_guid) }.to_string_lossy().into_owned();
            exported_settings(fmu_resource_location, &g)
        })();
        match checked {
            Ok(settings) => {
                slave.instance = Instance::new(settings);
                slave.log(OK, "instantiated");
                Box::into_raw(Box::new(slave)) as Component
            }
            Err(e) => {
                slave.log(ERROR, &format!("fmi2Instantiate: {e}"));
                std::ptr::null_mut()
            }
        }
    }));
    made.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance (§2.1.5).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        // SAFETY: from Box::into_raw in fmi2Instantiate, freed once (§2.1.5: the component is invalid afterwards).
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut Slave) })));
    }
}

/// fmi2SetupExperiment (§2.1.6): the start time; the tolerance and stop time do not change a fixed-step run.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: Boolean,
    _stop_time: f64,
) -> Status {
    with(c, "fmi2SetupExperiment", |s| s.instance.setup_experiment(start_time).map(|()| OK))
}

/// fmi2EnterInitializationMode (§2.1.6).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    with(c, "fmi2EnterInitializationMode", |s| s.instance.enter_initialization().map(|()| OK))
}

/// fmi2ExitInitializationMode (§2.1.6): the parameters are checked and the model is built.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    with(c, "fmi2ExitInitializationMode", |s| s.instance.exit_initialization().map(|()| OK))
}

/// fmi2Terminate (§2.1.6).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    with(c, "fmi2Terminate", |s| s.instance.terminate().map(|()| OK))
}

/// fmi2Reset (§2.1.6): as after fmi2Instantiate.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    with(c, "fmi2Reset", |s| {
        s.instance.reset();
        Ok(OK)
    })
}

/// fmi2GetReal (§2.1.7).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(c: Component, vr: *const ValueReference, nvr: usize, value: *mut f64) -> Status {
    with(c, "fmi2GetReal", |s| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let (refs, values) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        s.instance.get_real(refs, values).map(|()| OK)
    })
}

/// fmi2GetInteger (§2.1.7): the Enumerations.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(c: Component, vr: *const ValueReference, nvr: usize, value: *mut c_int) -> Status {
    with(c, "fmi2GetInteger", |s| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let (refs, values) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        s.instance.get_integer(refs, values).map(|()| OK)
    })
}

/// fmi2GetBoolean (§2.1.7): the FMU has no Boolean variable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(c: Component, vr: *const ValueReference, nvr: usize, value: *mut Boolean) -> Status {
    with(c, "fmi2GetBoolean", |_| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let refs = unsafe {
            slice(vr, nvr, "vr")?;
            slice_mut(value, nvr, "value")?;
            slice(vr, nvr, "vr")?
        };
        match refs.first() {
            None => Ok(OK),
            Some(r) => Err(format!("no Boolean variable has value reference {r}: this FMU has none")),
        }
    })
}

/// fmi2GetString (§2.1.7): the FMU has no String variable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(c: Component, vr: *const ValueReference, nvr: usize, value: *mut *const c_char) -> Status {
    with(c, "fmi2GetString", |_| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let refs = unsafe {
            slice_mut(value, nvr, "value")?;
            slice(vr, nvr, "vr")?
        };
        match refs.first() {
            None => Ok(OK),
            Some(r) => Err(format!("no String variable has value reference {r}: this FMU has none")),
        }
    })
}

/// fmi2SetReal (§2.1.7).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(c: Component, vr: *const ValueReference, nvr: usize, value: *const f64) -> Status {
    with(c, "fmi2SetReal", |s| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let (refs, values) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        s.instance.set_real(refs, values).map(|()| OK)
    })
}

/// fmi2SetInteger (§2.1.7): the Enumerations.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(c: Component, vr: *const ValueReference, nvr: usize, value: *const c_int) -> Status {
    with(c, "fmi2SetInteger", |s| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let (refs, values) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        s.instance.set_integer(refs, values).map(|()| OK)
    })
}

/// fmi2SetBoolean (§2.1.7): the FMU has no Boolean variable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(c: Component, vr: *const ValueReference, nvr: usize, value: *const Boolean) -> Status {
    with(c, "fmi2SetBoolean", |_| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let refs = unsafe {
            slice(value, nvr, "value")?;
            slice(vr, nvr, "vr")?
        };
        match refs.first() {
            None => Ok(OK),
            Some(r) => Err(format!("no Boolean variable has value reference {r}: this FMU has none")),
        }
    })
}

/// fmi2SetString (§2.1.7): the FMU has no String variable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(c: Component, vr: *const ValueReference, nvr: usize, value: *const *const c_char) -> Status {
    with(c, "fmi2SetString", |_| {
        // SAFETY: arrays of nvr values (§2.1.7).
        let refs = unsafe {
            slice(value, nvr, "value")?;
            slice(vr, nvr, "vr")?
        };
        match refs.first() {
            None => Ok(OK),
            Some(r) => Err(format!("no String variable has value reference {r}: this FMU has none")),
        }
    })
}

const NO_STATE: &str = "this FMU cannot get, set or serialize its state (canGetAndSetFMUstate and canSerializeFMUstate are false)";

/// fmi2GetFMUstate (§2.1.8): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, _state: *mut *mut c_void) -> Status {
    unsupported(c, "fmi2GetFMUstate", NO_STATE)
}

/// fmi2SetFMUstate (§2.1.8): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, _state: *mut c_void) -> Status {
    unsupported(c, "fmi2SetFMUstate", NO_STATE)
}

/// fmi2FreeFMUstate (§2.1.8): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, _state: *mut *mut c_void) -> Status {
    unsupported(c, "fmi2FreeFMUstate", NO_STATE)
}

/// fmi2SerializedFMUstateSize (§2.1.8): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Component, _state: *mut c_void, _size: *mut usize) -> Status {
    unsupported(c, "fmi2SerializedFMUstateSize", NO_STATE)
}

/// fmi2SerializeFMUstate (§2.1.8): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: Component, _state: *mut c_void, _bytes: *mut c_char, _size: usize) -> Status {
    unsupported(c, "fmi2SerializeFMUstate", NO_STATE)
}

/// fmi2DeSerializeFMUstate (§2.1.8): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: Component, _bytes: *const c_char, _size: usize, _state: *mut *mut c_void) -> Status {
    unsupported(c, "fmi2DeSerializeFMUstate", NO_STATE)
}

/// fmi2GetDirectionalDerivative (§2.1.9): not offered (providesDirectionalDerivative is false).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    _unknown: *const ValueReference,
    _n_unknown: usize,
    _known: *const ValueReference,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Status {
    unsupported(c, "fmi2GetDirectionalDerivative", "this FMU gives no directional derivatives (providesDirectionalDerivative is false)")
}

/// fmi2EnterEventMode (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: Component) -> Status {
    unsupported(c, "fmi2EnterEventMode", CS_ONLY)
}

/// fmi2NewDiscreteStates (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Component, _info: *mut c_void) -> Status {
    unsupported(c, "fmi2NewDiscreteStates", CS_ONLY)
}

/// fmi2EnterContinuousTimeMode (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Component) -> Status {
    unsupported(c, "fmi2EnterContinuousTimeMode", CS_ONLY)
}

/// fmi2CompletedIntegratorStep (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Component,
    _no_set_prior: Boolean,
    _enter_event_mode: *mut Boolean,
    _terminate: *mut Boolean,
) -> Status {
    unsupported(c, "fmi2CompletedIntegratorStep", CS_ONLY)
}

/// fmi2SetTime (§3.2.1, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: Component, _time: f64) -> Status {
    unsupported(c, "fmi2SetTime", CS_ONLY)
}

/// fmi2SetContinuousStates (§3.2.1, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: Component, _x: *const f64, _nx: usize) -> Status {
    unsupported(c, "fmi2SetContinuousStates", CS_ONLY)
}

/// fmi2GetDerivatives (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: Component, _dx: *mut f64, _nx: usize) -> Status {
    unsupported(c, "fmi2GetDerivatives", CS_ONLY)
}

/// fmi2GetEventIndicators (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: Component, _z: *mut f64, _nz: usize) -> Status {
    unsupported(c, "fmi2GetEventIndicators", CS_ONLY)
}

/// fmi2GetContinuousStates (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: Component, _x: *mut f64, _nx: usize) -> Status {
    unsupported(c, "fmi2GetContinuousStates", CS_ONLY)
}

/// fmi2GetNominalsOfContinuousStates (§3.2.2, model exchange): not offered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: Component, _x: *mut f64, _nx: usize) -> Status {
    unsupported(c, "fmi2GetNominalsOfContinuousStates", CS_ONLY)
}

/// fmi2SetRealInputDerivatives (§4.2.1): not offered (canInterpolateInputs is false: inputs are held over a step).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status {
    unsupported(c, "fmi2SetRealInputDerivatives", "this FMU holds its inputs over a step (canInterpolateInputs is false)")
}

/// fmi2GetRealOutputDerivatives (§4.2.1): not offered (maxOutputDerivativeOrder is 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    unsupported(c, "fmi2GetRealOutputDerivatives", "this FMU gives no output derivatives (maxOutputDerivativeOrder is 0)")
}

/// fmi2DoStep (§4.2.2): whole steps of dt from the current communication point.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: Component, current: f64, step: f64, _no_set_prior: Boolean) -> Status {
    with(c, "fmi2DoStep", |s| s.instance.do_step(current, step).map(|()| OK))
}

/// fmi2CancelStep (§4.2.2): nothing to cancel, fmi2DoStep never returns fmi2Pending.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    unsupported(c, "fmi2CancelStep", "fmi2DoStep is synchronous here (it never returns fmi2Pending): there is no step to cancel")
}

const SYNCHRONOUS: &str = "fmi2DoStep is synchronous here (it never returns fmi2Pending): there is no status to ask for";

/// fmi2GetStatus (§4.2.3): only asked after fmi2Pending, which never happens.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, _kind: c_int, _value: *mut Status) -> Status {
    unsupported(c, "fmi2GetStatus", SYNCHRONOUS)
}

/// fmi2GetRealStatus (§4.2.3): fmi2LastSuccessfulTime (2) is the time reached.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status {
    with(c, "fmi2GetRealStatus", |s| {
        if kind != 2 {
            return Err(format!("status kind {kind}: only fmi2LastSuccessfulTime (2) is a Real status"));
        }
        // SAFETY: null or one value.
        let v = unsafe { value.as_mut() }.ok_or("value is a null pointer")?;
        *v = s.instance.time();
        Ok(OK)
    })
}

/// fmi2GetIntegerStatus (§4.2.3): there is none.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Component, _kind: c_int, _value: *mut c_int) -> Status {
    unsupported(c, "fmi2GetIntegerStatus", "FMI 2.0 defines no Integer status")
}

/// fmi2GetBooleanStatus (§4.2.3): fmi2Terminated (3) is false, the FMU never asks to end the run.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut Boolean) -> Status {
    with(c, "fmi2GetBooleanStatus", |_| {
        if kind != 3 {
            return Err(format!("status kind {kind}: only fmi2Terminated (3) is a Boolean status"));
        }
        // SAFETY: null or one value.
        let v = unsafe { value.as_mut() }.ok_or("value is a null pointer")?;
        *v = 0;
        Ok(OK)
    })
}

/// fmi2GetStringStatus (§4.2.3): fmi2PendingStatus, never pending.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: Component, _kind: c_int, _value: *mut *const c_char) -> Status {
    unsupported(c, "fmi2GetStringStatus", SYNCHRONOUS)
}

/// Every FMI 2.0 function this library exports, for the test that the list is complete.
pub const EXPORTED: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// file: URIs as importers write them (FMPy: `Path.as_uri()`), with percent escapes.
    #[test]
    fn resource_locations() {
        assert_eq!(resource_path("file:///tmp/a%20b/resources").unwrap(), PathBuf::from("/tmp/a b/resources"));
        assert_eq!(resource_path("file:/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resource_path("file://localhost/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resource_path("file:///tmp/100%").unwrap(), PathBuf::from("/tmp/100%"));
        assert!(resource_path("http://x/y").unwrap_err().contains("is not a file: URI"));
    }

    /// The FMI 2.0 headers FMPy ships declare 44 functions (fmi2Functions.h);
    /// the list names each once.
    #[test]
    fn the_list_of_functions_is_complete() {
        let mut names = EXPORTED.to_vec();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 44);
    }
}

//! The 34 FMI 2.0 CS entry points, generic over the model. Every function: NULL checks, the
//! state machine of FMI 2.0 §4.2.4 (a call in a forbidden state logs "Illegal call sequence" and
//! returns fmi2Error), argument validation, panics caught without a word on stderr (`panics::catch`: a panic becomes fmi2Fatal, logged), and a
//! logged reason for every refused call. No pointer argument is kept after a call returns.

use super::ffi::*;
use super::logger::Logger;
use super::panics;
use super::state_bytes::{self, StateError, StateReader, StateWriter};
use super::{Described, Experiment, InstanceContext, Model, StepResult};
use crate::store::Store;
use crate::variables::{BaseType, OutOfRange, Variable};
use std::collections::HashSet;
use std::ffi::{CStr, CString, c_char, c_int};

/// How the exported symbols reach the (lazily built, cached) description of their model.
pub type DescribedFn<M> = fn() -> Result<&'static Described<M>, &'static str>;

// The states of FMI 2.0 §4.2.4 as bits, so each function's legal states are one mask.
pub const START_END: u32 = 1 << 0;
pub const INSTANTIATED: u32 = 1 << 1;
pub const INIT_MODE: u32 = 1 << 2;
pub const STEP_COMPLETE: u32 = 1 << 3;
pub const STEP_IN_PROGRESS: u32 = 1 << 4;
pub const STEP_FAILED: u32 = 1 << 5;
pub const STEP_CANCELED: u32 = 1 << 6;
pub const TERMINATED: u32 = 1 << 7;
pub const ERROR: u32 = 1 << 8;
pub const FATAL: u32 = 1 << 9;

const ANY_ALIVE: u32 = INSTANTIATED | INIT_MODE | STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
const MASK_SET_DEBUG_LOGGING: u32 = ANY_ALIVE;
// FreeInstance is also accepted in Fatal so that a host can always release the memory.
const MASK_FREE: u32 = INSTANTIATED | INIT_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR | FATAL;
const MASK_SETUP: u32 = INSTANTIATED;
const MASK_ENTER_INIT: u32 = INSTANTIATED;
const MASK_EXIT_INIT: u32 = INIT_MODE;
const MASK_TERMINATE: u32 = STEP_COMPLETE | STEP_FAILED;
const MASK_RESET: u32 = INSTANTIATED | INIT_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
const MASK_GET: u32 = INIT_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
const MASK_SET: u32 = INSTANTIATED | INIT_MODE | STEP_COMPLETE;
const MASK_GET_STATE: u32 = INSTANTIATED | INIT_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
const MASK_STATE_OPS: u32 = MASK_GET_STATE;
const MASK_DIR_DERIV: u32 = INIT_MODE | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
const MASK_SET_INPUT_DERIV: u32 = INSTANTIATED | INIT_MODE | STEP_COMPLETE;
const MASK_GET_OUTPUT_DERIV: u32 = STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
const MASK_DO_STEP: u32 = STEP_COMPLETE;
const MASK_CANCEL_STEP: u32 = STEP_IN_PROGRESS;
const MASK_GET_STATUS: u32 = STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED;

pub fn state_name(s: u32) -> &'static str {
    match s {
        START_END => "StartAndEnd",
        INSTANTIATED => "Instantiated",
        INIT_MODE => "InitializationMode",
        STEP_COMPLETE => "StepComplete",
        STEP_IN_PROGRESS => "StepInProgress",
        STEP_FAILED => "StepFailed",
        STEP_CANCELED => "StepCanceled",
        TERMINATED => "Terminated",
        ERROR => "Error",
        FATAL => "Fatal",
        _ => "?",
    }
}

/// Relative tolerance for matching a communication point (libcosim derives times from int64 ns).
const TIME_TOLERANCE: f64 = 1e-9;

fn time_close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIME_TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// An FMU state handed to the host: the sealed bytes, owned by the instance that made it.
struct SavedState {
    bytes: Vec<u8>,
}

/// One FMU instance.
pub struct Instance<M: Model> {
    described: &'static Described<M>,
    log: Logger,
    ctx: InstanceContext,
    state: u32,
    model: M,
    store: Store,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    last_successful_time: f64,
    dirty: bool,
    string_out: Vec<CString>,
    saved_states: HashSet<usize>,
}

impl<M: Model> Instance<M> {
    fn reset_values(&mut self) -> Result<(), String> {
        self.model = M::instantiate(&self.ctx, &self.described.vars, &self.log)?;
        self.store = super::start_store(self.described);
        self.start_time = 0.0;
        self.stop_time = None;
        self.time = 0.0;
        self.last_successful_time = 0.0;
        self.dirty = true;
        Ok(())
    }

    fn describe_var(v: &Variable) -> String {
        format!("'{}' (vr {})", v.name, v.value_reference)
    }

    /// Look up every vr, check its type and, for a Set, whether it may be set now.
    fn resolve(&self, f: &str, vrs: &[u32], t: BaseType, set: bool) -> Result<Vec<&'static Variable>, String> {
        let desc = &self.described.description;
        let mut out = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            let v = desc.variable(vr).ok_or_else(|| format!("{f}: unknown value reference {vr}"))?;
            if v.base_type != t {
                return Err(format!(
                    "{f}: {} is of type {}, not {}",
                    Self::describe_var(v),
                    v.base_type.as_str(),
                    t.as_str()
                ));
            }
            if set {
                let ok = match self.state {
                    INSTANTIATED => v.settable_instantiated(),
                    INIT_MODE => v.settable_initialization(),
                    STEP_COMPLETE => v.settable_step(),
                    _ => false,
                };
                if !ok {
                    return Err(format!(
                        "{f}: {} (causality={}, variability={}) cannot be set in state {}",
                        Self::describe_var(v),
                        v.causality.as_str(),
                        v.variability.as_str(),
                        state_name(self.state)
                    ));
                }
            }
            // SAFETY of the 'static: `described` is 'static, so are its variables.
            out.push(unsafe { &*(v as *const Variable) });
        }
        Ok(out)
    }

    /// Bring outputs up to date before a Get if inputs changed since the last computation.
    fn refresh(&mut self) {
        if self.dirty && matches!(self.state, INIT_MODE | STEP_COMPLETE) {
            self.model.calculate_values(&mut self.store, &self.log);
        }
        self.dirty = false;
    }

    /// Validate a value for `v` against finiteness and the declared [min, max] and the variable's
    /// out-of-range policy. Returns the value to store (None: refused, `old` stays), logging why
    /// and raising `worst` to Warning (saturated) or Discard (refused).
    fn checked(&self, f: &str, v: &Variable, x: f64, old: f64, worst: &mut Status) -> Option<f64> {
        let lo = v.min.unwrap_or(f64::NEG_INFINITY);
        let hi = v.max.unwrap_or(f64::INFINITY);
        let (value, status, msg) = if !x.is_finite() {
            (None, Status::Discard, format!("value {x} for {} is not finite; refused, it keeps {old}", Self::describe_var(v)))
        } else if x < lo || x > hi {
            match v.out_of_range {
                OutOfRange::Saturate => {
                    let c = x.clamp(lo, hi);
                    (Some(c), Status::Warning, format!("value {x} for {} is outside [{lo}, {hi}]; saturated to {c}", Self::describe_var(v)))
                }
                OutOfRange::Refuse => {
                    (None, Status::Discard, format!("value {x} for {} is outside [{lo}, {hi}]; refused, it keeps {old}", Self::describe_var(v)))
                }
            }
        } else {
            return Some(x);
        };
        self.log.status(status, &format!("{f}: {msg}"));
        *worst = (*worst).max(status);
        value
    }

    // ---- FMU state ------------------------------------------------------------------------
    fn snapshot(&self) -> Vec<u8> {
        let mut w = StateWriter::new();
        w.u32(self.state);
        w.f64(self.time);
        w.f64(self.start_time);
        w.bool(self.stop_time.is_some());
        w.f64(self.stop_time.unwrap_or(0.0));
        w.f64(self.last_successful_time);
        w.bool(self.dirty);
        w.f64s(&self.store.reals);
        w.u64(self.store.integers.len() as u64);
        self.store.integers.iter().for_each(|x| w.i32(*x));
        w.u64(self.store.booleans.len() as u64);
        self.store.booleans.iter().for_each(|x| w.bool(*x));
        w.u64(self.store.strings.len() as u64);
        self.store.strings.iter().for_each(|x| w.str(x));
        let mut mw = StateWriter::new();
        self.model.save_state(&mut mw);
        w.bytes(&mw.into_payload());
        state_bytes::seal(&self.described.description.guid, &w.into_payload())
    }

    /// Validate completely, then apply: on error nothing is changed.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        let payload = state_bytes::unseal(&self.described.description.guid, bytes)?;
        let mut r = StateReader::new(payload);
        let state = r.u32()?;
        if state.count_ones() != 1 || state & MASK_GET_STATE == 0 {
            return Err(StateError(format!("invalid machine state {state:#x} in FMU state")));
        }
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let last = r.f64()?;
        let dirty = r.bool()?;
        if ![time, start_time, stop, last].iter().all(|x| x.is_finite()) {
            return Err(StateError("non-finite time in FMU state".into()));
        }
        let counts = self.described.description.slot_counts;
        let reals = r.f64s_exact(counts[0])?;
        let expect = |n: u64, want: usize, what: &str| {
            if n == want as u64 { Ok(()) } else { Err(StateError(format!("FMU state holds {n} {what} values, {want} expected"))) }
        };
        let n = r.u64()?;
        expect(n, counts[1], "Integer")?;
        let integers = (0..counts[1]).map(|_| r.i32()).collect::<Result<Vec<_>, _>>()?;
        let n = r.u64()?;
        expect(n, counts[2], "Boolean")?;
        let booleans = (0..counts[2]).map(|_| r.bool()).collect::<Result<Vec<_>, _>>()?;
        let n = r.u64()?;
        expect(n, counts[3], "String")?;
        let strings = (0..counts[3]).map(|_| r.str()).collect::<Result<Vec<_>, _>>()?;
        let model_bytes = r.bytes()?;
        r.finish()?;
        // The model validates its own part into a scratch copy first.
        let mut model = M::instantiate(&self.ctx, &self.described.vars, &self.log).map_err(StateError)?;
        let mut mr = StateReader::new(model_bytes);
        model.load_state(&mut mr)?;
        mr.finish()?;
        self.model = model;
        self.store = Store { reals, integers, booleans, strings };
        self.state = state;
        self.time = time;
        self.start_time = start_time;
        self.stop_time = has_stop.then_some(stop);
        self.last_successful_time = last;
        self.dirty = dirty;
        Ok(())
    }

    fn outputs_finite(&self) -> Result<(), String> {
        for &slot in &self.described.output_real_slots {
            let x = self.store.reals[slot];
            if !x.is_finite() {
                let v = self.described.description.variables.iter().find(|v| v.base_type == BaseType::Real && v.slot == slot).unwrap();
                return Err(format!("output {} became {x}", Self::describe_var(v)));
            }
        }
        Ok(())
    }
}

// ---- helpers on raw pointers ------------------------------------------------------------------

/// A C string argument as UTF-8 (None for NULL).
unsafe fn opt_str<'a>(p: *const c_char) -> Option<Result<&'a str, ()>> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the host passes a NUL-terminated string valid for the call.
        Some(unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| ()))
    }
}

/// A slice argument: empty for n == 0 (pointer may be NULL), Err for NULL with n > 0.
unsafe fn slice_arg<'a, T>(p: *const T, n: usize) -> Result<&'a [T], ()> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(())
    } else {
        // SAFETY: the host guarantees `n` readable elements at `p` for the call.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_out<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], ()> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(())
    } else {
        // SAFETY: the host guarantees `n` writable elements at `p` for the call.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// Run `body` on the instance behind `c` if the machine is in one of `mask`'s states.
/// NULL → fmi2Error (nothing to log with). Illegal state → logged, fmi2Error, state Error.
/// A panic → logged, fmi2Fatal, state Fatal. An Error/Fatal result moves the state likewise.
fn with_instance<M: Model>(
    c: Fmi2Component,
    f: &str,
    mask: u32,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Fmi2Status {
    if c.is_null() {
        return Status::Error as Fmi2Status;
    }
    let inst = c as *mut Instance<M>;
    let result = panics::catch(|| {
        // SAFETY: non-NULL components are those fmi2Instantiate returned (host contract).
        let i = unsafe { &mut *inst };
        if i.state & mask == 0 {
            i.log.status(Status::Error, &format!("{f}: Illegal call sequence (state {}).", state_name(i.state)));
            if i.state != FATAL {
                i.state = ERROR;
            }
            return Status::Error;
        }
        let s = body(i);
        match s {
            Status::Error => i.state = ERROR,
            Status::Fatal => i.state = FATAL,
            _ => {}
        }
        s
    });
    match result {
        Ok(s) => s as Fmi2Status,
        Err(what) => {
            // SAFETY: the instance memory is intact; only the model's invariants may not be.
            let _ = panics::catch(|| {
                let i = unsafe { &mut *inst };
                i.state = FATAL;
                i.log.status(Status::Fatal, &format!("{f}: internal error (panic: {what}); the instance is unusable"));
            });
            Status::Fatal as Fmi2Status
        }
    }
}

fn guarded(default: Fmi2Status, body: impl FnOnce() -> Fmi2Status) -> Fmi2Status {
    panics::catch(body).unwrap_or(default)
}

// ---- the 34 functions --------------------------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// Pointer arguments as in FMI 2.0 `fmi2Instantiate`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    described: DescribedFn<M>,
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let r = panics::catch(|| unsafe {
        instantiate_inner::<M>(described, instance_name, fmu_type, guid, resource_location, functions, visible, logging_on)
    });
    r.unwrap_or(std::ptr::null_mut())
}

#[allow(clippy::too_many_arguments)]
unsafe fn instantiate_inner<M: Model>(
    described: DescribedFn<M>,
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL, valid for the duration of the call; copied, never retained.
    let cb = unsafe { &*functions };
    let (logger_fn, env) = (cb.logger, cb.component_environment);
    let name = match unsafe { opt_str(instance_name) } {
        Some(Ok(n)) => n.to_string(),
        _ => String::new(),
    };
    let d = match described() {
        Ok(d) => d,
        Err(e) => {
            let l = Logger::new(logger_fn, env, &name, &crate::description::STANDARD_CATEGORIES.iter().map(|c| c.0.to_string()).collect::<Vec<_>>(), true);
            l.status(Status::Error, &format!("fmi2Instantiate: the model description is invalid: {e}"));
            return std::ptr::null_mut();
        }
    };
    let log = Logger::new(logger_fn, env, &name, &d.description.categories, logging_on != FMI2_FALSE);
    let fail = |m: String| {
        log.status(Status::Error, &format!("fmi2Instantiate: {m}"));
        std::ptr::null_mut()
    };
    if name.trim().is_empty() {
        return fail("instanceName is NULL, blank or not UTF-8".into());
    }
    if fmu_type != FMI2_CO_SIMULATION {
        return fail(format!(
            "fmuType {fmu_type} requested; {} supports only fmi2CoSimulation (1)",
            d.description.info.model_identifier
        ));
    }
    match unsafe { opt_str(guid) } {
        Some(Ok(g)) if g == d.description.guid => {}
        Some(Ok(g)) => return fail(format!("GUID {g} does not match this binary's {}", d.description.guid)),
        _ => return fail("fmuGUID is NULL or not UTF-8".into()),
    }
    let uri = match unsafe { opt_str(resource_location) } {
        None => None,
        Some(Ok(u)) => Some(u),
        Some(Err(())) => return fail("fmuResourceLocation is not UTF-8".into()),
    };
    let resource_dir = match super::uri::resource_dir_from_uri(uri) {
        Ok(Some(p)) => Some(p),
        Ok(None) => {
            let p = super::uri::resource_dir_from_library(described as usize);
            log.debug(&format!("fmi2Instantiate: no fmuResourceLocation given; using {p:?} next to the binary"));
            p
        }
        Err(e) => {
            log.warning(&format!("fmi2Instantiate: {e}; falling back to the resources next to the binary"));
            super::uri::resource_dir_from_library(described as usize)
        }
    };
    let ctx = InstanceContext { instance_name: name.clone(), resource_dir, visible: visible != FMI2_FALSE };
    let model = match M::instantiate(&ctx, &d.vars, &log) {
        Ok(m) => m,
        Err(e) => return fail(e),
    };
    let inst = Instance::<M> {
        described: d,
        log,
        ctx,
        state: INSTANTIATED,
        model,
        store: super::start_store(d),
        start_time: 0.0,
        stop_time: None,
        time: 0.0,
        last_successful_time: 0.0,
        dirty: true,
        string_out: Vec::new(),
        saved_states: HashSet::new(),
    };
    inst.log.debug(&format!("fmi2Instantiate: instance '{name}' of {} created", d.description.info.model_identifier));
    Box::into_raw(Box::new(inst)) as Fmi2Component
}

pub fn free_instance<M: Model>(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = guarded(0, || {
        let inst = c as *mut Instance<M>;
        // SAFETY: `c` came from fmi2Instantiate; read the state without taking ownership.
        let legal = unsafe { (*inst).state } & MASK_FREE != 0;
        if !legal {
            let i = unsafe { &mut *inst };
            i.log.status(Status::Error, &format!("fmi2FreeInstance: Illegal call sequence (state {}).", state_name(i.state)));
            return Status::Error as Fmi2Status;
        }
        // SAFETY: ownership returns to Rust exactly once; outstanding FMU states are freed with it.
        let boxed = unsafe { Box::from_raw(inst) };
        for p in &boxed.saved_states {
            drop(unsafe { Box::from_raw(*p as *mut SavedState) });
        }
        drop(boxed);
        0
    });
}

/// # Safety
/// `categories` must hold `n` C strings when `n > 0`.
pub unsafe fn set_debug_logging<M: Model>(c: Fmi2Component, on: Fmi2Boolean, n: usize, categories: *const Fmi2String) -> Fmi2Status {
    with_instance::<M>(c, "fmi2SetDebugLogging", MASK_SET_DEBUG_LOGGING, |i| {
        let Ok(cats) = (unsafe { slice_arg(categories, n) }) else {
            i.log.status(Status::Error, "fmi2SetDebugLogging: categories is NULL with nCategories > 0");
            return Status::Error;
        };
        let mut names = Vec::with_capacity(n);
        for &p in cats {
            match unsafe { opt_str(p) } {
                Some(Ok(s)) => names.push(s.to_string()),
                _ => {
                    i.log.status(Status::Error, "fmi2SetDebugLogging: a category is NULL or not UTF-8");
                    return Status::Error;
                }
            }
        }
        match i.log.set_debug_logging(on != FMI2_FALSE, &names) {
            Ok(()) => Status::Ok,
            Err(bad) => {
                i.log.status(Status::Error, &format!("fmi2SetDebugLogging: unknown log category '{bad}' (declared: {})", i.described.description.categories.join(", ")));
                Status::Error
            }
        }
    })
}

pub fn setup_experiment<M: Model>(c: Fmi2Component, tol_defined: Fmi2Boolean, _tol: f64, start: f64, stop_defined: Fmi2Boolean, stop: f64) -> Fmi2Status {
    with_instance::<M>(c, "fmi2SetupExperiment", MASK_SETUP, |i| {
        let _ = tol_defined; // a fixed-step CS model ignores the tolerance
        if !start.is_finite() {
            i.log.status(Status::Error, &format!("fmi2SetupExperiment: startTime {start} is not finite"));
            return Status::Error;
        }
        if stop_defined != FMI2_FALSE && !(stop.is_finite() && stop >= start) {
            i.log.status(Status::Error, &format!("fmi2SetupExperiment: stopTime {stop} must be finite and >= startTime {start}"));
            return Status::Error;
        }
        i.start_time = start;
        i.time = start;
        i.last_successful_time = start;
        i.stop_time = (stop_defined != FMI2_FALSE).then_some(stop);
        Status::Ok
    })
}

pub fn enter_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2EnterInitializationMode", MASK_ENTER_INIT, |i| {
        i.state = INIT_MODE;
        i.log.event("fmi2EnterInitializationMode: initialization mode");
        Status::Ok
    })
}

pub fn exit_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2ExitInitializationMode", MASK_EXIT_INIT, |i| {
        let experiment = Experiment { start_time: i.start_time, stop_time: i.stop_time };
        if let Err(e) = i.model.exit_initialization(&mut i.store, &experiment, &i.log) {
            i.log.status(Status::Error, &format!("fmi2ExitInitializationMode: {e}"));
            return Status::Error;
        }
        if let Err(e) = i.outputs_finite() {
            i.log.status(Status::Error, &format!("fmi2ExitInitializationMode: {e}"));
            return Status::Error;
        }
        i.dirty = false;
        i.time = i.start_time;
        i.last_successful_time = i.start_time;
        i.state = STEP_COMPLETE;
        i.log.event(&format!("fmi2ExitInitializationMode: initialized at t = {}", i.start_time));
        Status::Ok
    })
}

pub fn terminate<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2Terminate", MASK_TERMINATE, |i| {
        i.state = TERMINATED;
        i.log.event(&format!("fmi2Terminate: terminated at t = {}", i.time));
        Status::Ok
    })
}

pub fn reset<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2Reset", MASK_RESET, |i| match i.reset_values() {
        Ok(()) => {
            i.state = INSTANTIATED;
            i.log.event("fmi2Reset: back to the instantiated state");
            Status::Ok
        }
        Err(e) => {
            i.log.status(Status::Error, &format!("fmi2Reset: {e}"));
            Status::Error
        }
    })
}

/// The common part of every Get*: array checks, vr resolution, lazy refresh; `read` fills `out`.
unsafe fn get_values<M: Model, T>(
    c: Fmi2Component,
    f: &'static str,
    base: BaseType,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    read: impl FnOnce(&mut Instance<M>, &[&'static Variable], &mut [T]),
) -> Fmi2Status {
    with_instance::<M>(c, f, MASK_GET, |i| {
        let (Ok(vrs), Ok(out)) = (unsafe { slice_arg(vr, nvr) }, unsafe { slice_out(value, nvr) }) else {
            i.log.status(Status::Error, &format!("{f}: vr or value is NULL with nvr > 0"));
            return Status::Error;
        };
        match i.resolve(f, vrs, base, false) {
            Ok(vars) => {
                i.refresh();
                read(i, &vars, out);
                Status::Ok
            }
            Err(e) => {
                i.log.status(Status::Error, &e);
                Status::Error
            }
        }
    })
}

/// The common part of every Set*: array checks, vr resolution and settability for the current
/// state (all before anything is written); `apply` validates and stores each value.
unsafe fn set_values<M: Model, T>(
    c: Fmi2Component,
    f: &'static str,
    base: BaseType,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const T,
    apply: impl FnOnce(&mut Instance<M>, &[&'static Variable], &[T]) -> Status,
) -> Fmi2Status {
    with_instance::<M>(c, f, MASK_SET, |i| {
        let (Ok(vrs), Ok(vals)) = (unsafe { slice_arg(vr, nvr) }, unsafe { slice_arg(value, nvr) }) else {
            i.log.status(Status::Error, &format!("{f}: vr or value is NULL with nvr > 0"));
            return Status::Error;
        };
        match i.resolve(f, vrs, base, true) {
            Ok(vars) => {
                let s = apply(i, &vars, vals);
                i.dirty = true;
                s
            }
            Err(e) => {
                i.log.status(Status::Error, &e);
                Status::Error
            }
        }
    })
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`.
pub unsafe fn get_real<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2Real) -> Fmi2Status {
    unsafe {
        get_values::<M, _>(c, "fmi2GetReal", BaseType::Real, vr, nvr, value, |i, vars, out| {
            out.iter_mut().zip(vars).for_each(|(o, v)| *o = i.store.reals[v.slot])
        })
    }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`.
pub unsafe fn get_integer<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2Integer) -> Fmi2Status {
    unsafe {
        get_values::<M, _>(c, "fmi2GetInteger", BaseType::Integer, vr, nvr, value, |i, vars, out| {
            out.iter_mut().zip(vars).for_each(|(o, v)| *o = i.store.integers[v.slot])
        })
    }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`.
pub unsafe fn get_boolean<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2Boolean) -> Fmi2Status {
    unsafe {
        get_values::<M, _>(c, "fmi2GetBoolean", BaseType::Boolean, vr, nvr, value, |i, vars, out| {
            out.iter_mut().zip(vars).for_each(|(o, v)| *o = i.store.booleans[v.slot] as Fmi2Boolean)
        })
    }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`. The returned strings stay valid
/// until the next fmi2GetString on this instance.
pub unsafe fn get_string<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut Fmi2String) -> Fmi2Status {
    unsafe {
        get_values::<M, _>(c, "fmi2GetString", BaseType::String, vr, nvr, value, |i, vars, out| {
            i.string_out = vars.iter().map(|v| CString::new(i.store.strings[v.slot].replace('\0', "")).unwrap_or_default()).collect();
            out.iter_mut().zip(&i.string_out).for_each(|(o, s)| *o = s.as_ptr());
        })
    }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`.
pub unsafe fn set_real<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2Real) -> Fmi2Status {
    unsafe {
        set_values::<M, _>(c, "fmi2SetReal", BaseType::Real, vr, nvr, value, |i, vars, vals| {
            let mut worst = Status::Ok;
            for (v, &x) in vars.iter().zip(vals) {
                let old = i.store.reals[v.slot];
                if let Some(x) = i.checked("fmi2SetReal", v, x, old, &mut worst) {
                    i.store.reals[v.slot] = x;
                }
            }
            worst
        })
    }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`.
pub unsafe fn set_integer<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2Integer) -> Fmi2Status {
    unsafe {
        set_values::<M, _>(c, "fmi2SetInteger", BaseType::Integer, vr, nvr, value, |i, vars, vals| {
            let mut worst = Status::Ok;
            for (v, &x) in vars.iter().zip(vals) {
                let old = i.store.integers[v.slot] as f64;
                // Integer bounds are whole numbers, so the saturated value is exact.
                if let Some(x) = i.checked("fmi2SetInteger", v, x as f64, old, &mut worst) {
                    i.store.integers[v.slot] = x as i32;
                }
            }
            worst
        })
    }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`.
pub unsafe fn set_boolean<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2Boolean) -> Fmi2Status {
    unsafe {
        set_values::<M, _>(c, "fmi2SetBoolean", BaseType::Boolean, vr, nvr, value, |i, vars, vals| {
            // Any non-zero fmi2Boolean is true.
            vars.iter().zip(vals).for_each(|(v, &x)| i.store.booleans[v.slot] = x != FMI2_FALSE);
            Status::Ok
        })
    }
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements when `nvr > 0`; strings are copied.
pub unsafe fn set_string<M: Model>(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const Fmi2String) -> Fmi2Status {
    unsafe {
        set_values::<M, _>(c, "fmi2SetString", BaseType::String, vr, nvr, value, |i, vars, vals| {
            let mut copies = Vec::with_capacity(vals.len());
            for (v, &p) in vars.iter().zip(vals) {
                match opt_str(p) {
                    Some(Ok(s)) => copies.push(s.to_string()),
                    _ => {
                        i.log.status(Status::Error, &format!("fmi2SetString: value for '{}' is NULL or not UTF-8", v.name));
                        return Status::Error;
                    }
                }
            }
            vars.iter().zip(copies).for_each(|(v, s)| i.store.strings[v.slot] = s);
            Status::Ok
        })
    }
}

/// # Safety
/// `state` must be a valid out-pointer.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    with_instance::<M>(c, "fmi2GetFMUstate", MASK_GET_STATE, |i| {
        if state.is_null() {
            i.log.status(Status::Error, "fmi2GetFMUstate: FMUstate is NULL");
            return Status::Error;
        }
        let bytes = i.snapshot();
        // SAFETY: out-pointer checked non-NULL.
        let existing = unsafe { *state };
        if !existing.is_null() {
            if !i.saved_states.contains(&(existing as usize)) {
                i.log.status(Status::Error, "fmi2GetFMUstate: *FMUstate is not NULL and not a state of this instance");
                return Status::Error;
            }
            // SAFETY: a state this instance allocated and still owns: overwrite in place.
            unsafe { (*(existing as *mut SavedState)).bytes = bytes };
        } else {
            let p = Box::into_raw(Box::new(SavedState { bytes }));
            i.saved_states.insert(p as usize);
            unsafe { *state = p as Fmi2FmuState };
        }
        Status::Ok
    })
}

fn owned_state<'a, M: Model>(i: &Instance<M>, f: &str, s: Fmi2FmuState) -> Option<&'a SavedState> {
    if s.is_null() || !i.saved_states.contains(&(s as usize)) {
        i.log.status(Status::Error, &format!("{f}: FMUstate is NULL or was not created by this instance"));
        return None;
    }
    // SAFETY: the pointer is one this instance allocated and has not freed.
    Some(unsafe { &*(s as *const SavedState) })
}

pub fn set_fmu_state<M: Model>(c: Fmi2Component, s: Fmi2FmuState) -> Fmi2Status {
    with_instance::<M>(c, "fmi2SetFMUstate", MASK_STATE_OPS, |i| {
        let Some(saved) = owned_state(i, "fmi2SetFMUstate", s) else { return Status::Error };
        let bytes = saved.bytes.clone();
        match i.restore(&bytes) {
            Ok(()) => Status::Ok,
            Err(e) => {
                i.log.status(Status::Error, &format!("fmi2SetFMUstate: {e}"));
                Status::Error
            }
        }
    })
}

/// # Safety
/// `state` must be a valid pointer to an FMU-state handle (or NULL).
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    with_instance::<M>(c, "fmi2FreeFMUstate", MASK_STATE_OPS, |i| {
        if state.is_null() {
            return Status::Ok;
        }
        let s = unsafe { *state };
        if s.is_null() {
            return Status::Ok;
        }
        if !i.saved_states.remove(&(s as usize)) {
            i.log.status(Status::Error, "fmi2FreeFMUstate: FMUstate was not created by this instance (or was freed already)");
            return Status::Error;
        }
        // SAFETY: removed from the owned set, so freed exactly once.
        drop(unsafe { Box::from_raw(s as *mut SavedState) });
        unsafe { *state = std::ptr::null_mut() };
        Status::Ok
    })
}

/// # Safety
/// `size` must be a valid out-pointer.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: Fmi2Component, s: Fmi2FmuState, size: *mut usize) -> Fmi2Status {
    with_instance::<M>(c, "fmi2SerializedFMUstateSize", MASK_STATE_OPS, |i| {
        let Some(saved) = owned_state(i, "fmi2SerializedFMUstateSize", s) else { return Status::Error };
        if size.is_null() {
            i.log.status(Status::Error, "fmi2SerializedFMUstateSize: size is NULL");
            return Status::Error;
        }
        unsafe { *size = saved.bytes.len() };
        Status::Ok
    })
}

/// # Safety
/// `out` must hold `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(c: Fmi2Component, s: Fmi2FmuState, out: *mut Fmi2Byte, size: usize) -> Fmi2Status {
    with_instance::<M>(c, "fmi2SerializeFMUstate", MASK_STATE_OPS, |i| {
        let Some(saved) = owned_state(i, "fmi2SerializeFMUstate", s) else { return Status::Error };
        if size != saved.bytes.len() {
            i.log.status(Status::Error, &format!("fmi2SerializeFMUstate: buffer of {size} bytes, the state needs exactly {}", saved.bytes.len()));
            return Status::Error;
        }
        let Ok(buf) = (unsafe { slice_out(out as *mut u8, size) }) else {
            i.log.status(Status::Error, "fmi2SerializeFMUstate: serializedState is NULL");
            return Status::Error;
        };
        buf.copy_from_slice(&saved.bytes);
        Status::Ok
    })
}

/// # Safety
/// `bytes` must hold `size` bytes; `state` must be a valid out-pointer.
pub unsafe fn deserialize_fmu_state<M: Model>(c: Fmi2Component, bytes: *const Fmi2Byte, size: usize, state: *mut Fmi2FmuState) -> Fmi2Status {
    with_instance::<M>(c, "fmi2DeSerializeFMUstate", MASK_STATE_OPS, |i| {
        let Ok(data) = (unsafe { slice_arg(bytes as *const u8, size) }) else {
            i.log.status(Status::Error, "fmi2DeSerializeFMUstate: serializedState is NULL");
            return Status::Error;
        };
        if state.is_null() {
            i.log.status(Status::Error, "fmi2DeSerializeFMUstate: FMUstate is NULL");
            return Status::Error;
        }
        // Validate the bytes completely (including the model part) on a scratch instance copy,
        // so that a bad state is refused here and not only at SetFMUstate.
        if let Err(e) = validate_state(i, data) {
            i.log.status(Status::Error, &format!("fmi2DeSerializeFMUstate: {e}"));
            return Status::Error;
        }
        let existing = unsafe { *state };
        if !existing.is_null() && i.saved_states.contains(&(existing as usize)) {
            unsafe { (*(existing as *mut SavedState)).bytes = data.to_vec() };
        } else {
            let p = Box::into_raw(Box::new(SavedState { bytes: data.to_vec() }));
            i.saved_states.insert(p as usize);
            unsafe { *state = p as Fmi2FmuState };
        }
        Status::Ok
    })
}

fn validate_state<M: Model>(i: &Instance<M>, data: &[u8]) -> Result<(), StateError> {
    let mut scratch = Instance::<M> {
        described: i.described,
        log: Logger::silent(&i.described.description.categories),
        ctx: i.ctx.clone(),
        state: i.state,
        model: M::instantiate(&i.ctx, &i.described.vars, &i.log).map_err(StateError)?,
        store: i.store.clone(),
        start_time: i.start_time,
        stop_time: i.stop_time,
        time: i.time,
        last_successful_time: i.last_successful_time,
        dirty: i.dirty,
        string_out: Vec::new(),
        saved_states: HashSet::new(),
    };
    scratch.restore(data)
}

/// # Safety
/// Array arguments as in FMI 2.0.
pub unsafe fn get_directional_derivative<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2GetDirectionalDerivative", MASK_DIR_DERIV, |i| {
        i.log.status(Status::Error, "fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative=false)");
        Status::Error
    })
}

pub fn set_real_input_derivatives<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2SetRealInputDerivatives", MASK_SET_INPUT_DERIV, |i| {
        i.log.status(Status::Error, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)");
        Status::Error
    })
}

pub fn get_real_output_derivatives<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2GetRealOutputDerivatives", MASK_GET_OUTPUT_DERIV, |i| {
        i.log.status(Status::Error, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)");
        Status::Error
    })
}

pub fn do_step<M: Model>(c: Fmi2Component, tc: f64, h: f64, _no_set_prior: Fmi2Boolean) -> Fmi2Status {
    with_instance::<M>(c, "fmi2DoStep", MASK_DO_STEP, |i| {
        if !(h > 0.0 && h.is_finite()) {
            i.log.status(Status::Error, &format!("fmi2DoStep: communicationStepSize must be > 0 and finite, got {h}"));
            return Status::Error;
        }
        if !tc.is_finite() || !time_close(tc, i.time) {
            i.log.status(Status::Error, &format!("fmi2DoStep: expected currentCommunicationPoint = {}, got {tc}", i.time));
            return Status::Error;
        }
        if let Some(stop) = i.stop_time
            && tc + h > stop
            && !time_close(tc + h, stop)
        {
            i.log.status(Status::Error, &format!("fmi2DoStep: a step to {} would pass stopTime = {stop}", tc + h));
            return Status::Error;
        }
        if i.dirty {
            i.model.calculate_values(&mut i.store, &i.log);
            i.dirty = false;
        }
        let r = i.model.do_step(&mut i.store, tc, h, &i.log);
        let r = match (r, i.outputs_finite()) {
            (StepResult::Ok | StepResult::Warning(_), Err(e)) => {
                StepResult::Discard { message: format!("{e} during the step from t = {tc}"), last_successful_time: tc }
            }
            (r, _) => r,
        };
        match r {
            StepResult::Ok | StepResult::Warning(_) => {
                i.time = tc + h;
                i.last_successful_time = i.time;
                if let StepResult::Warning(m) = r {
                    i.log.status(Status::Warning, &format!("fmi2DoStep: {m}"));
                    return Status::Warning;
                }
                Status::Ok
            }
            StepResult::Discard { message, last_successful_time } => {
                i.last_successful_time = last_successful_time;
                i.state = STEP_FAILED;
                i.log.status(Status::Discard, &format!("fmi2DoStep: {message}"));
                Status::Discard
            }
            StepResult::Error(m) => {
                i.log.status(Status::Error, &format!("fmi2DoStep: {m}"));
                Status::Error
            }
        }
    })
}

pub fn cancel_step<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with_instance::<M>(c, "fmi2CancelStep", MASK_CANCEL_STEP, |i| {
        i.log.status(Status::Error, "fmi2CancelStep: no asynchronous step to cancel");
        Status::Error
    })
}

fn status_kind_name(s: c_int) -> &'static str {
    match s {
        FMI2_DO_STEP_STATUS => "fmi2DoStepStatus",
        FMI2_PENDING_STATUS => "fmi2PendingStatus",
        FMI2_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime",
        FMI2_TERMINATED => "fmi2Terminated",
        _ => "an unknown fmi2StatusKind",
    }
}

macro_rules! status_getter {
    ($name:ident, $fname:literal, $ctype:ty, |$i:ident, $kind:ident| $answer:expr) => {
        /// # Safety
        /// `value` must be a valid out-pointer.
        pub unsafe fn $name<M: Model>(c: Fmi2Component, $kind: c_int, value: *mut $ctype) -> Fmi2Status {
            with_instance::<M>(c, $fname, MASK_GET_STATUS, |$i| {
                if value.is_null() {
                    $i.log.status(Status::Error, concat!($fname, ": value is NULL"));
                    return Status::Error;
                }
                let answer: Option<$ctype> = $answer;
                match answer {
                    Some(v) => {
                        unsafe { *value = v };
                        Status::Ok
                    }
                    None => {
                        $i.log.status(Status::Discard, &format!("{}: {} is not available from this function", $fname, status_kind_name($kind)));
                        Status::Discard
                    }
                }
            })
        }
    };
}

status_getter!(get_status, "fmi2GetStatus", Fmi2Status, |i, kind| {
    let _ = (&i, kind);
    None
});
status_getter!(get_real_status, "fmi2GetRealStatus", f64, |i, kind| (kind == FMI2_LAST_SUCCESSFUL_TIME).then_some(i.last_successful_time));
status_getter!(get_integer_status, "fmi2GetIntegerStatus", Fmi2Integer, |i, kind| {
    let _ = (&i, kind);
    None
});
status_getter!(get_boolean_status, "fmi2GetBooleanStatus", Fmi2Boolean, |i, kind| {
    (kind == FMI2_TERMINATED).then(|| (i.model.terminated() || i.state == STEP_FAILED) as Fmi2Boolean)
});
status_getter!(get_string_status, "fmi2GetStringStatus", Fmi2String, |i, kind| {
    let _ = (&i, kind);
    None
});

//! `export_fmi2!(Model)`: the 34 `fmi2*` C symbols of a CS FMU, generated in the cdylib that
//! invokes it and nowhere else (so no binary links them twice). Each is one call into
//! [`crate::adapter::abi`].

#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = {
            use std::ffi::{c_char, c_int, c_void};
            use $crate::adapter::abi;
            use $crate::adapter::ffi::*;
            type M = $model;

            static DESCRIBED: std::sync::OnceLock<Result<$crate::adapter::Described<M>, String>> =
                std::sync::OnceLock::new();
            fn described() -> Result<&'static $crate::adapter::Described<M>, &'static str> {
                match DESCRIBED.get_or_init($crate::adapter::describe::<M>) {
                    Ok(d) => Ok(d),
                    Err(e) => Err(e.as_str()),
                }
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                abi::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                abi::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Fmi2Component, on: Fmi2Boolean, n: usize, cats: *const Fmi2String,
            ) -> Fmi2Status {
                unsafe { abi::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: Fmi2String, fmu_type: c_int, guid: Fmi2String, resources: Fmi2String,
                functions: *const Fmi2CallbackFunctions, visible: Fmi2Boolean, logging_on: Fmi2Boolean,
            ) -> Fmi2Component {
                unsafe { abi::instantiate::<M>(described, name, fmu_type, guid, resources, functions, visible, logging_on) }
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
                abi::free_instance::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2SetupExperiment(
                c: Fmi2Component, tol_defined: Fmi2Boolean, tol: Fmi2Real, start: Fmi2Real,
                stop_defined: Fmi2Boolean, stop: Fmi2Real,
            ) -> Fmi2Status {
                abi::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
                abi::enter_initialization_mode::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
                abi::exit_initialization_mode::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
                abi::terminate::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
                abi::reset::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2Real,
            ) -> Fmi2Status {
                unsafe { abi::get_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                unsafe { abi::get_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe { abi::get_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2String,
            ) -> Fmi2Status {
                unsafe { abi::get_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2Real,
            ) -> Fmi2Status {
                unsafe { abi::set_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2Integer,
            ) -> Fmi2Status {
                unsafe { abi::set_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2Boolean,
            ) -> Fmi2Status {
                unsafe { abi::set_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2String,
            ) -> Fmi2Status {
                unsafe { abi::set_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status {
                unsafe { abi::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2SetFMUstate(c: Fmi2Component, s: Fmi2FmuState) -> Fmi2Status {
                abi::set_fmu_state::<M>(c, s)
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status {
                unsafe { abi::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Fmi2Component, s: Fmi2FmuState, size: *mut usize,
            ) -> Fmi2Status {
                unsafe { abi::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Fmi2Component, s: Fmi2FmuState, out: *mut Fmi2Byte, size: usize,
            ) -> Fmi2Status {
                unsafe { abi::serialize_fmu_state::<M>(c, s, out, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Fmi2Component, bytes: *const Fmi2Byte, size: usize, s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                unsafe { abi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Fmi2Component, _u: *const Fmi2ValueReference, _nu: usize, _k: *const Fmi2ValueReference,
                _nk: usize, _dk: *const Fmi2Real, _du: *mut Fmi2Real,
            ) -> Fmi2Status {
                unsafe { abi::get_directional_derivative::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2SetRealInputDerivatives(
                c: Fmi2Component, _vr: *const Fmi2ValueReference, _n: usize, _o: *const Fmi2Integer,
                _v: *const Fmi2Real,
            ) -> Fmi2Status {
                abi::set_real_input_derivatives::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetRealOutputDerivatives(
                c: Fmi2Component, _vr: *const Fmi2ValueReference, _n: usize, _o: *const Fmi2Integer,
                _v: *mut Fmi2Real,
            ) -> Fmi2Status {
                abi::get_real_output_derivatives::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2DoStep(
                c: Fmi2Component, t: Fmi2Real, h: Fmi2Real, no_prior: Fmi2Boolean,
            ) -> Fmi2Status {
                abi::do_step::<M>(c, t, h, no_prior)
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
                abi::cancel_step::<M>(c)
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(c: Fmi2Component, k: c_int, v: *mut Fmi2Status) -> Fmi2Status {
                unsafe { abi::get_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: Fmi2Component, k: c_int, v: *mut Fmi2Real) -> Fmi2Status {
                unsafe { abi::get_real_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Fmi2Component, k: c_int, v: *mut Fmi2Integer) -> Fmi2Status {
                unsafe { abi::get_integer_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Fmi2Component, k: c_int, v: *mut Fmi2Boolean) -> Fmi2Status {
                unsafe { abi::get_boolean_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: Fmi2Component, k: c_int, v: *mut Fmi2String) -> Fmi2Status {
                unsafe { abi::get_string_status::<M>(c, k, v) }
            }
            // Silence unused-import warnings when a platform lacks some use.
            #[allow(dead_code)]
            fn _anchor() -> *const c_void {
                described as *const c_void
            }
        };
    };
}

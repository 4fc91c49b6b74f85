//! What the FMI 2.0 harness (`common/mod.rs`) and the FMI 3.0 one
//! (`fmu/fmi3-controller/tests/common/mod.rs`, which includes this file) do alike through the
//! C ABI: find a variable's value reference (both FMUs have the controller's table), read the
//! C strings the FMU passes its logger, and take an FMU state out of an instance as bytes and
//! back. The two standards' state functions differ only in their names
//! and in the type of a byte (`fmi2Byte` is `char`, `fmi3Byte` `uint8_t`); an instance, an FMU
//! state and a status are a `void *`, a `void *` and an `int` in both.

use std::ffi::{CStr, c_char, c_int, c_void};
use std::ptr;

/// The value reference of a variable of the controller by name.
pub fn vr(name: &str) -> u32 {
    fopid_fmu::variables::by_name(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// A C string a callback got, `<NULL>` for NULL.
pub fn text(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings valid for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The FMU-state functions of one standard, with bytes of type `B`.
pub struct StateFunctions<B> {
    /// `fmi{2,3}GetFMUstate`.
    pub get: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int,
    /// `fmi{2,3}SetFMUstate`.
    pub set: unsafe extern "C" fn(*mut c_void, *mut c_void) -> c_int,
    /// `fmi{2,3}FreeFMUstate`.
    pub free: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int,
    /// `fmi{2,3}SerializedFMUstateSize`.
    pub size: unsafe extern "C" fn(*mut c_void, *mut c_void, *mut usize) -> c_int,
    /// `fmi{2,3}SerializeFMUstate`.
    pub serialize: unsafe extern "C" fn(*mut c_void, *mut c_void, *mut B, usize) -> c_int,
    /// `fmi2DeSerializeFMUstate` / `fmi3DeserializeFMUState`.
    pub deserialize: unsafe extern "C" fn(*mut c_void, *const B, usize, *mut *mut c_void) -> c_int,
}

impl<B> StateFunctions<B> {
    /// Get, size, serialize and free a state of the live instance `c`; panics unless every
    /// call returns OK (status 0) and the free sets the state to NULL.
    pub fn serialize(&self, c: *mut c_void) -> Vec<u8> {
        let mut state: *mut c_void = ptr::null_mut();
        let mut size = 0usize;
        // SAFETY: a live instance (caller's contract) and valid out-pointers; the buffer has
        // `size` bytes.
        unsafe {
            assert_eq!((self.get)(c, &mut state), 0);
            assert_eq!((self.size)(c, state, &mut size), 0);
            let mut bytes = vec![0u8; size];
            assert_eq!(
                (self.serialize)(c, state, bytes.as_mut_ptr().cast(), size),
                0
            );
            assert_eq!((self.free)(c, &mut state), 0);
            assert!(state.is_null());
            bytes
        }
    }

    /// Deserialize `bytes` into a new state of the live instance `c`, set and free it; the
    /// first failing status (0 if none).
    pub fn restore(&self, c: *mut c_void, bytes: &[u8]) -> c_int {
        let mut state: *mut c_void = ptr::null_mut();
        // SAFETY: a live instance (caller's contract), a buffer of `bytes.len()` bytes, a valid
        // out-pointer.
        unsafe {
            let s = (self.deserialize)(c, bytes.as_ptr().cast(), bytes.len(), &mut state);
            if s != 0 {
                return s;
            }
            let s = (self.set)(c, state);
            let f = (self.free)(c, &mut state);
            if s != 0 { s } else { f }
        }
    }
}

/// What `Instance` does alike in both harnesses: `new` (an instantiation with the default
/// arguments that must succeed; `$instantiate` names the call in the panic message),
/// `errors` (the messages logged with status `$error` or worse), `serialize` and `restore`
/// (through [`StateFunctions`]) and the `Drop` that frees the instance. For a harness whose
/// `Instance` has the instance pointer `c`, `instantiate(InstantiateArgs)` and `records()`,
/// and whose `api()` names the state functions and `free_instance` alike in both standards;
/// `$status` and `$byte` are the standard's status and byte types.
macro_rules! instance_methods {
    (status: $status:ty, byte: $byte:ty, error: $error:expr, instantiate: $instantiate:literal) => {
        impl Instance {
            /// A valid instance (panics if the instantiation fails).
            pub fn new(name: &str) -> Instance {
                let inst = Instance::instantiate(InstantiateArgs::new(name));
                assert!(
                    !inst.c.is_null(),
                    concat!($instantiate, " failed: {:?}"),
                    inst.records()
                );
                inst
            }

            /// Messages logged with status Error or worse.
            pub fn errors(&self) -> Vec<String> {
                self.records()
                    .into_iter()
                    .filter(|r| r.status >= $error)
                    .map(|r| r.message)
                    .collect()
            }

            /// Get, size, serialize and free an FMU state of the instance; panics unless each
            /// call returns OK.
            pub fn serialize(&self) -> Vec<u8> {
                self.state_functions().serialize(self.c)
            }

            /// Deserialize `bytes` into an FMU state, set it and free it; the first failing
            /// status.
            pub fn restore(&self, bytes: &[u8]) -> $status {
                self.state_functions().restore(self.c, bytes)
            }

            fn state_functions(&self) -> c_abi::StateFunctions<$byte> {
                let api = api();
                c_abi::StateFunctions {
                    get: api.get_fmu_state,
                    set: api.set_fmu_state,
                    free: api.free_fmu_state,
                    size: api.serialized_fmu_state_size,
                    serialize: api.serialize_fmu_state,
                    deserialize: api.deserialize_fmu_state,
                }
            }
        }

        impl Drop for Instance {
            fn drop(&mut self) {
                if !self.c.is_null() {
                    // SAFETY: a live instance, freed once.
                    unsafe { (api().free_instance)(self.c) };
                    self.c = std::ptr::null_mut();
                }
            }
        }
    };
}

//! The C ABI: thin `extern "C"` shims over [`crate::instance::Instance`], FMI 2.0 in `fmi2`
//! and FMI 3.0 in `fmi3`, and the pointer helpers they share here. The only module with
//! `unsafe`. Every entry point checks its pointers, catches panics (none crosses the boundary)
//! and turns every failure into an error status with a log line.

#![allow(non_snake_case, non_camel_case_types)]

mod fmi2;
mod fmi3;

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::any::AnyModel;
use crate::instance::{Instance, Snapshot, Status};

pub(crate) type Inst = Instance<AnyModel>;
pub(crate) type Snap = Snapshot<AnyModel>;

/// Copy a C string (None for NULL or invalid UTF-8).
pub(crate) fn c_str(p: *const c_char) -> Option<String> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null; the FMI standard requires string arguments to be NUL-terminated.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .ok()
        .map(str::to_string)
}

/// Run `f` on the instance behind `c`, catching panics. NULL gives fmi2Error.
pub(crate) fn with_instance(
    c: *mut c_void,
    func: &str,
    f: impl FnOnce(&mut Inst) -> Status,
) -> c_int {
    if c.is_null() {
        return Status::Error as c_int;
    }
    // SAFETY: non-null instance pointers are ones fmi2Instantiate or fmi3InstantiateCoSimulation returned (Box<Inst>::into_raw)
    // and not yet freed; the standard forbids concurrent calls on one instance.
    let inst = unsafe { &mut *(c as *mut Inst) };
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => {
            inst.log_call(func, s);
            s as c_int
        }
        Err(_) => {
            let _ = catch_unwind(AssertUnwindSafe(|| inst.poison(func)));
            Status::Error as c_int
        }
    }
}

/// A slice from a pointer and length; empty for n = 0, None for NULL with n > 0.
pub(crate) fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null, and the caller passes n elements as the standard requires.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

pub(crate) fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null, and the caller provides room for n elements as the standard requires.
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Put `snap` into the host's FMU-state slot: a new allocation if the slot is NULL, else
/// overwrite the snapshot it already holds (the standard lets a host pass one back for reuse).
/// The caller has checked that `state` is non-null.
pub(crate) fn store_snapshot(state: *mut *mut c_void, snap: Snap) {
    // SAFETY: `state` is non-null (checked by the caller) and points at the host's slot; a
    // non-null value in it is a snapshot this library allocated and has not freed.
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(snap)) as *mut c_void;
        } else {
            *((*state) as *mut Snap) = snap;
        }
    }
}

/// The FMU-state calls of both FMI versions, on the instance `with_instance` found; `func` is
/// the entry point's name for the log lines.
pub(crate) mod state {
    use std::ffi::c_void;

    use super::{slice, slice_mut, store_snapshot, Inst, Snap};
    use crate::instance::Status;

    /// fmi2GetFMUstate / fmi3GetFMUState.
    pub(crate) fn get(i: &mut Inst, func: &str, state: *mut *mut c_void) -> Status {
        if state.is_null() {
            return i.error(&format!("{func}: NULL state pointer"));
        }
        match i.snapshot() {
            Ok(snap) => {
                store_snapshot(state, snap);
                Status::Ok
            }
            Err(s) => s,
        }
    }

    /// fmi2SetFMUstate / fmi3SetFMUState.
    pub(crate) fn set(i: &mut Inst, func: &str, state: *mut c_void) -> Status {
        if state.is_null() {
            return i.error(&format!("{func}: NULL state"));
        }
        // SAFETY: non-null FMU states are snapshots this library allocated and has not freed.
        let snap = unsafe { &*(state as *const Snap) };
        i.restore(snap)
    }

    /// fmi2FreeFMUstate / fmi3FreeFMUState.
    pub(crate) fn free(i: &mut Inst, func: &str, state: *mut *mut c_void) -> Status {
        if state.is_null() {
            return i.error(&format!("{func}: NULL state pointer"));
        }
        // SAFETY: `state` is non-null; its value is NULL or a snapshot we allocated, freed once.
        unsafe {
            if !(*state).is_null() {
                drop(Box::from_raw((*state) as *mut Snap));
                *state = std::ptr::null_mut();
            }
        }
        Status::Ok
    }

    /// fmi2SerializedFMUstateSize / fmi3SerializedFMUStateSize.
    pub(crate) fn size(i: &mut Inst, func: &str, state: *mut c_void, size: *mut usize) -> Status {
        if state.is_null() || size.is_null() {
            return i.error(&format!("{func}: NULL argument"));
        }
        // SAFETY: non-null FMU states are our snapshots; `size` is a valid out-pointer (non-null).
        unsafe { *size = Inst::serialize(&*(state as *const Snap)).len() };
        Status::Ok
    }

    /// fmi2SerializeFMUstate / fmi3SerializeFMUState.
    pub(crate) fn serialize(
        i: &mut Inst,
        func: &str,
        state: *mut c_void,
        bytes: *mut u8,
        size: usize,
    ) -> Status {
        if state.is_null() {
            return i.error(&format!("{func}: NULL state"));
        }
        // SAFETY: non-null FMU states are our snapshots.
        let b = Inst::serialize(unsafe { &*(state as *const Snap) });
        if b.len() != size {
            return i.error(&format!(
                "{func}: buffer of {size} bytes, state needs {}",
                b.len()
            ));
        }
        let Some(out) = slice_mut(bytes, size) else {
            return i.error(&format!("{func}: NULL buffer"));
        };
        out.copy_from_slice(&b);
        Status::Ok
    }

    /// fmi2DeSerializeFMUstate / fmi3DeserializeFMUState.
    pub(crate) fn deserialize(
        i: &mut Inst,
        func: &str,
        bytes: *const u8,
        size: usize,
        state: *mut *mut c_void,
    ) -> Status {
        let (Some(b), false) = (slice(bytes, size), state.is_null()) else {
            return i.error(&format!("{func}: NULL argument"));
        };
        match i.deserialize(b) {
            Ok(snap) => {
                store_snapshot(state, snap);
                Status::Ok
            }
            Err(s) => s,
        }
    }
}

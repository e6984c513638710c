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
/// A non-null slot that holds no live state of `i` is an error, and nothing is written.
/// The caller has checked that `state` is non-null.
pub(crate) fn store_snapshot(
    i: &mut Inst,
    func: &str,
    state: *mut *mut c_void,
    snap: Snap,
) -> Status {
    // SAFETY: `state` is non-null (checked by the caller) and points at the host's slot, which
    // the standard makes the host provide.
    let held = unsafe { *state };
    if held.is_null() {
        let p = Box::into_raw(Box::new(snap));
        i.track_state(p as usize);
        // SAFETY: as above; the slot is the host's to receive the new state.
        unsafe { *state = p as *mut c_void };
        return Status::Ok;
    }
    if !i.owns_state(held as usize) {
        return i.error(&format!(
            "{func}: the FMU state slot holds {held:p}, which is not a live FMU state of this instance: pass a slot set to NULL for a new state, or one this instance filled and has not freed"
        ));
    }
    // SAFETY: `held` is a live snapshot of this instance (looked up just above).
    unsafe { *(held as *mut Snap) = snap };
    Status::Ok
}

/// fmi2FreeInstance / fmi3FreeInstance on a non-null `c`: the instance and the FMU states it
/// still holds.
pub(crate) fn free_instance(c: *mut c_void) {
    let _ = catch_unwind(|| {
        // SAFETY: a non-null instance pointer came from fmi2Instantiate or
        // fmi3InstantiateCoSimulation (Box<Inst>::into_raw) and is freed once (standard).
        let mut inst = unsafe { Box::from_raw(c as *mut Inst) };
        free_states(&mut inst);
    });
}

/// Free the FMU states `i` still holds (with the instance itself, as the standard's
/// fmi2FreeInstance / fmi3FreeInstance free every allocation).
fn free_states(i: &mut Inst) {
    for addr in i.take_states() {
        // SAFETY: every tracked address is a `Box<Snap>` this library allocated and has not
        // freed (a free untracks it first).
        drop(unsafe { Box::from_raw(addr as *mut Snap) });
    }
}

/// The FMU-state calls of both FMI versions, on the instance `with_instance` found; `func` is
/// the entry point's name for the log lines. Every state the host passes is looked up in the
/// instance's live states before it is read.
pub(crate) mod state {
    use std::ffi::c_void;

    use super::{slice, slice_mut, store_snapshot, Inst, Snap};
    use crate::instance::Status;

    /// The live snapshot at `state`, or the error status naming `func`.
    fn live<'a>(i: &mut Inst, func: &str, state: *mut c_void) -> Result<&'a Snap, Status> {
        if state.is_null() {
            return Err(i.error(&format!("{func}: NULL state")));
        }
        if !i.owns_state(state as usize) {
            return Err(i.error(&format!(
                "{func}: {state:p} is not a live FMU state of this instance (freed, of another instance, or not an FMU state)"
            )));
        }
        // SAFETY: a live state of this instance: a `Box<Snap>` it allocated and has not freed.
        Ok(unsafe { &*(state as *const Snap) })
    }

    /// fmi2GetFMUstate / fmi3GetFMUState.
    pub(crate) fn get(i: &mut Inst, func: &str, state: *mut *mut c_void) -> Status {
        if state.is_null() {
            return i.error(&format!("{func}: NULL state pointer"));
        }
        match i.snapshot() {
            Ok(snap) => store_snapshot(i, func, state, snap),
            Err(s) => s,
        }
    }

    /// fmi2SetFMUstate / fmi3SetFMUState.
    pub(crate) fn set(i: &mut Inst, func: &str, state: *mut c_void) -> Status {
        match live(i, func, state) {
            Ok(snap) => i.restore(snap),
            Err(s) => s,
        }
    }

    /// fmi2FreeFMUstate / fmi3FreeFMUState: `state` is the address of the host's slot.
    pub(crate) fn free(i: &mut Inst, func: &str, state: *mut *mut c_void) -> Status {
        if state.is_null() {
            return i.error(&format!("{func}: NULL state pointer"));
        }
        // A host that passes the state itself instead of its slot's address (fmusim at
        // c8d4e6d does) would make us read the snapshot's first bytes as a pointer.
        if i.owns_state(state as usize) {
            return i.error(&format!(
                "{func}: was given the FMU state {state:p} itself, not the address of a variable holding it; nothing freed"
            ));
        }
        // SAFETY: `state` is non-null and points at the host's slot (standard).
        let held = unsafe { *state };
        if held.is_null() {
            return Status::Ok;
        }
        if !i.untrack_state(held as usize) {
            return i.error(&format!(
                "{func}: {held:p} is not a live FMU state of this instance (freed already, of another instance, or not an FMU state); nothing freed"
            ));
        }
        // SAFETY: `held` was a live state of this instance, untracked just above, so it is
        // freed once; the slot is the host's.
        unsafe {
            drop(Box::from_raw(held as *mut Snap));
            *state = std::ptr::null_mut();
        }
        Status::Ok
    }

    /// fmi2SerializedFMUstateSize / fmi3SerializedFMUStateSize.
    pub(crate) fn size(i: &mut Inst, func: &str, state: *mut c_void, size: *mut usize) -> Status {
        if size.is_null() {
            return i.error(&format!("{func}: NULL size pointer"));
        }
        let n = match live(i, func, state) {
            Ok(snap) => Inst::serialize(snap).len(),
            Err(s) => return s,
        };
        // SAFETY: `size` is non-null and the host's out-pointer (standard).
        unsafe { *size = n };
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
        let b = match live(i, func, state) {
            Ok(snap) => Inst::serialize(snap),
            Err(s) => return s,
        };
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
            Ok(snap) => store_snapshot(i, func, state, snap),
            Err(s) => s,
        }
    }
}

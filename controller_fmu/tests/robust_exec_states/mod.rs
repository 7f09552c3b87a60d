//! The fuzzer's FMU-state calls, the calls this FMU declares it does not provide, and the
//! status family, checked against the model (see robust_exec).
use crate::robust_actions::{Handle, Op, Target};
use crate::robust_exec::{bytes_of_blob, resolve, target_pointer, Shared, Slot};
use crate::robust_model::{Call, Expect, Model, Snap};
use controller_fmu::fmi2;
use fmi::*;
use std::ptr::{null, null_mut};

impl Slot {
    fn done(&mut self, call: Call, status: fmi2Status, expect: Expect, shared: &mut Shared) {
        let log = self.host.log();
        let events = self.model.debug_logging && self.model.events;
        crate::robust_exec::check(call.name(), status, expect, &log, events, &mut shared.stats);
    }
}

/// How fmi2GetFMUstate / fmi2DeSerializeFMUstate must treat `*FMUstate` = `held`: a new
/// state (NULL), the instance's own state overwritten in place, or a refusal.
fn placement(model: &Model, target: Target, held: fmi2FMUstate) -> Result<Option<usize>, ()> {
    match target {
        Target::NullPointer => Err(()),
        Target::Holding(_) if held.is_null() => Ok(None),
        Target::Holding(_) if model.live(held as usize).is_some() => Ok(Some(held as usize)),
        Target::Holding(_) => Err(()),
    }
}

/// After a call that should have stored `snap` in `*FMUstate`: the pointer is a new state
/// (not one already live) or the one overwritten, and the model records it.
fn stored(slot: &mut Slot, placed: Option<usize>, var: fmi2FMUstate, snap: Snap) {
    let address = var as usize;
    match placed {
        Some(existing) => assert_eq!(address, existing, "overwritten in place"),
        None => {
            assert!(!var.is_null(), "a new FMU state must not be NULL");
            assert!(
                slot.model.live(address).is_none(),
                "a new state reuses a live one"
            );
        }
    }
    slot.model.store(address, snap);
}

fn handle_of(t: Target) -> Handle {
    match t {
        Target::NullPointer => Handle::Null,
        Target::Holding(h) => h,
    }
}

pub fn exec_states(slot: &mut Slot, other: &Model, op: &Op, shared: &mut Shared) {
    let c = slot.host.c;
    match op {
        Op::GetState(target) => {
            let held = resolve(handle_of(*target), &slot.model, other, shared);
            let mut var = held;
            let p = target_pointer(*target, &mut var, held);
            // SAFETY: a live instance; NULL or a pointer to a local fmi2FMUstate.
            let status = unsafe { fmi2::fmi2GetFMUstate(c, p) };
            let placed = placement(&slot.model, *target, held);
            let expect = match (slot.model.gate(Call::GetState), placed) {
                (Err(e), _) => e,
                (Ok(()), Err(())) => Expect::Refused,
                (Ok(()), Ok(_)) => Expect::Ok,
            };
            slot.done(Call::GetState, status, expect, shared);
            match (expect, placed) {
                (Expect::Ok, Ok(placed)) => {
                    let snap = slot.model.s.clone();
                    stored(slot, placed, var, snap);
                }
                _ => assert_eq!(var, held, "a refused fmi2GetFMUstate changed *FMUstate"),
            }
        }
        Op::SetState(h) => {
            let state = resolve(*h, &slot.model, other, shared);
            // SAFETY: a live instance; the FMU looks the state up before using it.
            let status = unsafe { fmi2::fmi2SetFMUstate(c, state) };
            let snap = slot.model.live(state as usize).cloned();
            let expect = match (slot.model.gate(Call::SetState), &snap) {
                (Err(e), _) => e,
                (Ok(()), None) => Expect::Refused,
                (Ok(()), Some(_)) => Expect::Ok,
            };
            if let (Expect::Ok, Some(snap)) = (expect, snap) {
                slot.model.s = snap;
                shared.stats.states_restored += 1;
            }
            slot.done(Call::SetState, status, expect, shared);
        }
        Op::FreeState(target) => {
            let held = resolve(handle_of(*target), &slot.model, other, shared);
            let mut var = held;
            let p = target_pointer(*target, &mut var, held);
            // SAFETY: a live instance; NULL or a pointer to a local fmi2FMUstate.
            let status = unsafe { fmi2::fmi2FreeFMUstate(c, p) };
            let own = slot.model.live(held as usize).is_some();
            let expect = match target {
                Target::NullPointer => Expect::Refused,
                Target::Holding(_) if held.is_null() || own => Expect::Ok,
                Target::Holding(_) => Expect::Refused,
            };
            slot.done(Call::FreeState, status, expect, shared);
            if own && expect == Expect::Ok {
                assert!(var.is_null(), "fmi2FreeFMUstate must set *FMUstate to NULL");
                slot.model.free(held as usize);
                shared.stale.push(held as usize);
            } else {
                assert_eq!(var, held, "a refused fmi2FreeFMUstate changed *FMUstate");
            }
        }
        Op::StateSize(h, null_size) => {
            let state = resolve(*h, &slot.model, other, shared);
            let mut size = usize::MAX;
            let p = if *null_size {
                null_mut()
            } else {
                &mut size as *mut usize
            };
            // SAFETY: a live instance; NULL or a pointer to a local.
            let status = unsafe { fmi2::fmi2SerializedFMUstateSize(c, state, p) };
            let own = slot.model.live(state as usize).is_some();
            let expect = if own && !null_size {
                Expect::Ok
            } else {
                Expect::Refused
            };
            slot.done(Call::StateSize, status, expect, shared);
            if expect == Expect::Ok {
                assert!(size > 0 && size < 1 << 20, "serialized size {size}");
            }
        }
        Op::Serialize(h, delta, null_buffer) => {
            serialize(slot, other, *h, *delta, *null_buffer, shared)
        }
        Op::Deserialize(blob, target) => {
            let (bytes, snap) = bytes_of_blob(blob, &shared.pool);
            let held = resolve(handle_of(*target), &slot.model, other, shared);
            let mut var = held;
            let p = target_pointer(*target, &mut var, held);
            let (data, size) = match (&bytes, blob) {
                (Some(b), _) => (b.as_ptr() as *const fmi2Byte, b.len()),
                (None, crate::robust_actions::Blob::Null(n)) => (null(), *n),
                (None, _) => unreachable!(),
            };
            // SAFETY: a live instance; NULL or `size` readable bytes; NULL or a pointer to a
            // local fmi2FMUstate.
            let status = unsafe { fmi2::fmi2DeSerializeFMUstate(c, data, size, p) };
            let placed = placement(&slot.model, *target, held);
            let expect = match (&snap, placed) {
                (Some(_), Ok(_)) => Expect::Ok,
                _ => Expect::Refused,
            };
            slot.done(Call::Deserialize, status, expect, shared);
            match (snap, placed) {
                (Some(snap), Ok(placed)) => stored(slot, placed, var, snap),
                _ => assert_eq!(
                    var, held,
                    "a refused fmi2DeSerializeFMUstate changed *FMUstate"
                ),
            }
        }
        Op::DirectionalDerivative(n) | Op::SetInputDerivatives(n) | Op::GetOutputDerivatives(n) => {
            let vrs = vec![18u32; *n];
            let orders = vec![1i32; *n];
            let mut values = vec![0.0f64; *n];
            // SAFETY: a live instance and arrays of n elements.
            let (call, status) = unsafe {
                match op {
                    Op::DirectionalDerivative(_) => (
                        Call::DirectionalDerivative,
                        fmi2::fmi2GetDirectionalDerivative(
                            c,
                            vrs.as_ptr(),
                            *n,
                            vrs.as_ptr(),
                            *n,
                            values.as_ptr(),
                            values.as_mut_ptr(),
                        ),
                    ),
                    Op::SetInputDerivatives(_) => (
                        Call::SetInputDerivatives,
                        fmi2::fmi2SetRealInputDerivatives(
                            c,
                            vrs.as_ptr(),
                            *n,
                            orders.as_ptr(),
                            values.as_ptr(),
                        ),
                    ),
                    _ => (
                        Call::GetOutputDerivatives,
                        fmi2::fmi2GetRealOutputDerivatives(
                            c,
                            vrs.as_ptr(),
                            *n,
                            orders.as_ptr(),
                            values.as_mut_ptr(),
                        ),
                    ),
                }
            };
            // Declared as not provided: fmi2Error whenever legal.
            let expect = slot.model.gate(call).err().unwrap_or(Expect::Refused);
            slot.done(call, status, expect, shared);
        }
        Op::CancelStep => {
            // SAFETY: a live instance.
            let status = unsafe { fmi2::fmi2CancelStep(c) };
            let expect = slot
                .model
                .gate(Call::CancelStep)
                .err()
                .unwrap_or(Expect::Refused);
            slot.done(Call::CancelStep, status, expect, shared);
        }
        Op::GetStatus(kind) | Op::GetIntegerStatus(kind) | Op::GetStringStatus(kind) => {
            let kind = fmi2StatusKind(*kind);
            let (mut st, mut i, mut text) = (fmi2Status(-5), -5i32, null());
            // SAFETY: a live instance, pointers to locals.
            let (call, status) = unsafe {
                match op {
                    Op::GetStatus(_) => (Call::GetStatus, fmi2::fmi2GetStatus(c, kind, &mut st)),
                    Op::GetIntegerStatus(_) => (
                        Call::GetIntegerStatus,
                        fmi2::fmi2GetIntegerStatus(c, kind, &mut i),
                    ),
                    _ => (
                        Call::GetStringStatus,
                        fmi2::fmi2GetStringStatus(c, kind, &mut text),
                    ),
                }
            };
            // Nothing asynchronous ever runs, and no Integer status exists: fmi2Error.
            let expect = slot.model.gate(call).err().unwrap_or(Expect::Refused);
            slot.done(call, status, expect, shared);
        }
        Op::GetRealStatus(kind, null_value) => {
            let mut t = -7.5f64;
            let p = if *null_value {
                null_mut()
            } else {
                &mut t as *mut f64
            };
            // SAFETY: a live instance; NULL or a pointer to a local.
            let status = unsafe { fmi2::fmi2GetRealStatus(c, fmi2StatusKind(*kind), p) };
            let expect = match slot.model.gate(Call::GetRealStatus) {
                Err(e) => e,
                Ok(()) if *null_value || *kind != fmi2StatusKind::LastSuccessfulTime.0 => {
                    Expect::Refused
                }
                Ok(()) => Expect::Ok,
            };
            slot.done(Call::GetRealStatus, status, expect, shared);
            if expect == Expect::Ok {
                assert_eq!(
                    t.to_bits(),
                    slot.model.s.time.to_bits(),
                    "fmi2LastSuccessfulTime"
                );
            }
        }
        Op::GetBooleanStatus(kind, null_value) => {
            let mut b = -7;
            let p = if *null_value {
                null_mut()
            } else {
                &mut b as *mut fmi2Boolean
            };
            // SAFETY: a live instance; NULL or a pointer to a local.
            let status = unsafe { fmi2::fmi2GetBooleanStatus(c, fmi2StatusKind(*kind), p) };
            let expect = match slot.model.gate(Call::GetBooleanStatus) {
                Err(e) => e,
                Ok(()) if *null_value || *kind != fmi2StatusKind::Terminated.0 => Expect::Refused,
                Ok(()) => Expect::Ok,
            };
            slot.done(Call::GetBooleanStatus, status, expect, shared);
            if expect == Expect::Ok {
                assert_eq!(b, fmi2False, "fmi2Terminated: the FMU never asks to stop");
            }
        }
        _ => unreachable!("handled in robust_exec: {op:?}"),
    }
}

/// fmi2SerializeFMUstate with the size the FMU reported plus `delta`, into a buffer of that
/// size (or NULL). The bytes of a successful call join the pool with the state they hold.
fn serialize(
    slot: &mut Slot,
    other: &Model,
    h: Handle,
    delta: i64,
    null_buffer: bool,
    shared: &mut Shared,
) {
    let c = slot.host.c;
    let state = resolve(h, &slot.model, other, shared);
    let snap = slot.model.live(state as usize).cloned();
    let true_size = if snap.is_some() {
        let mut size = 0usize;
        // SAFETY: a live instance, one of its states, a pointer to a local.
        let status = unsafe { fmi2::fmi2SerializedFMUstateSize(c, state, &mut size) };
        slot.done(Call::StateSize, status, Expect::Ok, shared);
        size
    } else {
        64
    };
    let size = (true_size as i64 + delta).max(0) as usize;
    let mut buffer = vec![0u8; size];
    let p = if null_buffer {
        null_mut()
    } else {
        buffer.as_mut_ptr() as *mut fmi2Byte
    };
    // SAFETY: a live instance; NULL or a buffer of `size` bytes.
    let status = unsafe { fmi2::fmi2SerializeFMUstate(c, state, p, size) };
    let ok = snap.is_some() && size == true_size && !null_buffer;
    let expect = if ok { Expect::Ok } else { Expect::Refused };
    slot.done(Call::Serialize, status, expect, shared);
    if let (true, Some(snap)) = (ok, snap) {
        shared.pool.push((buffer, snap));
    }
}

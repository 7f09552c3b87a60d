//! FMU states (fmi2GetFMUstate and friends): an FMU state is its serialized form, so getting,
//! serializing and deserializing are one format.
//!
//! Bytes, little-endian, format version 1:
//! ```text
//! the model's STATE_MAGIC (8 bytes) | version u32 | GUID: u32 length + UTF-8
//! machine state u8 | start time f64 | current communication point f64 | terminated u8
//! the model's bytes: u64 length + Model::save
//! SHA-256 of everything before
//! ```
//! Reading checks the checksum, the magic, the version, the GUID (a state of another table is
//! refused), the machine state code and the times, and has the model read its part into a
//! fresh model, so garbage is refused with a message instead of being restored.
use crate::bytes::Reader;
use crate::error::Error;
use crate::guard::{in_slice, out_slice};
use crate::instance::{CallResult, Instance, Version};
use crate::machine::MachineState;
use crate::model::{Failure, Model};
use fmi::fmi2Status;
use sha2::{Digest, Sha256};
use std::ffi::c_void;
use std::ptr;

const FORMAT_VERSION: u32 = 1;

/// What an `fmi2FMUstate` points to.
#[derive(Clone, Debug, Default)]
pub struct FmuState {
    /// The state's serialized form.
    pub bytes: Vec<u8>,
}

/// The instance's state as bytes, into `out` (cleared first; its allocation is reused).
pub fn save<M: Model>(inst: &Instance<M>, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(&M::STATE_MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    let guid = inst.table.guid();
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.push(inst.state.code());
    out.extend_from_slice(&inst.start_time.to_le_bytes());
    out.extend_from_slice(&inst.time.to_le_bytes());
    out.push(inst.terminated as u8);
    let at = out.len();
    out.extend_from_slice(&0u64.to_le_bytes());
    inst.model.save(out);
    let len = (out.len() - at - 8) as u64;
    out[at..at + 8].copy_from_slice(&len.to_le_bytes());
    let digest = Sha256::digest(&out[..]);
    out.extend_from_slice(&digest);
}

/// What [`read`] found besides the model.
pub struct Header {
    /// The machine state the state was taken in.
    pub state: MachineState,
    /// The start time.
    pub start_time: f64,
    /// The communication point.
    pub time: f64,
    /// Whether a discarded step had asked to terminate.
    pub terminated: bool,
}

/// Read `bytes` (written by [`save`] of an instance with this table) into a fresh model.
pub fn read<M: Model>(inst: &Instance<M>, bytes: &[u8]) -> Result<(Header, M), Error> {
    if bytes.len() < M::STATE_MAGIC.len() + 32 {
        return Err(Error::StateTooShort(bytes.len()));
    }
    let (body, digest) = bytes.split_at(bytes.len() - 32);
    if Sha256::digest(body).as_slice() != digest {
        return Err(Error::Checksum);
    }
    let mut r = Reader { bytes: body, at: 0 };
    if r.take(8)? != M::STATE_MAGIC {
        return Err(Error::BadMagic(M::IDENTIFIER));
    }
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(Error::FormatVersion {
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let guid_len = r.u32()? as usize;
    let guid = String::from_utf8_lossy(r.take(guid_len)?).into_owned();
    if guid != inst.table.guid() {
        return Err(Error::ForeignState {
            state: guid,
            instance: inst.table.guid().to_string(),
        });
    }
    let code = r.u8()?;
    let state = MachineState::from_code(code).ok_or(Error::MachineStateCode(code))?;
    let start_time = r.finite("start time")?;
    let time = r.finite("communication point")?;
    let terminated = r.flag("terminated")?;
    let len = r.u64()? as usize;
    let model_bytes = r.take(len)?;
    if r.at != body.len() {
        return Err(Error::TrailingBytes(body.len() - r.at));
    }
    let mut model = M::new(&inst.config, &inst.table);
    model
        .restore(model_bytes, state == MachineState::StepComplete)
        .map_err(|e| Error::Model(e.to_string()))?;
    Ok((
        Header {
            state,
            start_time,
            time,
            terminated,
        },
        model,
    ))
}

/// Put a state read by [`read`] into the instance.
pub fn apply<M: Model>(inst: &mut Instance<M>, header: Header, model: M) {
    inst.state = header.state;
    inst.start_time = header.start_time;
    inst.time = header.time;
    inst.terminated = header.terminated;
    inst.model = model;
}

// ---- The FMU-state functions of both versions (the pointer is fmi2FMUstate or
// fmi3FMUState; messages name the argument and the calls in the instance's version) ----

/// The name of the FMU-state argument in the instance's version.
fn arg<M: Model>(inst: &Instance<M>) -> &'static str {
    match inst.version {
        Version::Fmi2 => "FMUstate",
        Version::Fmi3 => "FMUState",
    }
}

/// The state behind `state`, if it is one this instance handed out and has not freed.
fn own<M: Model>(inst: &Instance<M>, state: *mut c_void) -> CallResult<*mut FmuState> {
    let name = arg(inst);
    if state.is_null() {
        return Err(format!("{name} is NULL").into());
    }
    if inst.snapshots.contains(&(state as usize)) {
        Ok(state as *mut FmuState)
    } else {
        Err(format!("{name} is not an FMU state of this instance (or was freed)").into())
    }
}

/// Store bytes made by `fill` in `*target`: a new allocation when `*target` is NULL,
/// otherwise overwriting the instance's own state there (FMI 2.0, 2.1.8; FMI 3.0, 2.2.6.4).
///
/// # Safety
/// `target` is non-null and points to a writable FMU-state pointer.
unsafe fn place<M: Model>(
    inst: &mut Instance<M>,
    target: *mut *mut c_void,
    fill: impl FnOnce(&Instance<M>, &mut Vec<u8>),
) -> CallResult {
    // SAFETY: `target` is valid for reads and writes by the caller's contract.
    let current = unsafe { *target };
    if current.is_null() {
        let mut state = FmuState::default();
        fill(inst, &mut state.bytes);
        let address = Box::into_raw(Box::new(state));
        inst.snapshots.insert(address as usize);
        // SAFETY: as above.
        unsafe { *target = address as *mut c_void };
    } else {
        let name = arg(inst);
        let existing = own(inst, current)
            .map_err(|_| format!("*{name} is neither NULL nor an FMU state of this instance"))?;
        // SAFETY: a live Box<FmuState> of this instance, not aliased during the call.
        fill(inst, unsafe { &mut (*existing).bytes });
    }
    Ok(fmi2Status::OK)
}

/// fmi2GetFMUstate / fmi3GetFMUState.
///
/// # Safety
/// `target` is NULL or points to the importer's writable FMU-state pointer.
pub unsafe fn get<M: Model>(inst: &mut Instance<M>, target: *mut *mut c_void) -> CallResult {
    if target.is_null() {
        return Err(format!("{} (the pointer to fill) is NULL", arg(inst)).into());
    }
    // SAFETY: non-null pointer to the importer's FMU-state pointer.
    unsafe { place(inst, target, |inst, out| save(inst, out)) }
}

/// fmi2SetFMUstate / fmi3SetFMUState.
pub fn set<M: Model>(inst: &mut Instance<M>, state: *mut c_void) -> CallResult {
    let saved = own(inst, state)?;
    // SAFETY: a live Box<FmuState> of this instance, read before the instance changes.
    let (header, model) = read(inst, unsafe { &(*saved).bytes })
        .map_err(|e| Failure::Refused(format!("FMU state refused: {e}")))?;
    apply(inst, header, model);
    Ok(fmi2Status::OK)
}

/// fmi2FreeFMUstate / fmi3FreeFMUState: `*target` NULL is a no-op.
///
/// # Safety
/// `target` is NULL or points to the importer's writable FMU-state pointer.
pub unsafe fn free<M: Model>(inst: &mut Instance<M>, target: *mut *mut c_void) -> CallResult {
    if target.is_null() {
        return Err(format!("{} (the pointer to the state) is NULL", arg(inst)).into());
    }
    // SAFETY: non-null pointer to the importer's FMU-state pointer.
    let state = unsafe { *target };
    if state.is_null() {
        return Ok(fmi2Status::OK);
    }
    let saved = own(inst, state)?;
    inst.snapshots.remove(&(state as usize));
    // SAFETY: a live Box<FmuState> of this instance, now removed from the set: freed once.
    drop(unsafe { Box::from_raw(saved) });
    // SAFETY: as above.
    unsafe { *target = ptr::null_mut() };
    Ok(fmi2Status::OK)
}

/// fmi2SerializedFMUstateSize / fmi3SerializedFMUStateSize.
///
/// # Safety
/// `size` is NULL or points to the importer's writable size_t.
pub unsafe fn size<M: Model>(
    inst: &Instance<M>,
    state: *mut c_void,
    size: *mut usize,
) -> CallResult {
    if size.is_null() {
        return Err("size is NULL".into());
    }
    let saved = own(inst, state)?;
    // SAFETY: non-null pointer to the importer's size_t; a live state of this instance.
    unsafe { *size = (*saved).bytes.len() };
    Ok(fmi2Status::OK)
}

/// fmi2SerializeFMUstate / fmi3SerializeFMUState.
///
/// # Safety
/// A non-null `buffer` holds `size` writable bytes.
pub unsafe fn serialize<M: Model>(
    inst: &Instance<M>,
    state: *mut c_void,
    buffer: *mut u8,
    size: usize,
) -> CallResult {
    let saved = own(inst, state)?;
    // SAFETY: a live state of this instance.
    let bytes = unsafe { &(*saved).bytes };
    if size != bytes.len() {
        let size_call = match inst.version {
            Version::Fmi2 => "fmi2SerializedFMUstateSize",
            Version::Fmi3 => "fmi3SerializedFMUStateSize",
        };
        return Err(format!(
            "size = {size} is not the serialized size {} (see {size_call})",
            bytes.len()
        )
        .into());
    }
    // SAFETY: the importer's buffer holds `size` bytes.
    let out = unsafe { out_slice(buffer, size, "serializedState[]")? };
    out.copy_from_slice(bytes);
    Ok(fmi2Status::OK)
}

/// fmi2DeSerializeFMUstate / fmi3DeserializeFMUState: the bytes are checked in full
/// ([`read`]) before they become a state.
///
/// # Safety
/// A non-null `buffer` holds `size` bytes; `target` is NULL or points to the importer's
/// writable FMU-state pointer.
pub unsafe fn deserialize<M: Model>(
    inst: &mut Instance<M>,
    buffer: *const u8,
    size: usize,
    target: *mut *mut c_void,
) -> CallResult {
    if target.is_null() {
        return Err(format!("{} (the pointer to fill) is NULL", arg(inst)).into());
    }
    // SAFETY: the importer's buffer holds `size` bytes.
    let bytes = unsafe { in_slice(buffer, size, "serializedState[]")? };
    read(inst, bytes).map_err(|e| format!("serialized state refused: {e}"))?;
    // SAFETY: non-null pointer to the importer's FMU-state pointer.
    unsafe {
        place(inst, target, |_, out| {
            out.clear();
            out.extend_from_slice(bytes);
        })
    }
}

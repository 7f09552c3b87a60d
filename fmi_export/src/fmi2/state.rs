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
use super::instance::Instance;
use crate::bytes::Reader;
use crate::machine::MachineState;
use crate::model::Model;
use sha2::{Digest, Sha256};

const FORMAT_VERSION: u32 = 1;

/// What an `fmi2FMUstate` points to.
#[derive(Clone, Debug, Default)]
pub struct FmuState {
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
    pub state: MachineState,
    pub start_time: f64,
    pub time: f64,
    pub terminated: bool,
}

/// Read `bytes` (written by [`save`] of an instance with this table) into a fresh model.
pub fn read<M: Model>(inst: &Instance<M>, bytes: &[u8]) -> Result<(Header, M), String> {
    if bytes.len() < M::STATE_MAGIC.len() + 32 {
        return Err(format!(
            "{} bytes are too short for an FMU state",
            bytes.len()
        ));
    }
    let (body, digest) = bytes.split_at(bytes.len() - 32);
    if Sha256::digest(body).as_slice() != digest {
        return Err("checksum mismatch: not an FMU state of this FMU, or damaged".into());
    }
    let mut r = Reader { bytes: body, at: 0 };
    if r.take(8)? != M::STATE_MAGIC {
        return Err(format!(
            "not a serialized FMU state of {} (bad magic)",
            M::IDENTIFIER
        ));
    }
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "format version {version}, this binary reads version {FORMAT_VERSION}"
        ));
    }
    let guid_len = r.u32()? as usize;
    let guid = String::from_utf8_lossy(r.take(guid_len)?).into_owned();
    if guid != inst.table.guid() {
        return Err(format!(
            "the state belongs to an FMU with GUID {guid}, this instance has {}",
            inst.table.guid()
        ));
    }
    let code = r.u8()?;
    let state = MachineState::from_code(code)
        .ok_or_else(|| format!("machine state code {code} is unknown"))?;
    let start_time = r.finite("start time")?;
    let time = r.finite("communication point")?;
    let terminated = match r.u8()? {
        0 => false,
        1 => true,
        b => return Err(format!("terminated flag = {b}, not 0 or 1")),
    };
    let len = r.u64()? as usize;
    let model_bytes = r.take(len)?;
    if r.at != body.len() {
        return Err(format!("{} trailing bytes", body.len() - r.at));
    }
    let mut model = M::new(&inst.config, &inst.table);
    model.restore(model_bytes, state == MachineState::StepComplete)?;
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

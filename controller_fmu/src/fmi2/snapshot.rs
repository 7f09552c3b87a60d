//! FMU states (fmi2GetFMUstate and friends) and their serialized form.
//!
//! Bytes, little-endian, format version 1:
//! ```text
//! magic "FCFMUST1" | version u32 | GUID: u32 length + UTF-8
//! machine state u8 | start time f64 | current communication point f64
//! every parameter and input in table order (Real f64, Integer i32, Boolean u8)
//! outputs present u8 | [every output in table order, f64]
//! controller present u8 | [its parameters in table order | u64 length | Controller::serialize_state]
//! SHA-256 of everything before
//! ```
//! The controller's own parameters are stored apart from the instance's because tunable
//! parameters set between steps reach the controller only at the next step. Deserializing
//! checks the checksum, the magic, the version, the GUID (a state of another group size or
//! another table is refused), every code and every value, and that a stepComplete state has
//! a controller, so garbage is refused with a message instead of being restored.
use super::machine::MachineState;
use super::values::Values;
use super::variables::{Causality, Value, VarType, VariableTable};
use crate::control::{Controller, Params};
use sha2::{Digest, Sha256};

const MAGIC: &[u8; 8] = b"FCFMUST1";
const FORMAT_VERSION: u32 = 1;

/// Everything a future step depends on.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub state: MachineState,
    pub start_time: f64,
    pub time: f64,
    pub values: Values,
    pub controller: Option<Controller>,
}

fn put_value(out: &mut Vec<u8>, value: Value) {
    match value {
        Value::Real(x) => out.extend_from_slice(&x.to_le_bytes()),
        Value::Integer(i) => out.extend_from_slice(&i.to_le_bytes()),
        Value::Boolean(b) => out.push(b as u8),
    }
}

fn put_params(out: &mut Vec<u8>, table: &VariableTable, values: &Values) {
    for v in table.variables() {
        if v.causality() == Causality::Parameter {
            put_value(out, values.get(v.slot));
        }
    }
}

impl Snapshot {
    pub fn serialize(&self, table: &VariableTable) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(table.guid().len() as u32).to_le_bytes());
        out.extend_from_slice(table.guid().as_bytes());
        out.push(self.state.code());
        out.extend_from_slice(&self.start_time.to_le_bytes());
        out.extend_from_slice(&self.time.to_le_bytes());
        for v in table.variables() {
            if v.causality() != Causality::Output {
                put_value(&mut out, self.values.get(v.slot));
            }
        }
        out.push(self.values.outputs.is_some() as u8);
        if self.values.outputs.is_some() {
            for v in table.variables() {
                if v.causality() == Causality::Output {
                    put_value(&mut out, self.values.get(v.slot));
                }
            }
        }
        out.push(self.controller.is_some() as u8);
        if let Some(controller) = &self.controller {
            let params = Values {
                params: controller.params().clone(),
                ..Values::start(table)
            };
            put_params(&mut out, table, &params);
            let mut state = Vec::new();
            controller.serialize_state(&mut state);
            out.extend_from_slice(&(state.len() as u64).to_le_bytes());
            out.extend_from_slice(&state);
        }
        let digest = Sha256::digest(&out);
        out.extend_from_slice(&digest);
        out
    }

    pub fn deserialize(bytes: &[u8], table: &VariableTable) -> Result<Self, String> {
        if bytes.len() < MAGIC.len() + 32 {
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
        if r.take(8)? != MAGIC {
            return Err("not a serialized FMU state of FormationController (bad magic)".into());
        }
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "format version {version}, this binary reads version {FORMAT_VERSION}"
            ));
        }
        let guid_len = r.u32()? as usize;
        let guid = String::from_utf8_lossy(r.take(guid_len)?).into_owned();
        if guid != table.guid() {
            return Err(format!(
                "the state belongs to an FMU with GUID {guid}, this instance has {}",
                table.guid()
            ));
        }
        let code = r.u8()?;
        let state = MachineState::from_code(code)
            .ok_or_else(|| format!("machine state code {code} is unknown"))?;
        let start_time = r.finite("start time")?;
        let time = r.finite("communication point")?;

        let mut values = Values::start(table);
        for v in table.variables() {
            if v.causality() != Causality::Output {
                let value = r.value(v.ty(), &v.name)?;
                values.set(v.slot, value)?;
            }
        }
        values
            .params
            .validate()
            .map_err(|e| format!("parameter {}: {}", e.name, e.message))?;
        if r.flag("outputs")? {
            for v in table.variables() {
                if v.causality() == Causality::Output {
                    let value = r.value(v.ty(), &v.name)?;
                    values.set(v.slot, value)?;
                }
            }
        }
        let controller = if r.flag("controller")? {
            let mut params = Values::start(table);
            for v in table.variables() {
                if v.causality() == Causality::Parameter {
                    let value = r.value(v.ty(), &v.name)?;
                    params.set(v.slot, value)?;
                }
            }
            let params: Params = params.params;
            let mut controller = Controller::new(params, table.neighbours())
                .map_err(|e| format!("controller parameter {}: {}", e.name, e.message))?;
            let len = r.u64()? as usize;
            let state_bytes = r.take(len)?;
            let read = controller
                .restore_state(state_bytes)
                .map_err(|e| format!("controller state: {}", e.0))?;
            if read != len {
                return Err(format!(
                    "controller state: {read} of {len} bytes read; the rest is unexplained"
                ));
            }
            Some(controller)
        } else {
            None
        };
        if r.at != body.len() {
            return Err(format!("{} trailing bytes", body.len() - r.at));
        }
        // fmi2DoStep needs the controller: a state cannot be stepComplete without one.
        if state == MachineState::StepComplete && controller.is_none() {
            return Err("machine state stepComplete without a controller".into());
        }
        Ok(Self {
            state,
            start_time,
            time,
            values,
            controller,
        })
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| format!("truncated at byte {} (wanted {n} more)", self.at))?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    fn finite(&mut self, what: &str) -> Result<f64, String> {
        let x = f64::from_le_bytes(self.array()?);
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("{what} = {x} is not finite"))
        }
    }

    fn flag(&mut self, what: &str) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("{what} flag = {b}, not 0 or 1")),
        }
    }

    fn value(&mut self, ty: VarType, name: &str) -> Result<Value, String> {
        Ok(match ty {
            VarType::Real => Value::Real(self.finite(name)?),
            VarType::Integer => Value::Integer(i32::from_le_bytes(self.array()?)),
            VarType::Boolean => Value::Boolean(self.flag(name)?),
        })
    }
}

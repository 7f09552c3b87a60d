//! Get and set one variable by name, through the model description.

use crate::fmu::model_description::{Value, VariableType};
use crate::fmu::FmuError;

use super::Instance;

/// An FMI 3.0 get method of [`Instance`] (`Instance::get_int8`, ...).
type Getter<T> = fn(&mut Instance, &[u32], &mut [T]) -> Result<(), FmuError>;

impl Instance {
    /// Set one variable by name, converting nothing: the value's type must be the variable's.
    pub fn set_value(&mut self, name: &str, value: &Value) -> Result<(), FmuError> {
        let (vr, ty) = self.lookup(name)?;
        match (ty, value) {
            (VariableType::Real, Value::Real(x)) => self.set_real(&[vr], &[*x]),
            (VariableType::Integer | VariableType::Enumeration, Value::Integer(i)) => {
                self.set_integer(&[vr], &[*i])
            }
            (VariableType::Boolean, Value::Boolean(b)) => self.set_boolean(&[vr], &[*b]),
            (VariableType::String, Value::String(s)) => self.set_string(&[vr], &[s]),
            (VariableType::Float32, Value::Float32(x)) => self.set_float32(&[vr], &[*x]),
            (ty, Value::Int64(_) | Value::UInt64(_)) if ty.is_fmi3_integer() => {
                self.set_fmi3_integer(name, vr, ty, value)
            }
            _ => Err(self.usage(format!(
                "variable {name:?} has type {ty}; the value {value} does not"
            ))),
        }
    }

    /// Get one variable by name.
    pub fn get_value(&mut self, name: &str) -> Result<Value, FmuError> {
        let (vr, ty) = self.lookup(name)?;
        Ok(match ty {
            VariableType::Real => {
                let mut x = [0.0];
                self.get_real(&[vr], &mut x)?;
                Value::Real(x[0])
            }
            VariableType::Integer | VariableType::Enumeration => {
                let mut i = [0];
                self.get_integer(&[vr], &mut i)?;
                Value::Integer(i[0])
            }
            VariableType::Boolean => {
                let mut b = [false];
                self.get_boolean(&[vr], &mut b)?;
                Value::Boolean(b[0])
            }
            VariableType::Float32 => {
                let mut x = [0.0];
                self.get_float32(&[vr], &mut x)?;
                Value::Float32(x[0])
            }
            VariableType::Int8 => Value::Int64(self.get_one(vr, Self::get_int8)?.into()),
            VariableType::Int16 => Value::Int64(self.get_one(vr, Self::get_int16)?.into()),
            VariableType::Int64 | VariableType::Enumeration64 => {
                Value::Int64(self.get_one(vr, Self::get_int64)?)
            }
            VariableType::UInt8 => Value::UInt64(self.get_one(vr, Self::get_uint8)?.into()),
            VariableType::UInt16 => Value::UInt64(self.get_one(vr, Self::get_uint16)?.into()),
            VariableType::UInt32 => Value::UInt64(self.get_one(vr, Self::get_uint32)?.into()),
            VariableType::UInt64 => Value::UInt64(self.get_one(vr, Self::get_uint64)?),
            VariableType::Binary | VariableType::Clock | VariableType::Unsupported => {
                let v = self
                    .model_description()
                    .variable(name)
                    .map(|v| v.unsupported().to_string());
                return Err(self.usage(v.unwrap_or_default()));
            }
            VariableType::String => {
                let mut s = [String::new()];
                self.get_string(&[vr], &mut s)?;
                Value::String(std::mem::take(&mut s[0]))
            }
        })
    }

    /// One value through the getter `get`.
    fn get_one<T: Copy + Default>(&mut self, vr: u32, get: Getter<T>) -> Result<T, FmuError> {
        let mut one = [T::default()];
        get(self, &[vr], &mut one)?;
        Ok(one[0])
    }

    /// Set an Int8 ... UInt64 (or FMI 3.0 Enumeration) variable; a value out of its range is
    /// an error.
    fn set_fmi3_integer(
        &mut self,
        name: &str,
        vr: u32,
        ty: VariableType,
        value: &Value,
    ) -> Result<(), FmuError> {
        let wide: i128 = match value {
            Value::Int64(i) => (*i).into(),
            Value::UInt64(u) => (*u).into(),
            _ => 0,
        };
        let range = || {
            self.usage(format!(
                "variable {name:?} is a {ty}; {value} is out of its range"
            ))
        };
        macro_rules! set {
            ($set:ident) => {
                self.$set(&[vr], &[wide.try_into().map_err(|_| range())?])
            };
        }
        match ty {
            VariableType::Int8 => set!(set_int8),
            VariableType::UInt8 => set!(set_uint8),
            VariableType::Int16 => set!(set_int16),
            VariableType::UInt16 => set!(set_uint16),
            VariableType::UInt32 => set!(set_uint32),
            VariableType::Int64 | VariableType::Enumeration64 => set!(set_int64),
            _ => set!(set_uint64),
        }
    }

    fn lookup(&self, name: &str) -> Result<(u32, VariableType), FmuError> {
        let md = self.model_description();
        md.variable(name)
            .map(|v| (v.value_reference, v.ty))
            .ok_or_else(|| {
                self.usage(format!(
                    "the model {:?} has no variable {name:?}",
                    md.model_name
                ))
            })
    }
}

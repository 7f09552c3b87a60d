//! Get and set one variable by name, through the model description.

use crate::fmu::model_description::{Value, VariableType};
use crate::fmu::FmuError;

use super::Instance;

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
            VariableType::Unsupported => {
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

//! The model: inputs fed through to outputs. It knows nothing of FMI (the export layer in
//! [`crate::fmi2`] wraps it), like `model.c` of the Modelica Reference FMUs.

/// Value references, one per variable of [`crate::description::VARIABLES`].
pub mod vr {
    pub const FIXED_PARAMETER: u32 = 1;
    pub const TUNABLE_PARAMETER: u32 = 2;
    pub const CONTINUOUS_INPUT: u32 = 3;
    pub const CONTINUOUS_OUTPUT: u32 = 4;
    pub const DISCRETE_INPUT: u32 = 5;
    pub const DISCRETE_OUTPUT: u32 = 6;
    pub const INTEGER_INPUT: u32 = 7;
    pub const INTEGER_OUTPUT: u32 = 8;
    pub const BOOLEAN_INPUT: u32 = 9;
    pub const BOOLEAN_OUTPUT: u32 = 10;
    pub const PARAMETER_SUM: u32 = 11;
    pub const STRING_OUTPUT: u32 = 12;
}

/// The value of `String_output`: fixed text, like the String variables of the Reference
/// FMUs (importers that record only numbers leave it out).
pub const STRING_OUTPUT_VALUE: &std::ffi::CStr = c"Feedthrough";

/// Why a get or set of one value reference was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AccessError {
    /// No variable of this type has the value reference.
    #[error("no {ty} variable has value reference {vr}")]
    Unknown { vr: u32, ty: &'static str },
    /// The variable exists but is an output or a calculated value, never set from outside.
    #[error("the variable with value reference {vr} is an output and cannot be set")]
    NotSettable { vr: u32 },
}

/// All values of the model. Start values are those of the model description.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feedthrough {
    pub fixed_parameter: f64,
    pub tunable_parameter: f64,
    pub continuous_input: f64,
    pub continuous_output: f64,
    pub discrete_input: f64,
    pub discrete_output: f64,
    pub integer_input: i32,
    pub integer_output: i32,
    pub boolean_input: bool,
    pub boolean_output: bool,
    pub parameter_sum: f64,
}

impl Default for Feedthrough {
    fn default() -> Self {
        Feedthrough {
            fixed_parameter: 0.0,
            tunable_parameter: 0.0,
            continuous_input: 0.0,
            continuous_output: 0.0,
            discrete_input: 0.0,
            discrete_output: 0.0,
            integer_input: 0,
            integer_output: 0,
            boolean_input: false,
            boolean_output: false,
            parameter_sum: 0.0,
        }
    }
}

impl Feedthrough {
    /// Outputs from the current inputs and parameters: each output equals its input, and
    /// `Float64_parameter_sum` is the sum of the two parameters.
    pub fn calculate_values(&mut self) {
        self.continuous_output = self.continuous_input;
        self.discrete_output = self.discrete_input;
        self.integer_output = self.integer_input;
        self.boolean_output = self.boolean_input;
        self.parameter_sum = self.fixed_parameter + self.tunable_parameter;
    }

    pub fn get_real(&self, vr: u32) -> Result<f64, AccessError> {
        Ok(match vr {
            vr::FIXED_PARAMETER => self.fixed_parameter,
            vr::TUNABLE_PARAMETER => self.tunable_parameter,
            vr::CONTINUOUS_INPUT => self.continuous_input,
            vr::CONTINUOUS_OUTPUT => self.continuous_output,
            vr::DISCRETE_INPUT => self.discrete_input,
            vr::DISCRETE_OUTPUT => self.discrete_output,
            vr::PARAMETER_SUM => self.parameter_sum,
            _ => return Err(AccessError::Unknown { vr, ty: "Real" }),
        })
    }

    pub fn set_real(&mut self, vr: u32, value: f64) -> Result<(), AccessError> {
        match vr {
            vr::FIXED_PARAMETER => self.fixed_parameter = value,
            vr::TUNABLE_PARAMETER => self.tunable_parameter = value,
            vr::CONTINUOUS_INPUT => self.continuous_input = value,
            vr::DISCRETE_INPUT => self.discrete_input = value,
            vr::CONTINUOUS_OUTPUT | vr::DISCRETE_OUTPUT | vr::PARAMETER_SUM => {
                return Err(AccessError::NotSettable { vr })
            }
            _ => return Err(AccessError::Unknown { vr, ty: "Real" }),
        }
        Ok(())
    }

    pub fn get_integer(&self, vr: u32) -> Result<i32, AccessError> {
        match vr {
            vr::INTEGER_INPUT => Ok(self.integer_input),
            vr::INTEGER_OUTPUT => Ok(self.integer_output),
            _ => Err(AccessError::Unknown { vr, ty: "Integer" }),
        }
    }

    pub fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), AccessError> {
        match vr {
            vr::INTEGER_INPUT => self.integer_input = value,
            vr::INTEGER_OUTPUT => return Err(AccessError::NotSettable { vr }),
            _ => return Err(AccessError::Unknown { vr, ty: "Integer" }),
        }
        Ok(())
    }

    pub fn get_boolean(&self, vr: u32) -> Result<bool, AccessError> {
        match vr {
            vr::BOOLEAN_INPUT => Ok(self.boolean_input),
            vr::BOOLEAN_OUTPUT => Ok(self.boolean_output),
            _ => Err(AccessError::Unknown { vr, ty: "Boolean" }),
        }
    }

    pub fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), AccessError> {
        match vr {
            vr::BOOLEAN_INPUT => self.boolean_input = value,
            vr::BOOLEAN_OUTPUT => return Err(AccessError::NotSettable { vr }),
            _ => return Err(AccessError::Unknown { vr, ty: "Boolean" }),
        }
        Ok(())
    }

    pub fn get_string(&self, vr: u32) -> Result<&'static std::ffi::CStr, AccessError> {
        match vr {
            vr::STRING_OUTPUT => Ok(STRING_OUTPUT_VALUE),
            _ => Err(AccessError::Unknown { vr, ty: "String" }),
        }
    }

    pub fn set_string(&mut self, vr: u32, _value: &str) -> Result<(), AccessError> {
        match vr {
            vr::STRING_OUTPUT => Err(AccessError::NotSettable { vr }),
            _ => Err(AccessError::Unknown { vr, ty: "String" }),
        }
    }

    /// Is `vr` a fixed parameter, settable only before initialization ends?
    pub fn is_fixed(vr: u32) -> bool {
        vr == vr::FIXED_PARAMETER
    }

    /// The values as bytes (little endian, in field order): the serialized FMU state.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(Self::SERIALIZED_LEN);
        for x in [
            self.fixed_parameter,
            self.tunable_parameter,
            self.continuous_input,
            self.continuous_output,
            self.discrete_input,
            self.discrete_output,
            self.parameter_sum,
        ] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&self.integer_input.to_le_bytes());
        out.extend_from_slice(&self.integer_output.to_le_bytes());
        out.push(self.boolean_input as u8);
        out.push(self.boolean_output as u8);
        out
    }

    /// Length of [`Feedthrough::to_bytes`].
    pub const SERIALIZED_LEN: usize = 7 * 8 + 2 * 4 + 2;

    /// The inverse of [`Feedthrough::to_bytes`]; `None` when the length or a boolean byte is wrong.
    pub fn from_bytes(bytes: &[u8]) -> Option<Self> {
        if bytes.len() != Self::SERIALIZED_LEN {
            return None;
        }
        let f = |i: usize| f64::from_le_bytes(bytes[8 * i..8 * i + 8].try_into().unwrap());
        let int = |at: usize| i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        let boolean = |at: usize| match bytes[at] {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        };
        Some(Feedthrough {
            fixed_parameter: f(0),
            tunable_parameter: f(1),
            continuous_input: f(2),
            continuous_output: f(3),
            discrete_input: f(4),
            discrete_output: f(5),
            parameter_sum: f(6),
            integer_input: int(56),
            integer_output: int(60),
            boolean_input: boolean(64)?,
            boolean_output: boolean(65)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_follow_inputs_only_when_calculated() {
        let mut m = Feedthrough::default();
        m.set_real(vr::CONTINUOUS_INPUT, 2.5).unwrap();
        m.set_integer(vr::INTEGER_INPUT, -7).unwrap();
        m.set_boolean(vr::BOOLEAN_INPUT, true).unwrap();
        m.set_real(vr::FIXED_PARAMETER, 1.25).unwrap();
        m.set_real(vr::TUNABLE_PARAMETER, 0.5).unwrap();
        assert_eq!(m.get_real(vr::CONTINUOUS_OUTPUT), Ok(0.0));
        m.calculate_values();
        assert_eq!(m.get_real(vr::CONTINUOUS_OUTPUT), Ok(2.5));
        assert_eq!(m.get_integer(vr::INTEGER_OUTPUT), Ok(-7));
        assert_eq!(m.get_boolean(vr::BOOLEAN_OUTPUT), Ok(true));
        assert_eq!(m.get_real(vr::PARAMETER_SUM), Ok(1.75));
    }

    #[test]
    fn outputs_and_unknown_references_are_refused() {
        let mut m = Feedthrough::default();
        assert_eq!(
            m.set_real(vr::CONTINUOUS_OUTPUT, 1.0),
            Err(AccessError::NotSettable { vr: 4 })
        );
        assert_eq!(
            m.get_real(99),
            Err(AccessError::Unknown { vr: 99, ty: "Real" })
        );
        assert_eq!(
            m.get_integer(vr::CONTINUOUS_INPUT),
            Err(AccessError::Unknown {
                vr: 3,
                ty: "Integer"
            })
        );
    }

    #[test]
    fn bytes_round_trip() {
        let m = Feedthrough {
            continuous_input: -1.5e-300,
            integer_output: i32::MIN,
            boolean_input: true,
            ..Default::default()
        };
        let bytes = m.to_bytes();
        assert_eq!(bytes.len(), Feedthrough::SERIALIZED_LEN);
        assert_eq!(Feedthrough::from_bytes(&bytes), Some(m));
        assert_eq!(Feedthrough::from_bytes(&bytes[1..]), None);
    }
}

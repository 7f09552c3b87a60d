//! Writing and reading the little-endian bytes of a saved state: numbers, flags, values of
//! the variable types and text (String variables).
use crate::error::{Error, Result};
use crate::model::{Value, VarType};

/// A value as bytes: Float64 as f64, Int32 as i32, Boolean as one byte 0 or 1.
pub fn put_value(out: &mut Vec<u8>, value: Value) {
    match value {
        Value::Float64(x) => out.extend_from_slice(&x.to_le_bytes()),
        Value::Int32(i) => out.extend_from_slice(&i.to_le_bytes()),
        Value::Boolean(b) => out.push(b as u8),
    }
}

/// Text (a String variable's value) as bytes: u32 length, then the UTF-8 bytes.
pub fn put_str(out: &mut Vec<u8>, text: &str) {
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
}

/// A cursor over the bytes of a state, with messages that say where it ran out. Models use it
/// for their own part too.
pub struct Reader<'a> {
    /// The state's bytes.
    pub bytes: &'a [u8],
    /// The index of the next byte to read.
    pub at: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the first byte of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    /// The next `n` bytes.
    pub fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
            .ok_or(Error::Truncated {
                at: self.at,
                wanted: n,
            })?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N]> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    /// One byte.
    pub fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }

    /// A little-endian u32.
    pub fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    /// A little-endian i32.
    pub fn i32(&mut self) -> Result<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }

    /// A little-endian u64.
    pub fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    /// A little-endian f64.
    pub fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(self.array()?))
    }

    /// A little-endian f64 that must be finite; `what` names it in the error.
    pub fn finite(&mut self, what: &str) -> Result<f64> {
        let x = self.f64()?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(Error::NotFinite {
                what: what.to_string(),
                value: x,
            })
        }
    }

    /// A flag byte, 0 or 1; `what` names it in the error.
    pub fn flag(&mut self, what: &str) -> Result<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            byte => Err(Error::BadFlag {
                what: what.to_string(),
                byte,
            }),
        }
    }

    /// A value of type `ty` written by [`put_value`]; `what` names it in the error (a Float64
    /// must be finite, a Boolean 0 or 1).
    pub fn value(&mut self, ty: VarType, what: &str) -> Result<Value> {
        Ok(match ty {
            VarType::Float64 => Value::Float64(self.finite(what)?),
            VarType::Int32 => Value::Int32(self.i32()?),
            VarType::Boolean => Value::Boolean(self.flag(what)?),
            VarType::String => return Err(Error::StringAsValue(what.to_string())),
        })
    }

    /// Text written by [`put_str`]; `what` names it in the error (it must be UTF-8 without
    /// NUL, as an FMI string is).
    pub fn str(&mut self, what: &str) -> Result<&'a str> {
        let len = self.u32()? as usize;
        let bytes = self.take(len)?;
        let text = std::str::from_utf8(bytes).map_err(|error| Error::TextNotUtf8 {
            what: what.to_string(),
            error,
        })?;
        if text.contains('\0') {
            return Err(Error::TextWithNul(what.to_string()));
        }
        Ok(text)
    }

    /// Whether every byte was read.
    pub fn finished(&self) -> Result<()> {
        if self.at == self.bytes.len() {
            Ok(())
        } else {
            Err(Error::TrailingBytes(self.bytes.len() - self.at))
        }
    }
}

//! A little-endian byte codec for the controller's dynamic state.

use super::controller::StateFault;

/// Appends fields to a byte buffer.
pub(crate) struct Writer<'a>(pub &'a mut Vec<u8>);

impl Writer<'_> {
    pub fn bytes(&mut self, b: &[u8]) {
        self.0.extend_from_slice(b);
    }
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    pub fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    pub fn bool(&mut self, v: bool) {
        self.u8(u8::from(v));
    }
    pub fn f64(&mut self, v: f64) {
        self.bytes(&v.to_le_bytes());
    }
}

/// Reads fields back, with an error naming the field on a short or malformed buffer.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    pub position: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, position: 0 }
    }
    pub fn take(&mut self, n: usize, field: &str) -> Result<&'a [u8], StateFault> {
        let end = self
            .position
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let slice = &self.bytes[self.position..end];
                self.position = end;
                Ok(slice)
            }
            None => Err(StateFault::Truncated {
                field: field.to_owned(),
                needed: n,
                offset: self.position,
                left: self.bytes.len().saturating_sub(self.position),
            }),
        }
    }
    fn array<const N: usize>(&mut self, field: &str) -> Result<[u8; N], StateFault> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N, field)?);
        Ok(out)
    }
    pub fn u8(&mut self, field: &str) -> Result<u8, StateFault> {
        Ok(self.array::<1>(field)?[0])
    }
    pub fn u16(&mut self, field: &str) -> Result<u16, StateFault> {
        Ok(u16::from_le_bytes(self.array(field)?))
    }
    pub fn u32(&mut self, field: &str) -> Result<u32, StateFault> {
        Ok(u32::from_le_bytes(self.array(field)?))
    }
    pub fn bool(&mut self, field: &str) -> Result<bool, StateFault> {
        match self.u8(field)? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(StateFault::NotBool {
                field: field.to_owned(),
                got: other,
            }),
        }
    }
    /// A finite f64 (the controller never holds NaN or infinity in its state).
    pub fn f64(&mut self, field: &str) -> Result<f64, StateFault> {
        let v = f64::from_le_bytes(self.array(field)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(StateFault::NotFinite {
                field: field.to_owned(),
                value: v,
            })
        }
    }
}

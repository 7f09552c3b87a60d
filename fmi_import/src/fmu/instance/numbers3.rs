//! The FMI 3.0 numeric types without an FMI 2.0 counterpart: `fmi3GetFloat32`,
//! `fmi3SetInt8`, ..., `fmi3GetUInt64`, one pair of methods per type. They are errors on an
//! FMI 2.0 instance (Float64 and Int32 go through `get_real`/`set_integer`, which serve both).

use fmi::fmi3::*;

use super::{same_len, Instance};
use crate::fmu::FmuError;

macro_rules! fmi3_numbers {
    ($($ty:ty: $get:ident = $get_name:literal, $set:ident = $set_name:literal;)*) => {
        impl Instance {
            $(
                #[doc = concat!("`", $get_name, "` (FMI 3.0 only).")]
                pub fn $get(&mut self, vrs: &[u32], values: &mut [$ty]) -> Result<(), FmuError> {
                    same_len(self.name(), vrs.len(), values.len())?;
                    if !self.is_fmi3() {
                        return Err(self.usage(concat!($get_name, " on an FMI 2.0 instance")));
                    }
                    // SAFETY: both arrays have vrs.len() elements; values is writable.
                    self.call3($get_name, |f, c| unsafe {
                        (f.$get)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr(), values.len())
                    })?;
                    Ok(())
                }

                #[doc = concat!("`", $set_name, "` (FMI 3.0 only).")]
                pub fn $set(&mut self, vrs: &[u32], values: &[$ty]) -> Result<(), FmuError> {
                    same_len(self.name(), vrs.len(), values.len())?;
                    if !self.is_fmi3() {
                        return Err(self.usage(concat!($set_name, " on an FMI 2.0 instance")));
                    }
                    // SAFETY: both arrays have vrs.len() elements.
                    self.call3($set_name, |f, c| unsafe {
                        (f.$set)(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
                    })?;
                    Ok(())
                }
            )*
        }
    };
}

fmi3_numbers! {
    fmi3Float32: get_float32 = "fmi3GetFloat32", set_float32 = "fmi3SetFloat32";
    fmi3Int8: get_int8 = "fmi3GetInt8", set_int8 = "fmi3SetInt8";
    fmi3UInt8: get_uint8 = "fmi3GetUInt8", set_uint8 = "fmi3SetUInt8";
    fmi3Int16: get_int16 = "fmi3GetInt16", set_int16 = "fmi3SetInt16";
    fmi3UInt16: get_uint16 = "fmi3GetUInt16", set_uint16 = "fmi3SetUInt16";
    fmi3UInt32: get_uint32 = "fmi3GetUInt32", set_uint32 = "fmi3SetUInt32";
    fmi3Int64: get_int64 = "fmi3GetInt64", set_int64 = "fmi3SetInt64";
    fmi3UInt64: get_uint64 = "fmi3GetUInt64", set_uint64 = "fmi3SetUInt64";
}

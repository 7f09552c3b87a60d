//! Saving and restoring an instance's state: `fmi2GetFMUstate` and friends (FMI 3.0:
//! `fmi3GetFMUState` and friends, the same calls with a capital S).

use std::ptr;
use std::sync::Arc;

use fmi::fmi3::fmi3Byte;
use fmi::*;

use super::{Component, Instance};
use crate::fmu::FmuError;

/// A saved state of an [`Instance`] (`fmi2GetFMUstate`), freed with `fmi2FreeFMUstate` on drop.
pub struct FmuState {
    raw: fmi2FMUstate,
    component: Arc<Component>,
}

// SAFETY: the state is only handed to the FMU under its component's lock.
unsafe impl Send for FmuState {}

impl Drop for FmuState {
    fn drop(&mut self) {
        let c = &self.component;
        if c.fmi3 {
            let _ = c.call3("fmi3FreeFMUState", |f, raw| {
                // SAFETY: self.raw is a state of this component, freed once.
                unsafe { (f.free_fmu_state)(raw, &mut self.raw) }
            });
            return;
        }
        let _ = c.call("fmi2FreeFMUstate", |f, raw| {
            // SAFETY: self.raw is a state of this component, freed once.
            unsafe { (f.free_fmu_state)(raw, &mut self.raw) }
        });
    }
}

impl Instance {
    /// `fmi2GetFMUstate`: a new saved state.
    pub fn get_fmu_state(&mut self) -> Result<FmuState, FmuError> {
        let mut raw: fmi2FMUstate = ptr::null_mut();
        if self.is_fmi3() {
            // SAFETY: raw is a writable, null state pointer: the FMU allocates a new state.
            self.call3("fmi3GetFMUState", |f, c| unsafe {
                (f.get_fmu_state)(c, &mut raw)
            })?;
            return Ok(FmuState {
                raw,
                component: Arc::clone(&self.component),
            });
        }
        // SAFETY: raw is a writable, null state pointer: the FMU allocates a new state.
        self.call("fmi2GetFMUstate", |f, c| unsafe {
            (f.get_fmu_state)(c, &mut raw)
        })?;
        Ok(FmuState {
            raw,
            component: Arc::clone(&self.component),
        })
    }

    /// `fmi2SetFMUstate`: restore a state saved from this instance.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), FmuError> {
        self.check_owner(state)?;
        if self.is_fmi3() {
            // SAFETY: state.raw is a live state of this instance.
            self.call3("fmi3SetFMUState", |f, c| unsafe {
                (f.set_fmu_state)(c, state.raw)
            })?;
            return Ok(());
        }
        // SAFETY: state.raw is a live state of this instance.
        self.call("fmi2SetFMUstate", |f, c| unsafe {
            (f.set_fmu_state)(c, state.raw)
        })?;
        Ok(())
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>, FmuError> {
        self.check_owner(state)?;
        let mut size = 0usize;
        if self.is_fmi3() {
            // SAFETY: state.raw is a live state of this instance; size is writable.
            self.call3("fmi3SerializedFMUStateSize", |f, c| unsafe {
                (f.serialized_fmu_state_size)(c, state.raw, &mut size)
            })?;
            let mut bytes = vec![0u8; size];
            // SAFETY: bytes has exactly `size` writable bytes.
            self.call3("fmi3SerializeFMUState", |f, c| unsafe {
                (f.serialize_fmu_state)(c, state.raw, bytes.as_mut_ptr() as *mut fmi3Byte, size)
            })?;
            return Ok(bytes);
        }
        // SAFETY: state.raw is a live state of this instance; size is writable.
        self.call("fmi2SerializedFMUstateSize", |f, c| unsafe {
            (f.serialized_fmu_state_size)(c, state.raw, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: bytes has exactly `size` writable bytes.
        self.call("fmi2SerializeFMUstate", |f, c| unsafe {
            (f.serialize_fmu_state)(c, state.raw, bytes.as_mut_ptr() as *mut fmi2Byte, size)
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate`: a new state from bytes of [`Self::serialize_fmu_state`].
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, FmuError> {
        let mut raw: fmi2FMUstate = ptr::null_mut();
        if self.is_fmi3() {
            // SAFETY: bytes has bytes.len() readable bytes; raw is a writable null state pointer.
            self.call3("fmi3DeserializeFMUState", |f, c| unsafe {
                (f.deserialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut raw)
            })?;
            return Ok(FmuState {
                raw,
                component: Arc::clone(&self.component),
            });
        }
        // SAFETY: bytes has bytes.len() readable bytes; raw is a writable null state pointer.
        self.call("fmi2DeSerializeFMUstate", |f, c| unsafe {
            (f.de_serialize_fmu_state)(c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut raw)
        })?;
        Ok(FmuState {
            raw,
            component: Arc::clone(&self.component),
        })
    }

    fn check_owner(&self, state: &FmuState) -> Result<(), FmuError> {
        if Arc::ptr_eq(&self.component, &state.component) {
            Ok(())
        } else {
            Err(self.usage(format!(
                "the FMU state belongs to instance {:?}",
                state.component.name
            )))
        }
    }
}

impl std::fmt::Debug for FmuState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuState")
            .field("instance", &self.component.name)
            .finish_non_exhaustive()
    }
}

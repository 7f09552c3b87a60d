//! Symbolic arguments of the fuzzer's actions resolved against the run: FMU-state handles,
//! NULL arrays, serialized bytes, pointers to a state variable.
use super::Shared;
use crate::robust_actions::{Blob, Handle, Nulls, Target};
use crate::robust_model::{self as model, BlobPool, Model};
use fmi::*;
use std::ptr::{null, null_mut};

/// The live FMU-state addresses of an instance, oldest first.
pub fn live(m: &Model) -> Vec<usize> {
    m.states.iter().map(|(a, _)| *a).collect()
}

pub fn pick(list: &[usize], i: usize) -> Option<usize> {
    (!list.is_empty()).then(|| list[i % list.len()])
}

/// The fmi2FMUstate value a symbolic handle stands for now.
pub fn resolve(h: Handle, mine: &Model, other: &Model, shared: &Shared) -> fmi2FMUstate {
    let garbage = shared.garbage.as_ptr() as usize;
    let address = match h {
        Handle::Null => 0,
        Handle::Live(i) => pick(&live(mine), i).unwrap_or(0),
        Handle::Foreign(i) => pick(&live(other), i).unwrap_or(garbage),
        Handle::Stale(i) => pick(&shared.stale, i).unwrap_or(garbage),
        Handle::Garbage => garbage,
    };
    address as fmi2FMUstate
}

pub fn arrays<T: Copy>(values: &[T], nulls: Nulls, vr_side: bool) -> *const T {
    let null_here = matches!(
        (nulls, vr_side),
        (Nulls::Both, _) | (Nulls::Refs, true) | (Nulls::Values, false)
    );
    if null_here {
        null()
    } else {
        values.as_ptr()
    }
}

pub fn any_null(nulls: Nulls, n: usize) -> bool {
    n > 0 && !matches!(nulls, Nulls::None)
}

/// Bytes of a symbolic blob, and whether the model expects them to deserialize.
pub fn bytes_of_blob(blob: &Blob, pool: &BlobPool) -> (Option<Vec<u8>>, Option<model::Snap>) {
    let from_pool = |i: usize| (!pool.is_empty()).then(|| &pool[i % pool.len()]);
    match blob {
        Blob::Pool(i) => match from_pool(*i) {
            Some((bytes, snap)) => (Some(bytes.clone()), Some(snap.clone())),
            None => (Some(Vec::new()), None),
        },
        Blob::Truncated(i, n) => {
            let bytes = from_pool(*i).map_or(Vec::new(), |(b, _)| b[..n % b.len()].to_vec());
            (Some(bytes), None)
        }
        Blob::BitFlip(i, p, bit) => {
            let mut bytes = from_pool(*i).map_or(vec![0; 64], |(b, _)| b.clone());
            let at = p % bytes.len();
            bytes[at] ^= 1 << bit;
            (Some(bytes), None)
        }
        Blob::Random(bytes) => (Some(bytes.clone()), None),
        Blob::Null(_) => (None, None),
    }
}

/// The pointer a [`Target`] stands for: NULL, or `var` set to the handle's value.
pub fn target_pointer(
    t: Target,
    var: &mut fmi2FMUstate,
    resolved: fmi2FMUstate,
) -> *mut fmi2FMUstate {
    match t {
        Target::NullPointer => null_mut(),
        Target::Holding(_) => {
            *var = resolved;
            var
        }
    }
}

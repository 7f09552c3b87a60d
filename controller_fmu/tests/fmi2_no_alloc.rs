//! The get and set calls of both exports allocate nothing: a counting global allocator
//! (per thread) around the calls a master makes every control tick on the controller FMU
//! (own and neighbour inputs, the valid flags, every output) for a group of 16. fmi2DoStep
//! is counted apart: once its buffers are grown (the first steps), it allocates nothing
//! either.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
#![allow(non_snake_case)]

use std::ffi::{c_void, CString};
use std::ptr;

use controller_fmu::fmi2::variables::{NeighbourInput, NeighbourOutput, Output, OwnInput, Slot};
use controller_fmu::fmi2::{self, VariableTable};
use controller_fmu::fmi3;
use fmi::fmi3::*;
use fmi::*;

#[path = "../../fmi_export/tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The value references a master exchanges every tick, from the table by name.
struct Refs {
    reals_in: Vec<u32>,
    valid: Vec<u32>,
    outputs: Vec<u32>,
}

fn refs(table: &VariableTable) -> Refs {
    let vr = |slot: Slot| table.table().by_name(&slot.name()).unwrap().value_reference;
    let m = table.neighbours();
    let mut reals_in: Vec<u32> = OwnInput::ALL.iter().map(|&o| vr(Slot::Own(o))).collect();
    let mut valid = Vec::new();
    let mut outputs: Vec<u32> = Output::ALL.iter().map(|&o| vr(Slot::Out(o))).collect();
    for j in 0..m {
        for f in [NeighbourInput::X, NeighbourInput::Y, NeighbourInput::Course] {
            reals_in.push(vr(Slot::NeighbourIn(j, f)));
        }
        valid.push(vr(Slot::NeighbourIn(j, NeighbourInput::Valid)));
        for f in NeighbourOutput::ALL {
            outputs.push(vr(Slot::NeighbourOut(j, f)));
        }
    }
    Refs {
        reals_in,
        valid,
        outputs,
    }
}

/// The inputs of tick `k`: vehicles on a line, moving.
fn inputs(refs: &Refs, k: usize) -> Vec<f64> {
    (0..refs.reals_in.len())
        .map(|i| (i as f64 * 0.7 + k as f64 * 0.05).sin() * 3.0 + if i == 3 { 2.0 } else { 0.0 })
        .collect()
}

const TICKS: usize = 200;
/// Steps in which fmi2DoStep may still grow its buffers (the outputs swapped in the first two).
const WARM_UP: usize = 3;

#[test]
fn fmi2_get_and_set_allocate_nothing() {
    let table = VariableTable::new(16).unwrap();
    let refs = refs(&table);
    let guid = CString::new(table.guid()).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    };
    // SAFETY: valid strings and callbacks; the instance is freed at the end.
    unsafe {
        let c = fmi2::fmi2Instantiate(
            c"vehicle".as_ptr(),
            fmi2Type::CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            &callbacks,
            fmi2False,
            fmi2False,
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi2::fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2Status::OK
        );
        assert_eq!(fmi2::fmi2EnterInitializationMode(c), fmi2Status::OK);
        assert_eq!(fmi2::fmi2ExitInitializationMode(c), fmi2Status::OK);
        let valid: Vec<fmi2Boolean> = vec![fmi2True; refs.valid.len()];
        let mut out = vec![0.0; refs.outputs.len()];
        let (mut in_get_set, mut in_step, mut warm_up) = (0, 0, 0);
        for k in 0..TICKS {
            let x = inputs(&refs, k);
            let t = k as f64 * 0.05;
            let before = allocations();
            let s = fmi2::fmi2SetReal(c, refs.reals_in.as_ptr(), x.len(), x.as_ptr());
            assert_eq!(s, fmi2Status::OK);
            let s = fmi2::fmi2SetBoolean(c, refs.valid.as_ptr(), valid.len(), valid.as_ptr());
            assert_eq!(s, fmi2Status::OK);
            in_get_set += allocations() - before;
            let before = allocations();
            assert_eq!(fmi2::fmi2DoStep(c, t, 0.05, fmi2True), fmi2Status::OK);
            if k < WARM_UP {
                warm_up += allocations() - before;
            } else {
                in_step += allocations() - before;
            }
            let before = allocations();
            let s = fmi2::fmi2GetReal(c, refs.outputs.as_ptr(), out.len(), out.as_mut_ptr());
            assert_eq!(s, fmi2Status::OK);
            in_get_set += allocations() - before;
        }
        assert!(out.iter().all(|x| x.is_finite()));
        println!(
            "FMI 2.0, {TICKS} ticks of {} values set and {} got: {in_get_set} allocations \
             in the get/set calls, {in_step} in fmi2DoStep after {WARM_UP} steps ({warm_up} in those)",
            refs.reals_in.len() + refs.valid.len(),
            refs.outputs.len(),
        );
        assert_eq!(in_get_set, 0);
        assert_eq!(in_step, 0);
        fmi2::fmi2FreeInstance(c);
    }
}

#[test]
fn fmi3_get_and_set_allocate_nothing() {
    let table = VariableTable::new(16).unwrap();
    let refs = refs(&table);
    let token = CString::new(table.guid()).unwrap();
    let ok = fmi3Status(0);
    // SAFETY: valid strings, no logger; the instance is freed at the end.
    unsafe {
        let c = fmi3::fmi3InstantiateCoSimulation(
            c"vehicle".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            fmi3False,
            fmi3False,
            fmi3False,
            fmi3False,
            ptr::null(),
            0,
            ptr::null_mut::<c_void>(),
            None,
            None,
        );
        assert!(!c.is_null());
        assert_eq!(
            fmi3::fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            ok
        );
        assert_eq!(fmi3::fmi3ExitInitializationMode(c), ok);
        let valid: Vec<fmi3Boolean> = vec![fmi3True; refs.valid.len()];
        let mut out = vec![0.0; refs.outputs.len()];
        let mut in_get_set = 0;
        for k in 0..TICKS {
            let x = inputs(&refs, k);
            let t = k as f64 * 0.05;
            let before = allocations();
            let n = x.len();
            assert_eq!(
                fmi3::fmi3SetFloat64(c, refs.reals_in.as_ptr(), n, x.as_ptr(), n),
                ok
            );
            let n = valid.len();
            assert_eq!(
                fmi3::fmi3SetBoolean(c, refs.valid.as_ptr(), n, valid.as_ptr(), n),
                ok
            );
            in_get_set += allocations() - before;
            let (mut a, mut b, mut e, mut last) = (0, 0, 0, 0.0);
            assert_eq!(
                fmi3::fmi3DoStep(c, t, 0.05, fmi3True, &mut a, &mut b, &mut e, &mut last),
                ok
            );
            let before = allocations();
            let n = out.len();
            assert_eq!(
                fmi3::fmi3GetFloat64(c, refs.outputs.as_ptr(), n, out.as_mut_ptr(), n),
                ok
            );
            in_get_set += allocations() - before;
        }
        println!("FMI 3.0, {TICKS} ticks: {in_get_set} allocations in the get/set calls");
        assert_eq!(in_get_set, 0);
        fmi3::fmi3FreeInstance(c);
    }
}

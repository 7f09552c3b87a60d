//! FMU states: get/set and serialize/deserialize reproduce the same future outputs,
//! garbage and foreign states are refused, fmi2Reset starts afresh, a diverging controller
//! ends in the error state.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod fmi2_support;

use controller_fmu::fmi2::{config::config_text, VariableTable};
use fmi::*;
use fmi2_support::{instantiate_with, vr, Fmu};

const H: f64 = 0.05;

/// A scripted scene at step n: own vehicle on a curve, neighbour 1 going straight,
/// neighbour 2 tracked only part of the time.
fn apply_inputs(fmu: &Fmu, n: usize) {
    let t = n as f64 * H;
    let names = [
        "x",
        "y",
        "course",
        "speed",
        "turn_rate",
        "depth",
        "nbr[1].x",
        "nbr[1].y",
        "nbr[1].course",
        "nbr[2].x",
        "nbr[2].y",
        "nbr[2].course",
    ];
    let values = [
        2.0 * (0.3 * t).sin(),
        1.0 - 2.0 * (0.3 * t).cos(),
        0.3 * t,
        0.6,
        0.3,
        1.0 + 0.1 * t,
        3.0 + 0.7 * t,
        -1.0,
        0.0,
        -2.0 - 0.5 * t,
        4.0 + 0.2 * t,
        2.8,
    ];
    assert_eq!(fmu.set_real(&names.map(vr), &values), fmi2Status::OK);
    let valid = [true, (n / 7).is_multiple_of(2)];
    assert_eq!(
        fmu.set_boolean(&[vr("nbr[1].valid"), vr("nbr[2].valid")], &valid),
        fmi2Status::OK
    );
}

fn all_outputs() -> Vec<u32> {
    fmi2_support::output_names().iter().map(|n| vr(n)).collect()
}

/// Steps `from..to`, returning the outputs after each.
fn run(fmu: &mut Fmu, from: usize, to: usize) -> Vec<Vec<f64>> {
    let outputs = all_outputs();
    (from..to)
        .map(|n| {
            apply_inputs(fmu, n);
            let status = fmu.do_step(n as f64 * H, H);
            assert_eq!(status, fmi2Status::OK, "step {n}: {:?}", fmu.messages());
            fmu.get_real(&outputs).unwrap()
        })
        .collect()
}

fn observer_fmu() -> Fmu {
    let mut fmu = Fmu::new();
    assert_eq!(
        fmu.set_boolean(&[vr("use_observer")], &[true]),
        fmi2Status::OK
    );
    fmu.initialize(0.0);
    fmu
}

#[test]
fn get_and_set_fmu_state_reproduce_the_future() {
    let mut fmu = observer_fmu();
    run(&mut fmu, 0, 20);
    let saved = fmu.get_fmu_state().unwrap();
    let future = run(&mut fmu, 20, 45);
    assert!(
        future.iter().flatten().any(|&x| x != 0.0),
        "outputs never moved"
    );
    assert_eq!(
        fmu.set_fmu_state(saved),
        fmi2Status::OK,
        "{:?}",
        fmu.messages()
    );
    // The communication point went back to t = 20 h with the state.
    let status = fmu.do_step(45.0 * H, H);
    fmu.assert_error(status, &["previous communication point is 1"]);
    let again = run(&mut fmu, 20, 45);
    assert_eq!(again, future);
    assert_eq!(fmu.free_fmu_state(saved), fmi2Status::OK);
    // A freed state is no longer accepted.
    let status = fmu.set_fmu_state(saved);
    fmu.assert_error(
        status,
        &["fmi2SetFMUstate", "not an FMU state of this instance"],
    );
}

#[test]
fn serialized_state_restores_in_another_instance() {
    let mut a = observer_fmu();
    run(&mut a, 0, 20);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize(state).unwrap();
    let future = run(&mut a, 20, 45);

    // A fresh instance, not even initialized: the state carries the machine state too.
    let mut b = Fmu::new();
    let restored = b.deserialize(&bytes).unwrap();
    assert_eq!(
        b.set_fmu_state(restored),
        fmi2Status::OK,
        "{:?}",
        b.messages()
    );
    assert_eq!(run(&mut b, 20, 45), future);
    // Serializing the restored state gives the same bytes.
    assert_eq!(b.serialize(restored).unwrap(), bytes);
    assert_eq!(b.free_fmu_state(restored), fmi2Status::OK);
    assert_eq!(a.free_fmu_state(state), fmi2Status::OK);
}

#[test]
fn garbage_and_foreign_states_are_refused() {
    let mut a = observer_fmu();
    run(&mut a, 0, 5);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize(state).unwrap();

    let mut b = Fmu::new();
    let status = b
        .deserialize(b"certainly not an FMU state of anything at all")
        .unwrap_err();
    b.assert_error(status, &["fmi2DeSerializeFMUstate", "refused"]);
    let status = b.deserialize(&bytes[..bytes.len() - 1]).unwrap_err();
    b.assert_error(status, &["checksum mismatch"]);
    let mut flipped = bytes.clone();
    flipped[40] ^= 0x10;
    let status = b.deserialize(&flipped).unwrap_err();
    b.assert_error(status, &["checksum mismatch"]);
    let status = b.deserialize(&[]).unwrap_err();
    b.assert_error(status, &["too short"]);
    // A state of instance a is not one of b's.
    let status = b.set_fmu_state(state);
    b.assert_error(
        status,
        &["fmi2SetFMUstate", "not an FMU state of this instance"],
    );
    // Serialization asks for the exact size.
    let mut buffer = vec![0u8; bytes.len() + 1];
    // SAFETY: a buffer of buffer.len() bytes.
    let status = unsafe {
        controller_fmu::fmi2::fmi2SerializeFMUstate(
            a.c,
            state,
            buffer.as_mut_ptr() as *mut _,
            buffer.len(),
        )
    };
    a.assert_error(status, &["is not the serialized size"]);

    // A state of an FMU packed for another group size.
    let guid8 = VariableTable::new(8).unwrap().guid().to_string();
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fmi2_fmu_state_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("config.txt"), config_text(8)).unwrap();
    let uri = format!("file://{}", dir.display());
    let mut small =
        instantiate_with("small", fmi2Type::CoSimulation, &guid8, Some(&uri), false).unwrap();
    drop(small.messages());
    let small_state = small.get_fmu_state().unwrap();
    let small_bytes = small.serialize(small_state).unwrap();
    let status = b.deserialize(&small_bytes).unwrap_err();
    b.assert_error(status, &["belongs to an FMU with GUID", &guid8]);
    assert_eq!(small.free_fmu_state(small_state), fmi2Status::OK);
    // Freeing NULL is fine; states still held are freed with their instance.
    assert_eq!(a.free_fmu_state(std::ptr::null_mut()), fmi2Status::OK);
}

#[test]
fn reset_starts_afresh() {
    let mut fmu = observer_fmu();
    let first = run(&mut fmu, 0, 30);
    assert_eq!(fmu.set_real(&[vr("K")], &[-2.0]), fmi2Status::OK);
    assert_eq!(fmu.reset(), fmi2Status::OK);
    // Back to the start values: use_observer false again, K default.
    assert_eq!(
        fmu.set_boolean(&[vr("use_observer")], &[true]),
        fmi2Status::OK
    );
    fmu.initialize(0.0);
    assert_eq!(
        fmu.get_real(&[vr("K"), vr("turn_rate_cmd")]).unwrap()[1],
        0.0
    );
    assert_eq!(run(&mut fmu, 0, 30), first);
}

#[test]
fn tunable_gain_changes_apply_at_the_next_step() {
    let mut a = observer_fmu();
    let mut b = observer_fmu();
    run(&mut a, 0, 10);
    run(&mut b, 0, 10);
    assert_eq!(b.set_real(&[vr("K")], &[-3.0]), fmi2Status::OK);
    assert_eq!(b.get_real(&[vr("K")]).unwrap(), vec![-3.0]);
    let ka = run(&mut a, 10, 11)[0][5];
    let kb = run(&mut b, 10, 11)[0][5];
    assert_eq!(ka, -1.0, "K_effective with the default K");
    assert_eq!(kb, -3.0, "K_effective after the tunable change");
}

/// Forward Euler at K2 = 1e4 and h = 0.05 s is unstable: the outputs blow up,
/// fmi2DoStep reports it with fmi2Error and the instance enters the error state, from
/// which only reading, FMU states, fmi2Reset and fmi2FreeInstance lead on.
#[test]
fn a_diverging_controller_ends_in_the_error_state() {
    let mut fmu = Fmu::new();
    assert_eq!(
        fmu.set_boolean(&[vr("use_observer")], &[true]),
        fmi2Status::OK
    );
    assert_eq!(
        fmu.set_integer(&[vr("observer_integrator")], &[1]),
        fmi2Status::OK
    );
    assert_eq!(fmu.set_real(&[vr("K2")], &[1e4]), fmi2Status::OK);
    fmu.initialize(0.0);
    let mut failed_at = None;
    for n in 0..3000 {
        apply_inputs(&fmu, n);
        if fmu.do_step(n as f64 * H, H) != fmi2Status::OK {
            failed_at = Some(n);
            break;
        }
    }
    let n = failed_at.expect("the Euler observer at K2 = 1e4 never diverged");
    let messages = fmu.messages();
    assert!(
        messages
            .iter()
            .any(|m| m.starts_with("fmi2DoStep: output") && m.contains("error state")),
        "{messages:?}"
    );
    let status = fmu.do_step(n as f64 * H, H);
    fmu.assert_error(
        status,
        &["fmi2DoStep: illegal call sequence", "state error"],
    );
    assert!(fmu.get_real(&[vr("x")]).is_ok());
    assert_eq!(fmu.reset(), fmi2Status::OK);
    fmu.initialize(0.0);
    run(&mut fmu, 0, 3);
}

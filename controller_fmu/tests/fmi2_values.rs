//! Getting and setting variables through the exports: refusals name the variable and
//! change nothing; start values and the outputs before the first step are as documented.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod fmi2_support;

use controller_fmu::fmi2;
use fmi::*;
use fmi2_support::{table, vr, Fmu};

#[test]
fn unknown_value_reference_is_refused() {
    let mut fmu = Fmu::new();
    let n = table().variables().len() as u32;
    let status = fmu.set_real(&[vr("x"), n], &[1.0, 2.0]);
    fmu.assert_error(
        status,
        &["fmi2SetReal", &format!("unknown value reference {n}")],
    );
    fmu.initialize(0.0);
    let status = fmu.get_real(&[n + 7]).unwrap_err();
    fmu.assert_error(
        status,
        &["fmi2GetReal", &format!("unknown value reference {}", n + 7)],
    );
    // The refused set left x alone.
    assert_eq!(fmu.get_real(&[vr("x")]).unwrap(), vec![0.0]);
}

#[test]
fn nan_and_infinite_inputs_are_refused_naming_the_variable() {
    let mut fmu = Fmu::new();
    fmu.initialize(0.0);
    let status = fmu.set_real(&[vr("y"), vr("nbr[3].x")], &[2.0, f64::NAN]);
    fmu.assert_error(
        status,
        &["fmi2SetReal", "nbr[3].x", "NaN", "not a finite number"],
    );
    let status = fmu.set_real(&[vr("speed")], &[f64::INFINITY]);
    fmu.assert_error(status, &["speed = inf"]);
    // All or nothing: y was not set by the refused call.
    assert_eq!(
        fmu.get_real(&[vr("y"), vr("speed")]).unwrap(),
        vec![0.0, 1.0]
    );
}

#[test]
fn out_of_range_parameter_is_refused_naming_it() {
    let mut fmu = Fmu::new();
    let status = fmu.set_real(&[vr("thrust")], &[1.5]);
    fmu.assert_error(status, &["fmi2SetReal", "parameter thrust refused"]);
    let status = fmu.set_real(&[vr("K1")], &[-1.0]);
    fmu.assert_error(status, &["parameter K1 refused"]);
    let status = fmu.set_real(&[vr("K")], &[f64::NAN]);
    fmu.assert_error(status, &["K = NaN"]);
    let status = fmu.set_integer(&[vr("formation")], &[3]);
    fmu.assert_error(
        status,
        &[
            "fmi2SetInteger",
            "formation = 3",
            "1 (parallel) or 2 (circular)",
        ],
    );
    let status = fmu.set_integer(&[vr("observer_integrator")], &[0]);
    fmu.assert_error(status, &["observer_integrator = 0"]);
    assert_eq!(
        fmu.get_real(&[vr("thrust")]),
        Err(fmi2Status::Error),
        "not readable before init"
    );
    fmu.messages();
    fmu.initialize(0.0);
    assert_eq!(
        fmu.get_real(&[vr("thrust"), vr("K1"), vr("K")]).unwrap(),
        vec![0.1, 10.0, -1.0]
    );
    assert_eq!(fmu.get_integer(&[vr("formation")]).unwrap(), vec![1]);
    // Tunable in step mode, still range-checked.
    let status = fmu.set_real(&[vr("thrust")], &[-0.1]);
    fmu.assert_error(status, &["parameter thrust refused"]);
    assert_eq!(fmu.set_real(&[vr("thrust")], &[0.3]), fmi2Status::OK);
    assert_eq!(fmu.get_real(&[vr("thrust")]).unwrap(), vec![0.3]);
}

#[test]
fn wrong_type_is_refused_naming_the_variable() {
    let mut fmu = Fmu::new();
    fmu.initialize(0.0);
    let status = fmu.get_real(&[vr("formation")]).unwrap_err();
    fmu.assert_error(
        status,
        &["fmi2GetReal", "formation", "Integer variable, not a Real"],
    );
    let status = fmu.set_real(&[vr("nbr[2].valid")], &[1.0]);
    fmu.assert_error(status, &["fmi2SetReal", "nbr[2].valid", "Boolean variable"]);
    let status = fmu.get_boolean(&[vr("K")]).unwrap_err();
    fmu.assert_error(status, &["fmi2GetBoolean", "K, a Real variable"]);
    let vrs = [vr("x")];
    let mut s = std::ptr::null();
    // SAFETY: arrays of one element.
    let status = unsafe { fmi2::fmi2GetString(fmu.c, vrs.as_ptr(), 1, &mut s) };
    fmu.assert_error(
        status,
        &["fmi2GetString", "no String variables", "x, a Real"],
    );
}

#[test]
fn fixed_parameters_and_outputs_cannot_be_set_in_step_mode() {
    let mut fmu = Fmu::new();
    assert_eq!(fmu.set_integer(&[vr("formation")], &[2]), fmi2Status::OK);
    assert_eq!(fmu.set_real(&[vr("K")], &[1.0]), fmi2Status::OK);
    assert_eq!(
        fmu.set_boolean(&[vr("use_observer")], &[true]),
        fmi2Status::OK
    );
    fmu.initialize(0.0);
    let status = fmu.set_integer(&[vr("formation")], &[1]);
    fmu.assert_error(status, &["formation is a fixed parameter"]);
    let status = fmu.set_boolean(&[vr("gain_schedule")], &[true]);
    fmu.assert_error(status, &["gain_schedule is a fixed parameter"]);
    let status = fmu.set_real(&[vr("turn_rate_cmd")], &[1.0]);
    fmu.assert_error(status, &["turn_rate_cmd is an output"]);
    assert_eq!(fmu.get_integer(&[vr("formation")]).unwrap(), vec![2]);
    assert_eq!(fmu.get_boolean(&[vr("use_observer")]).unwrap(), vec![true]);
    // After reset, fixed parameters are settable again and back at their start values.
    assert_eq!(fmu.reset(), fmi2Status::OK);
    assert_eq!(
        fmu.set_boolean(&[vr("gain_schedule")], &[true]),
        fmi2Status::OK
    );
    fmu.initialize(0.0);
    assert_eq!(fmu.get_integer(&[vr("formation")]).unwrap(), vec![1]);
    assert_eq!(
        fmu.get_boolean(&[vr("use_observer"), vr("gain_schedule")])
            .unwrap(),
        vec![false, true]
    );
}

#[test]
fn null_arrays_with_elements_are_refused() {
    let mut fmu = Fmu::new();
    fmu.initialize(0.0);
    let vrs = [vr("x")];
    let mut out = [0.0];
    // SAFETY: NULL arrays with nvr = 1 must be refused without being read.
    unsafe {
        let s = fmi2::fmi2GetReal(fmu.c, std::ptr::null(), 1, out.as_mut_ptr());
        fmu.assert_error(s, &["fmi2GetReal", "vr[] is NULL"]);
        let s = fmi2::fmi2GetReal(fmu.c, vrs.as_ptr(), 1, std::ptr::null_mut());
        fmu.assert_error(s, &["fmi2GetReal", "value[] is NULL"]);
        let s = fmi2::fmi2SetBoolean(fmu.c, vrs.as_ptr(), 1, std::ptr::null());
        fmu.assert_error(s, &["fmi2SetBoolean", "value[] is NULL"]);
        let s = fmi2::fmi2SetInteger(fmu.c, std::ptr::null(), 0, std::ptr::null());
        assert_eq!(s, fmi2Status::OK, "nvr = 0 with NULL arrays is fine");
        let mut state = std::ptr::null_mut();
        let s = fmi2::fmi2SerializedFMUstateSize(fmu.c, std::ptr::null_mut(), &mut 0);
        fmu.assert_error(s, &["fmi2SerializedFMUstateSize", "FMUstate is NULL"]);
        let s = fmi2::fmi2GetFMUstate(fmu.c, std::ptr::null_mut());
        fmu.assert_error(s, &["fmi2GetFMUstate", "NULL"]);
        let s = fmi2::fmi2DeSerializeFMUstate(fmu.c, std::ptr::null(), 10, &mut state);
        fmu.assert_error(s, &["serializedState[] is NULL"]);
    }
}

#[test]
fn start_values_and_outputs_before_the_first_step() {
    let mut fmu = Fmu::new();
    assert_eq!(fmu.set_real(&[vr("thrust")], &[0.25]), fmi2Status::OK);
    fmu.initialize(0.0);
    let own = ["x", "y", "course", "speed", "turn_rate", "depth"].map(vr);
    assert_eq!(
        fmu.get_real(&own).unwrap(),
        vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
    );
    let valid: Vec<u32> = (1..=15).map(|j| vr(&format!("nbr[{j}].valid"))).collect();
    assert_eq!(fmu.get_boolean(&valid).unwrap(), vec![false; 15]);
    // Before any step: zeros, thrust_cmd = thrust.
    for name in fmi2_support::output_names() {
        let value = fmu.get_real(&[vr(&name)]).unwrap()[0];
        let expected = if name == "thrust_cmd" { 0.25 } else { 0.0 };
        assert_eq!(value, expected, "{name}");
    }
    // The defaults as the README documents them, written out here rather than read from
    // Params::default() (the source the FMU takes them from).
    let reals = [
        ("K", -1.0),
        ("Kp", 1.0),
        ("omega0", 0.25),
        ("K1", 10.0),
        ("K2", 100.0),
        ("schedule_slope", 9.99),
        ("schedule_offset", -10.0),
        ("depth_setpoint", 2.0),
        ("depth_kp", 0.2),
        ("depth_ki", 0.02),
        ("elevator_limit", 0.5),
        ("turn_rate_limit", 10.0),
    ];
    for (name, value) in reals {
        assert_eq!(fmu.get_real(&[vr(name)]).unwrap(), vec![value], "{name}");
    }
}

#[test]
fn every_input_round_trips_through_its_own_value_reference() {
    let mut fmu = Fmu::new();
    fmu.initialize(0.0);
    // Distinct values for every Real input, set in one call and read back one by one.
    let inputs: Vec<_> = table()
        .variables()
        .iter()
        .filter(|v| v.causality() == fmi2::variables::Causality::Input)
        .cloned()
        .collect();
    let reals: Vec<_> = inputs
        .iter()
        .filter(|v| v.ty() == fmi2::variables::VarType::Float64)
        .collect();
    let vrs: Vec<u32> = reals.iter().map(|v| v.value_reference).collect();
    let values: Vec<f64> = (0..vrs.len()).map(|i| 0.5 + i as f64).collect();
    assert_eq!(fmu.set_real(&vrs, &values), fmi2Status::OK);
    for (v, expected) in reals.iter().zip(&values) {
        assert_eq!(
            fmu.get_real(&[v.value_reference]).unwrap(),
            vec![*expected],
            "{}",
            v.name
        );
    }
    let bools: Vec<u32> = [2, 5, 15]
        .iter()
        .map(|j| vr(&format!("nbr[{j}].valid")))
        .collect();
    assert_eq!(fmu.set_boolean(&bools, &[true, true, true]), fmi2Status::OK);
    let all: Vec<u32> = (1..=15).map(|j| vr(&format!("nbr[{j}].valid"))).collect();
    let got = fmu.get_boolean(&all).unwrap();
    let expected: Vec<bool> = (1..=15).map(|j| [2, 5, 15].contains(&j)).collect();
    assert_eq!(got, expected);
}

/// The valid flags take the set fast path (any Boolean goes); a call that mixes them with a
/// variable the fast path does not cover is checked in full and stays all or nothing.
#[test]
fn a_boolean_set_mixing_valid_flags_and_a_fixed_parameter_is_all_or_nothing() {
    let mut fmu = Fmu::new();
    let flags = [vr("nbr[1].valid"), vr("nbr[3].valid")];
    // With a parameter while it may be set: the general path, accepted.
    let mixed = [flags[1], vr("use_observer")];
    assert_eq!(fmu.set_boolean(&mixed, &[true, true]), fmi2Status::OK);
    fmu.initialize(0.0);
    assert_eq!(fmu.get_boolean(&mixed).unwrap(), vec![true, true]);
    assert_eq!(fmu.set_boolean(&flags, &[false, false]), fmi2Status::OK);
    let status = fmu.set_boolean(&[flags[0], vr("gain_schedule"), flags[1]], &[true; 3]);
    fmu.assert_error(
        status,
        &["fmi2SetBoolean", "gain_schedule is a fixed parameter"],
    );
    assert_eq!(fmu.get_boolean(&flags).unwrap(), vec![false, false]);
    let status = fmu.set_boolean(&[flags[0], vr("x")], &[true, true]);
    fmu.assert_error(status, &["fmi2SetBoolean", "x", "Real variable"]);
    assert_eq!(fmu.get_boolean(&flags).unwrap(), vec![false, false]);
    assert_eq!(fmu.set_boolean(&flags, &[true, false]), fmi2Status::OK);
    assert_eq!(fmu.get_boolean(&flags).unwrap(), vec![true, false]);
}

#[test]
fn doubtful_parameters_give_warnings() {
    let mut fmu = Fmu::new();
    assert_eq!(fmu.set_integer(&[vr("formation")], &[2]), fmi2Status::OK);
    fmu.setup(0.0);
    fmu.enter_init();
    // Circular with the default K = -1: legal, but Theorem 2 needs K > 0.
    assert_eq!(fmu.exit_init(), fmi2Status::Warning);
    let log = fmu.log();
    assert!(
        log.iter().any(|l| l.status == fmi2Status::Warning.0
            && l.category == "logStatusWarning"
            && l.message.contains("fmi2ExitInitializationMode")
            && l.message.contains("K > 0")),
        "{log:?}"
    );
    // Fixing K between steps silences it; setting it back warns at the step that applies it.
    assert_eq!(fmu.set_real(&[vr("K")], &[1.0]), fmi2Status::OK);
    assert_eq!(fmu.do_step(0.0, 0.05), fmi2Status::OK);
    assert_eq!(fmu.set_real(&[vr("K")], &[-0.5]), fmi2Status::OK);
    assert_eq!(fmu.do_step(0.05, 0.05), fmi2Status::Warning);
    let messages = fmu.messages();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("fmi2DoStep at t = 0.05") && m.contains("K = -0.5")),
        "{messages:?}"
    );
    assert_eq!(
        fmu.do_step(0.1, 0.05),
        fmi2Status::OK,
        "warned once per change"
    );
}

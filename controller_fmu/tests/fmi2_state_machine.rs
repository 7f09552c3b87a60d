//! The co-simulation state machine: every call in every reachable state, against the table
//! of FMI 2.0 section 4.2.4 written out here independently of the FMU's own table.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod fmi2_support;

use controller_fmu::fmi2;
use fmi::*;
use fmi2_support::{vr, Fmu};

#[derive(Clone, Copy, Debug, PartialEq)]
enum S {
    Instantiated,
    Init,
    StepComplete,
    Terminated,
}

const STATES: [S; 4] = [S::Instantiated, S::Init, S::StepComplete, S::Terminated];

fn in_state(s: S) -> Fmu {
    let mut fmu = Fmu::new();
    if s == S::Instantiated {
        return fmu;
    }
    assert_eq!(fmu.setup(0.0), fmi2Status::OK);
    assert_eq!(fmu.enter_init(), fmi2Status::OK);
    if s == S::Init {
        return fmu;
    }
    assert_eq!(fmu.exit_init(), fmi2Status::OK, "{:?}", fmu.messages());
    if s == S::Terminated {
        assert_eq!(fmu.terminate(), fmi2Status::OK);
    }
    fmu.messages();
    fmu
}

/// (call name, the states where the standard allows it, whether a legal call succeeds here,
/// the call made with harmless arguments)
type Case = (&'static str, &'static [S], bool, fn(&Fmu) -> fmi2Status);

fn cases() -> Vec<Case> {
    use S::*;
    const ALL: &[S] = &[Instantiated, Init, StepComplete, Terminated];
    const GET: &[S] = &[Init, StepComplete, Terminated];
    const SET: &[S] = &[Instantiated, Init, StepComplete];
    const STATUS: &[S] = &[StepComplete, Terminated];
    // SAFETY (every unsafe block below): `f.c` is a live instance; NULL arrays are passed
    // only with zero lengths, and out-pointers point to locals.
    vec![
        ("fmi2SetDebugLogging", ALL, true, |f| unsafe {
            fmi2::fmi2SetDebugLogging(f.c, fmi2True, 0, std::ptr::null())
        }),
        ("fmi2SetupExperiment", &[Instantiated], true, |f| {
            f.setup(0.0)
        }),
        ("fmi2EnterInitializationMode", &[Instantiated], true, |f| {
            f.enter_init()
        }),
        ("fmi2ExitInitializationMode", &[Init], true, |f| {
            f.exit_init()
        }),
        ("fmi2Terminate", &[StepComplete], true, |f| f.terminate()),
        ("fmi2Reset", ALL, true, |f| f.reset()),
        ("fmi2GetReal", GET, true, |f| unsafe {
            fmi2::fmi2GetReal(f.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        ("fmi2GetInteger", GET, true, |f| unsafe {
            fmi2::fmi2GetInteger(f.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        ("fmi2GetBoolean", GET, true, |f| unsafe {
            fmi2::fmi2GetBoolean(f.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        ("fmi2GetString", GET, true, |f| unsafe {
            fmi2::fmi2GetString(f.c, std::ptr::null(), 0, std::ptr::null_mut())
        }),
        ("fmi2SetReal", SET, true, |f| f.set_real(&[], &[])),
        ("fmi2SetInteger", SET, true, |f| f.set_integer(&[], &[])),
        ("fmi2SetBoolean", SET, true, |f| f.set_boolean(&[], &[])),
        ("fmi2SetString", SET, true, |f| unsafe {
            fmi2::fmi2SetString(f.c, std::ptr::null(), 0, std::ptr::null())
        }),
        ("fmi2GetFMUstate", ALL, true, |f| match f.get_fmu_state() {
            Ok(s) => f.free_fmu_state(s),
            Err(e) => e,
        }),
        ("fmi2DoStep", &[StepComplete], true, |f| {
            f.do_step(0.0, 0.05)
        }),
        ("fmi2GetRealStatus", STATUS, true, |f| {
            let mut t = f64::NAN;
            unsafe { fmi2::fmi2GetRealStatus(f.c, fmi2StatusKind::LastSuccessfulTime, &mut t) }
        }),
        ("fmi2GetBooleanStatus", STATUS, true, |f| {
            let mut b = 7;
            unsafe { fmi2::fmi2GetBooleanStatus(f.c, fmi2StatusKind::Terminated, &mut b) }
        }),
        // Legal in these states, but without meaning for this FMU: fmi2Error, not illegal.
        ("fmi2GetStatus", STATUS, false, |f| {
            let mut s = fmi2Status::OK;
            unsafe { fmi2::fmi2GetStatus(f.c, fmi2StatusKind::DoStepStatus, &mut s) }
        }),
        ("fmi2GetIntegerStatus", STATUS, false, |f| {
            let mut i = 0;
            unsafe { fmi2::fmi2GetIntegerStatus(f.c, fmi2StatusKind::PendingStatus, &mut i) }
        }),
        ("fmi2GetStringStatus", STATUS, false, |f| {
            let mut s = std::ptr::null();
            unsafe { fmi2::fmi2GetStringStatus(f.c, fmi2StatusKind::PendingStatus, &mut s) }
        }),
        ("fmi2GetDirectionalDerivative", GET, false, |f| unsafe {
            fmi2::fmi2GetDirectionalDerivative(
                f.c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut(),
            )
        }),
        ("fmi2SetRealInputDerivatives", SET, false, |f| unsafe {
            fmi2::fmi2SetRealInputDerivatives(
                f.c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null(),
            )
        }),
        ("fmi2GetRealOutputDerivatives", STATUS, false, |f| unsafe {
            fmi2::fmi2GetRealOutputDerivatives(
                f.c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut(),
            )
        }),
        // Only during an asynchronous step, which never happens.
        ("fmi2CancelStep", &[], false, |f| unsafe {
            fmi2::fmi2CancelStep(f.c)
        }),
    ]
}

#[test]
fn every_call_in_every_state_follows_the_standard_table() {
    for (name, allowed, succeeds, call) in cases() {
        for state in STATES {
            let mut fmu = in_state(state);
            let status = call(&fmu);
            let messages = fmu.messages();
            let illegal = messages
                .iter()
                .any(|m| m.starts_with(&format!("{name}: illegal call sequence")));
            if allowed.contains(&state) {
                assert!(!illegal, "{name} in {state:?} is legal: {messages:?}");
                let expected = if succeeds {
                    fmi2Status::OK
                } else {
                    fmi2Status::Error
                };
                assert_eq!(status, expected, "{name} in {state:?}: {messages:?}");
                if !succeeds {
                    assert!(
                        messages.iter().any(|m| m.starts_with(name)),
                        "{name} refused without a message naming it: {messages:?}"
                    );
                }
            } else {
                assert_eq!(
                    status,
                    fmi2Status::Error,
                    "{name} in {state:?} must be refused"
                );
                assert!(
                    illegal,
                    "{name} in {state:?}: no illegal-call message: {messages:?}"
                );
                assert!(
                    messages.iter().any(|m| m.contains("allowed in")),
                    "{messages:?}"
                );
            }
        }
    }
}

#[test]
fn an_illegal_call_changes_nothing() {
    let mut fmu = in_state(S::Instantiated);
    assert_eq!(fmu.set_real(&[vr("x")], &[3.0]), fmi2Status::OK);
    // DoStep before initialization: refused, and the instance carries on normally.
    let status = fmu.do_step(0.0, 0.05);
    fmu.assert_error(
        status,
        &["fmi2DoStep: illegal call sequence", "instantiated"],
    );
    let status = fmu.exit_init();
    fmu.assert_error(
        status,
        &["fmi2ExitInitializationMode: illegal call sequence"],
    );
    fmu.initialize(0.0);
    assert_eq!(fmu.get_real(&[vr("x")]).unwrap(), vec![3.0]);
}

#[test]
fn null_instance_is_refused_without_a_crash() {
    let null = std::ptr::null_mut();
    // SAFETY: NULL instances are part of what the FMU must survive.
    unsafe {
        assert_eq!(fmi2::fmi2EnterInitializationMode(null), fmi2Status::Error);
        assert_eq!(
            fmi2::fmi2DoStep(null, 0.0, 0.1, fmi2True),
            fmi2Status::Error
        );
        let (vrs, mut out) = ([0u32], [0.0]);
        assert_eq!(
            fmi2::fmi2GetReal(null, vrs.as_ptr(), 1, out.as_mut_ptr()),
            fmi2Status::Error
        );
        assert_eq!(fmi2::fmi2Reset(null), fmi2Status::Error);
        fmi2::fmi2FreeInstance(null);
    }
}

#[test]
fn platform_and_version() {
    assert_eq!(fmi2_support::c_str(fmi2::fmi2GetTypesPlatform()), "default");
    assert_eq!(fmi2_support::c_str(fmi2::fmi2GetVersion()), "2.0");
}

#[test]
fn do_step_needs_positive_step_and_consistent_time() {
    let mut fmu = Fmu::new();
    fmu.initialize(1.0);
    let status = fmu.do_step(1.0, 0.0);
    fmu.assert_error(status, &["fmi2DoStep", "communicationStepSize = 0"]);
    let status = fmu.do_step(1.0, f64::NAN);
    fmu.assert_error(status, &["fmi2DoStep", "communicationStepSize = NaN"]);
    let status = fmu.do_step(0.0, 0.05);
    fmu.assert_error(
        status,
        &[
            "currentCommunicationPoint = 0",
            "previous communication point is 1",
        ],
    );
    assert_eq!(
        fmu.do_step(1.0, 0.05),
        fmi2Status::OK,
        "{:?}",
        fmu.messages()
    );
    // 1 + 0.05 computed differently by a master: within the tolerance.
    let next = 1.0 + 1.0 * 0.05 + 1e-15;
    assert_eq!(
        fmu.do_step(next, 0.1),
        fmi2Status::OK,
        "{:?}",
        fmu.messages()
    );
    let status = fmu.do_step(1.05, 0.1);
    fmu.assert_error(status, &["currentCommunicationPoint = 1.05", "1.15"]);
    let mut t = f64::NAN;
    // SAFETY: live instance, pointer to a local.
    let s = unsafe { fmi2::fmi2GetRealStatus(fmu.c, fmi2StatusKind::LastSuccessfulTime, &mut t) };
    assert_eq!(s, fmi2Status::OK);
    assert!((t - 1.15).abs() < 1e-12, "{t}");
    let mut terminated = 7;
    // SAFETY: as above.
    let s =
        unsafe { fmi2::fmi2GetBooleanStatus(fmu.c, fmi2StatusKind::Terminated, &mut terminated) };
    assert_eq!((s, terminated), (fmi2Status::OK, fmi2False));
}

#[test]
fn debug_logging_categories() {
    let mut fmu = Fmu::new();
    let names = [c"logEvents".as_ptr(), c"logStatusError".as_ptr()];
    // SAFETY: two valid category strings.
    let s = unsafe { fmi2::fmi2SetDebugLogging(fmu.c, fmi2True, 2, names.as_ptr()) };
    assert_eq!(s, fmi2Status::OK);
    assert_eq!(fmu.setup(0.0), fmi2Status::OK);
    let messages = fmu.messages();
    assert!(
        messages.iter().any(|m| m.contains("fmi2SetupExperiment")),
        "{messages:?}"
    );
    let bad = [c"logEverything".as_ptr()];
    // SAFETY: one valid string.
    let s = unsafe { fmi2::fmi2SetDebugLogging(fmu.c, fmi2True, 1, bad.as_ptr()) };
    fmu.assert_error(s, &["fmi2SetDebugLogging", "logEverything"]);
    // SAFETY: NULL array with one element: refused.
    let s = unsafe { fmi2::fmi2SetDebugLogging(fmu.c, fmi2True, 1, std::ptr::null()) };
    fmu.assert_error(s, &["categories[] is NULL"]);
    // Off: events are silent, errors still reported.
    // SAFETY: no categories.
    let s = unsafe { fmi2::fmi2SetDebugLogging(fmu.c, fmi2False, 0, std::ptr::null()) };
    assert_eq!(s, fmi2Status::OK);
    assert_eq!(fmu.enter_init(), fmi2Status::OK);
    assert!(fmu.messages().is_empty());
}

//! fmi2DoStep returning anything but fmi2OK is explained in the log, and the controller FMU
//! never returns fmi2Discard (fmpy retries a discarded step until fmi2Terminated says true).
//!
//! Every way fmi2DoStep can fail is provoked here, and each must give fmi2Error with a line
//! "fmi2DoStep: ..." that says why, and the status queries an importer makes after it
//! (fmi2Terminated, fmi2LastSuccessfulTime, fmi2DoStepStatus) must say the step was not
//! taken and nothing is pending; the fuzzer (robust_fuzz.rs) checks at run time that no call
//! of any kind ever returns fmi2Discard.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a test may unwrap
mod robust_support;

use controller_fmu::fmi2;
use fmi::*;
use robust_support::{vr, Host};

const H: f64 = 0.05;

fn initialized(start: f64) -> Host {
    let mut host = Host::new("stepper", false);
    // SAFETY: a live instance.
    unsafe {
        fmi2::fmi2SetupExperiment(host.c, fmi2False, 0.0, start, fmi2False, 0.0);
        fmi2::fmi2EnterInitializationMode(host.c);
        assert_eq!(
            fmi2::fmi2ExitInitializationMode(host.c),
            fmi2Status::OK,
            "{:?}",
            host.log()
        );
    }
    host.log();
    host
}

fn do_step(host: &Host, t: f64, h: f64) -> fmi2Status {
    // SAFETY: a live instance.
    unsafe { fmi2::fmi2DoStep(host.c, t, h, fmi2True) }
}

/// Steps n = 0, 1, ... of H with neighbour 1 at x = sin(n), calling `after_ok(host, n)` after
/// each good one, until one is not fmi2OK: (its n, its status).
fn step_until_refused(
    host: &mut Host,
    mut after_ok: impl FnMut(&mut Host, usize),
) -> (usize, fmi2Status) {
    for n in 0..10_000 {
        // SAFETY: a live instance; arrays of one element.
        unsafe { fmi2::fmi2SetReal(host.c, &vr("nbr[1].x"), 1, &(n as f64).sin()) };
        let s = do_step(host, n as f64 * H, H);
        if s != fmi2Status::OK {
            return (n, s);
        }
        after_ok(host, n);
    }
    panic!("never diverged");
}

/// The step failed with fmi2Error and one error line of fmi2DoStep containing all of `parts`.
fn explained(host: &mut Host, status: fmi2Status, parts: &[&str]) {
    let log = host.log();
    assert_eq!(status, fmi2Status::Error, "{log:?}");
    assert!(
        log.iter().any(|l| l.status == fmi2Status::Error.0
            && l.message.starts_with("fmi2DoStep: ")
            && parts.iter().all(|p| l.message.contains(p))),
        "no fmi2DoStep line with {parts:?}: {log:?}"
    );
}

#[test]
fn every_failed_step_is_explained() {
    // Not yet initialised, or in initialization mode.
    let mut host = Host::new("early", false);
    let s = do_step(&host, 0.0, H);
    explained(&mut host, s, &["illegal call sequence", "instantiated"]);
    // SAFETY: a live instance.
    unsafe { fmi2::fmi2EnterInitializationMode(host.c) };
    let s = do_step(&host, 0.0, H);
    explained(
        &mut host,
        s,
        &["illegal call sequence", "initializationMode"],
    );

    // Bad step sizes and communication points; each refusal leaves the instance usable.
    let mut host = initialized(1.0);
    for h in [0.0, -0.0, -H, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let s = do_step(&host, 1.0, h);
        explained(
            &mut host,
            s,
            &["communicationStepSize", "must be positive and finite"],
        );
    }
    for t in [f64::NAN, f64::INFINITY, 0.0, 1.0 + 1e-6, 1.0 + H] {
        let s = do_step(&host, t, H);
        explained(
            &mut host,
            s,
            &[
                "currentCommunicationPoint",
                "previous communication point is 1",
            ],
        );
    }
    let s = do_step(&host, 1.0, f64::MAX);
    assert_eq!(
        s,
        fmi2Status::OK,
        "a huge but finite step: {:?}",
        host.log()
    );
    let s = do_step(&host, f64::MAX, f64::MAX);
    explained(
        &mut host,
        s,
        &["t + h = inf", "beyond the range of a double"],
    );

    // After fmi2Terminate.
    let mut host = initialized(0.0);
    assert_eq!(do_step(&host, 0.0, H), fmi2Status::OK);
    // SAFETY: a live instance.
    unsafe { fmi2::fmi2Terminate(host.c) };
    let s = do_step(&host, H, H);
    explained(&mut host, s, &["illegal call sequence", "terminated"]);

    // A diverging controller (forward Euler at K2 = 1e4), then the error state.
    let mut host = Host::diverging("diverging");
    let (n, status) = step_until_refused(&mut host, |_, _| {});
    explained(&mut host, status, &["output", "diverged", "error state"]);
    let s = do_step(&host, n as f64 * H, H);
    explained(&mut host, s, &["illegal call sequence", "state error"]);
}

#[test]
fn a_good_step_logs_no_warning_or_error() {
    let mut host = initialized(0.0);
    for n in 0..100 {
        assert_eq!(do_step(&host, n as f64 * H, H), fmi2Status::OK);
    }
    assert!(host.log().is_empty());
    let mut terminated = -1;
    // SAFETY: a live instance, a pointer to a local.
    let s =
        unsafe { fmi2::fmi2GetBooleanStatus(host.c, fmi2StatusKind::Terminated, &mut terminated) };
    assert_eq!((s, terminated), (fmi2Status::OK, fmi2False));
}

/// What an importer asks after a step that was not fmi2OK (fmpy: fmi2GetBooleanStatus
/// with fmi2Terminated when the step returned fmi2Discard, then it retries the step).
struct AfterStep {
    terminated: (fmi2Status, fmi2Boolean),
    last_successful: (fmi2Status, f64),
    do_step_status: fmi2Status,
}

fn after_step(host: &mut Host) -> AfterStep {
    let (mut terminated, mut last, mut pending) = (-1, f64::NAN, fmi2Status(-1));
    // SAFETY: a live instance, pointers to locals.
    let (a, b, c) = unsafe {
        (
            fmi2::fmi2GetBooleanStatus(host.c, fmi2StatusKind::Terminated, &mut terminated),
            fmi2::fmi2GetRealStatus(host.c, fmi2StatusKind::LastSuccessfulTime, &mut last),
            fmi2::fmi2GetStatus(host.c, fmi2StatusKind::DoStepStatus, &mut pending),
        )
    };
    AfterStep {
        terminated: (a, terminated),
        last_successful: (b, last),
        do_step_status: c,
    }
}

/// The controller FMU never returns fmi2Discard: a step it cannot take is fmi2Error, never
/// "discarded, try again" (fmpy would retry a discarded step for as long as fmi2Terminated
/// says false, and this FMU's fmi2Terminated is always false). Every step it refuses is
/// driven here, each followed by the status queries an importer makes: the step is
/// fmi2Error, fmi2Terminated is false, fmi2LastSuccessfulTime is the end of the last step
/// that was taken, and fmi2GetStatus(fmi2DoStepStatus) is refused (no asynchronous step);
/// the next good step is fmi2OK. A step whose outputs diverge puts the instance in the error
/// state, where the standard allows no status query: those are refused as illegal, and
/// fmi2Reset leads out. The fuzzer (robust_fuzz.rs) checks that no call of any kind returns
/// fmi2Discard. (The feedthrough test FMU does discard a step on request; importer_instance.rs
/// in the harness drives that and asserts fmi2Terminated = true and the last successful time.)
#[test]
fn no_refused_step_is_discarded() {
    let mut host = initialized(1.0);
    for n in 0..4 {
        assert_eq!(do_step(&host, 1.0 + n as f64 * H, H), fmi2Status::OK);
    }
    let mut t = 1.0 + 4.0 * H;
    let refused: [(f64, f64); 8] = [
        (t, 0.0),
        (t, -H),
        (t, f64::NAN),
        (t, f64::INFINITY),
        (f64::NAN, H),
        (t + H, H),
        (t - H, H),
        (f64::MAX, f64::MAX),
    ];
    for (at, h) in refused {
        let s = do_step(&host, at, h);
        assert_eq!(s, fmi2Status::Error, "step ({at}, {h}): {:?}", host.log());
        host.log();
        let after = after_step(&mut host);
        assert_eq!(after.terminated, (fmi2Status::OK, fmi2False), "({at}, {h})");
        assert_eq!(after.last_successful, (fmi2Status::OK, t), "({at}, {h})");
        assert_eq!(after.do_step_status, fmi2Status::Error, "({at}, {h})");
        let log = host.log();
        assert!(
            log.len() == 1 && log[0].message.starts_with("fmi2GetStatus: "),
            "{log:?}"
        );
        // A good step right after is taken.
        assert_eq!(do_step(&host, t, H), fmi2Status::OK, "{:?}", host.log());
        t += H;
        let after = after_step(&mut host);
        assert_eq!(after.last_successful, (fmi2Status::OK, t));
        host.log();
    }

    // Diverging outputs (forward Euler at K2 = 1e4): fmi2Error and the error state.
    let mut host = Host::diverging("diverging");
    let (_, status) = step_until_refused(&mut host, |host, n| {
        let after = after_step(host);
        assert_eq!(after.last_successful, (fmi2Status::OK, n as f64 * H + H));
        host.log();
    });
    assert_eq!(status, fmi2Status::Error);
    host.log();
    let after = after_step(&mut host);
    assert_eq!(after.terminated.0, fmi2Status::Error);
    assert_eq!(after.last_successful.0, fmi2Status::Error);
    assert_eq!(after.do_step_status, fmi2Status::Error);
    let log = host.log();
    assert_eq!(log.len(), 3, "{log:?}");
    assert!(
        log.iter().all(|l| l
            .message
            .contains("illegal call sequence: not allowed in state error")),
        "{log:?}"
    );
    // SAFETY: a live instance.
    assert_eq!(unsafe { fmi2::fmi2Reset(host.c) }, fmi2Status::OK);
}
